//! A rough dielectric interface (frosted glass): microfacet reflection and
//! refraction (Walter et al. 2007, "Microfacet models for refraction
//! through rough surfaces", eqs. 20-21; Mitsuba 3's `roughdielectric`).
//!
//! With `e` the index on `wi`'s side relative to `wo`'s:
//! - reflection, `m` the half vector of `wo + wi`:
//!   `f = F D G / (4 |cos_i cos_o|)`;
//! - refraction, `m` along `-(wo + e wi)`:
//!   `f = |wi.m| |wo.m| (1 - F) D G / (|cos_i cos_o| (wo.m + e wi.m)^2)`,
//!   which carries radiance across the interface (the `1 / e^2` change of
//!   radiance included, as the smooth [`super::Dielectric`] does);
//!
//! `F` is the dielectric Fresnel reflectance at `wo.m`. Sampling draws a
//! visible normal of `wo` (mirrored above the surface when `wo` is
//! inside), then reflection with probability `F`; the densities are
//! `D_wo(m) F / (4 |wi.m|)` and `D_wo(m) (1 - F) e^2 |wi.m| / (wo.m + e wi.m)^2`
//! (Walter et al. eqs. 14 and 17).

use super::dielectric::fresnel_dielectric;
use super::microfacet::Microfacet;
use super::{BsdfSample, Rgb};
use crate::geom::Vec3;

/// A rough interface of relative index `ior` (inside over outside; the
/// normal points outside).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughDielectric {
    pub ior: f64,
    pub roughness: Microfacet,
}

/// The microfacet normal of a pair, above the surface, and whether it is a
/// reflection; `e` is the index on `wi`'s side relative to `wo`'s.
fn half_vector(wo: Vec3, wi: Vec3, e: f64) -> Option<(Vec3, bool)> {
    let reflect = wo.z * wi.z > 0.0;
    let h = if reflect { wo + wi } else { -(wo + e * wi) };
    let h = h.try_normalize()?;
    Some((if h.z < 0.0 { -h } else { h }, reflect))
}

impl RoughDielectric {
    /// The index of `wi`'s side relative to `wo`'s, for a transmitted pair.
    fn relative(&self, wo: Vec3) -> f64 {
        if wo.z > 0.0 { self.ior } else { 1.0 / self.ior }
    }

    /// `(f, pdf)` of the pair.
    fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (f64, f64) {
        if wo.z == 0.0 || wi.z == 0.0 {
            return (0.0, 0.0);
        }
        let e = self.relative(wo);
        let Some((m, reflect)) = half_vector(wo, wi, e) else { return (0.0, 0.0) };
        let r = &self.roughness;
        let g = r.g(wo, wi, m);
        if g == 0.0 {
            return (0.0, 0.0);
        }
        let f = fresnel_dielectric(wo.dot(m).abs(), e);
        let visible = r.g1(wo, m) * wo.dot(m).abs() * r.d(m) / wo.z.abs();
        let (cos_i, cos_o) = (wi.z.abs(), wo.z.abs());
        if reflect {
            let value = f * r.d(m) * g / (4.0 * cos_i * cos_o);
            return (value, visible * f / (4.0 * wi.dot(m).abs()));
        }
        let denom = (wo.dot(m) + e * wi.dot(m)).powi(2);
        let (wim, wom) = (wi.dot(m).abs(), wo.dot(m).abs());
        let value = wim * wom * (1.0 - f) * r.d(m) * g / (cos_i * cos_o * denom);
        (value, visible * (1.0 - f) * e * e * wim / denom)
    }

    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        Rgb::splat(self.eval_pdf(wo, wi).0)
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        self.eval_pdf(wo, wi).1
    }

    /// `u[0]` chooses reflection or refraction, `u[1..]` the normal.
    pub fn sample(&self, wo: Vec3, u: [f64; 3]) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let side = wo.z.signum();
        let up = wo * side;
        let m = self.roughness.sample_visible(up, [u[1], u[2]]);
        let c = up.dot(m);
        let e = self.relative(wo);
        let reflect = u[0] < fresnel_dielectric(c, e);
        let wi = if reflect {
            (2.0 * c * m - up) * side
        } else {
            let cos_t = (1.0 - (1.0 - c * c) / (e * e)).max(0.0).sqrt();
            (-up / e + (c / e - cos_t) * m) * side
        };
        // A lobe's direction on the other lobe's side is masked.
        if (wi.z * wo.z > 0.0) != reflect {
            return None;
        }
        let (f, pdf) = self.eval_pdf(wo, wi);
        if pdf <= 0.0 || !pdf.is_finite() {
            return None;
        }
        Some(BsdfSample { wi, weight: Rgb::splat(f * wi.z.abs() / pdf), pdf, delta: false })
    }
}
