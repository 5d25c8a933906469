//! The ideal mirror: all reflected light leaves in the mirror direction
//! (a Dirac delta BRDF, `rho_s delta(w_i - R w_o) / cos(theta_i)`; Hall &
//! Rushmeier's eq. 5 names it the idealised mirror-like reflectance).

use super::frame::reflect_z;
use super::{BsdfSample, Rgb};
use crate::geom::Vec3;

/// A perfect mirror with reflectance `reflectance` (0..1 per band).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mirror {
    pub reflectance: Rgb,
}

impl Mirror {
    /// The one direction carrying energy, with weight `rho_s` (the delta
    /// and the cosine cancel in `f cos / pdf`).
    pub fn sample(&self, wo: Vec3) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        Some(BsdfSample { wi: reflect_z(wo), weight: self.reflectance, pdf: 1.0, delta: true })
    }
}
