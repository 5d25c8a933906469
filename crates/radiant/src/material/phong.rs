//! The energy-conserving modified Phong BRDF (Lafortune & Willems 1994,
//! "Using the modified Phong reflectance model for physically based
//! rendering", report CW 197, KU Leuven):
//!
//! `f_r = k_d / pi + k_s (n + 2) / (2 pi) cos^n(alpha)`,
//!
//! with `alpha` the angle between `w_i` and the mirror direction of `w_o`.
//! The `(n + 2) / (2 pi)` normalisation makes the lobe's albedo exactly
//! `k_s` at normal incidence and less elsewhere, so `k_d + k_s <= 1`
//! guarantees energy conservation. Sampling: a lobe is chosen by its
//! average reflectance; the glossy lobe is sampled with density
//! `(n + 1) / (2 pi) cos^n(alpha)` around the mirror direction.

use super::frame::{Frame, cosine_hemisphere, reflect_z, spherical};
use super::{BsdfSample, MaterialError, Rgb};
use crate::geom::Vec3;
use std::f64::consts::{FRAC_1_PI, PI};

/// Modified Phong: diffuse `kd`, glossy `ks` (per band, `kd + ks <= 1`),
/// Phong exponent `exponent >= 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phong {
    kd: Rgb,
    ks: Rgb,
    exponent: f64,
}

impl Phong {
    /// Checks `kd, ks >= 0`, `kd + ks <= 1` per band, `exponent >= 0`.
    pub fn new(kd: Rgb, ks: Rgb, exponent: f64) -> Result<Phong, MaterialError> {
        super::check_reflectances(kd, ks)?;
        if !(exponent >= 0.0 && exponent.is_finite()) {
            return Err(MaterialError::Parameter(format!(
                "Phong exponent must be finite and >= 0, got {exponent}"
            )));
        }
        Ok(Phong { kd, ks, exponent })
    }

    /// The same model with diffuse reflectance `kd`, lowered per band
    /// where needed to keep `kd + ks <= 1` (a texture's texel).
    pub fn with_kd(&self, kd: Rgb) -> Phong {
        Phong { kd: super::within_budget(kd, self.ks), ..*self }
    }

    pub fn kd(&self) -> Rgb {
        self.kd
    }

    pub fn ks(&self) -> Rgb {
        self.ks
    }

    pub fn exponent(&self) -> f64 {
        self.exponent
    }

    /// Probability of sampling the glossy lobe.
    fn glossy_probability(&self) -> f64 {
        let (d, s) = (self.kd.average(), self.ks.average());
        if d + s == 0.0 { 0.0 } else { s / (d + s) }
    }

    fn cos_alpha(wo: Vec3, wi: Vec3) -> f64 {
        reflect_z(wo).dot(wi).max(0.0)
    }

    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Rgb::BLACK;
        }
        let lobe = (self.exponent + 2.0) / (2.0 * PI) * Self::cos_alpha(wo, wi).powf(self.exponent);
        self.kd * FRAC_1_PI + self.ks * lobe
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let p = self.glossy_probability();
        let glossy = (self.exponent + 1.0) / (2.0 * PI) * Self::cos_alpha(wo, wi).powf(self.exponent);
        (1.0 - p) * wi.z * FRAC_1_PI + p * glossy
    }

    /// `u[0]` picks the lobe, `u[1..]` the direction. Glossy samples that
    /// fall below the surface are returned as `None` (their share of the
    /// density is lost, which the weights account for).
    pub fn sample(&self, wo: Vec3, u: [f64; 3]) -> Option<BsdfSample> {
        if wo.z <= 0.0 || (self.kd.is_black() && self.ks.is_black()) {
            return None;
        }
        let wi = if u[0] < self.glossy_probability() {
            let cos_alpha = u[1].powf(1.0 / (self.exponent + 1.0));
            Frame::from_z(reflect_z(wo)).to_world(spherical(cos_alpha, 2.0 * PI * u[2]))
        } else {
            cosine_hemisphere([u[1], u[2]])
        };
        let pdf = self.pdf(wo, wi);
        if wi.z <= 0.0 || pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample { wi, weight: self.eval(wo, wi) * (wi.z / pdf), pdf, delta: false })
    }
}
