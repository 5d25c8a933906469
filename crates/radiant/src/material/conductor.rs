//! Conductors (metals): smooth or rough (microfacet) reflection weighted
//! by the conductor Fresnel reflectance of the complex index `eta + i k`
//! (Mitsuba 3's `conductor` and `roughconductor`).
//!
//! Rough: the Cook-Torrance form of Walter et al. 2007 (eq. 20),
//! `f_r = F(wo.m) D(m) G(wo, wi, m) / (4 cos_o cos_i)` with `m` the half
//! vector, sampled through the visible normals of `wo` (pdf
//! `D_wo(m) / (4 wo.m)`), so the weight is `F G1(wi, m)`.

use super::frame::reflect_z;
use super::fresnel::fresnel_conductor;
use super::microfacet::Microfacet;
use super::{BsdfSample, Rgb};
use crate::geom::Vec3;

/// A metal of complex index `eta + i k` (per band) relative to the outside
/// medium, scaled by `specular` (Mitsuba's `specular_reflectance`; 1 is
/// physical); a mirror when `roughness` is `None`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conductor {
    pub eta: Rgb,
    pub k: Rgb,
    pub specular: Rgb,
    pub roughness: Option<Microfacet>,
}

impl Conductor {
    pub fn fresnel(&self, cos: f64) -> Rgb {
        fresnel_conductor(cos, self.eta, self.k) * self.specular
    }

    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        let Some(m) = self.roughness else { return Rgb::BLACK };
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Rgb::BLACK;
        }
        let h = (wo + wi).normalize();
        self.fresnel(wo.dot(h)) * (m.d(h) * m.g(wo, wi, h) / (4.0 * wo.z * wi.z))
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        let Some(m) = self.roughness else { return 0.0 };
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let h = (wo + wi).normalize();
        m.pdf_visible(wo, h) / (4.0 * wo.dot(h))
    }

    pub fn sample(&self, wo: Vec3, u: [f64; 2]) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let Some(m) = self.roughness else {
            return Some(BsdfSample { wi: reflect_z(wo), weight: self.fresnel(wo.z), pdf: 1.0, delta: true });
        };
        let h = m.sample_visible(wo, u);
        let wi = 2.0 * wo.dot(h) * h - wo;
        let pdf = self.pdf(wo, wi);
        if wi.z <= 0.0 || pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample { wi, weight: self.eval(wo, wi) * (wi.z / pdf), pdf, delta: false })
    }
}
