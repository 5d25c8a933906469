//! A thin dielectric sheet (a window pane): light is reflected or passes
//! straight through, with the reflectance of both faces and every internal
//! bounce summed, `R' = R + T^2 R / (1 - R^2) = 2 R / (1 + R)` for one
//! interface's Fresnel `R` and `T = 1 - R` (Mitsuba 3's `thindielectric`).
//! Two-sided, and transmission does not bend the ray.

use super::dielectric::fresnel_dielectric;
use super::{BsdfSample, Rgb};
use crate::geom::Vec3;

/// A thin sheet of relative index `ior`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinDielectric {
    pub ior: f64,
}

impl ThinDielectric {
    /// The sheet's total reflectance at incidence `cos`.
    pub fn reflectance(&self, cos: f64) -> f64 {
        let r = fresnel_dielectric(cos.abs(), self.ior);
        if r < 1.0 { 2.0 * r / (1.0 + r) } else { 1.0 }
    }

    /// Reflection with probability `R'`, straight transmission otherwise.
    pub fn sample(&self, wo: Vec3, u: f64) -> Option<BsdfSample> {
        let r = self.reflectance(wo.z);
        let (wi, pdf) = if u < r { (Vec3::new(-wo.x, -wo.y, wo.z), r) } else { (-wo, 1.0 - r) };
        Some(BsdfSample { wi, weight: Rgb::WHITE, pdf, delta: true })
    }
}
