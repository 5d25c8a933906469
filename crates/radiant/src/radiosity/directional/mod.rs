//! Non-Lambertian explicit radiosity (Hall & Rushmeier 1993, "An Improved
//! Explicit Radiosity Method for Calculating Non-Lambertian Reflections",
//! after Shao et al. 1988 and Immel et al. 1986), on top of the progressive
//! solver.
//!
//! Radiance I(j) = dE(j) / (cos θ dω) (Eq. 1), radiosity B = ∫ I cos θ dω
//! (Eq. 2), bidirectional reflectance ρ_bd(r, i) = I(r) / E(i) (Eq. 3, the
//! BRDF in 1/sr) and ρ_dh(i) = ∫ ρ_bd cos θ_r dω_r (Eq. 4). A hemi-cube
//! pixel p of delta factor ΔF_p at shooter M carries E_{M,p} = π I_{u,M,p}
//! ΔF_p per unit area of M (Eq. 5), and the surface P seen through it
//! receives ΔB_P = ρ_P π I_{u,M,p} ΔF_p A_M / A_P (Eq. 6); a Lambertian
//! shooter has I_{u,M,p} = B_{u,M} / π (Eq. 7) and shoots as in the
//! diffuse solver. A non-Lambertian shooter's unshot radiance is computed
//! from what it received, I_{u,M,p} = Σ_q ρ_bd(q, p) I_{u,Q,M} π ΔF_q
//! (Eq. 8, shot by Eq. 9); for an ideal mirror it is ρ_s times the radiance
//! arriving through the mirror pixel p' (Eq. 10); for a general reflector
//! it goes through a reflectance hemisphere ([`ReflectanceHemisphere`],
//! Eqs. 15-17).
//!
//! The non-Lambertian surfaces shoot as a group ([`DirectionalRefinement`])
//! when their total unshot energy is the largest of all unshot energies.
//! Every patch keeps B_u (unshot to the environment), B_s,nr (shot by a
//! Lambertian patch but not yet redistributed by the non-Lambertian ones)
//! and B_u,nL (unshot radiosity received from the group during its
//! phase); the radiance I_{u,Q,M} is kept only when both Q and M are
//! non-Lambertian (Eq. 11's average over the pixels through which Q sees
//! M).
//!
//! One correction to the paper's bookkeeping, after its own remark (with
//! Baum et al. 1989) that ΔF A_M / A_P is poorly estimated by a hemi-cube:
//! the irradiance a shot sends to a non-Lambertian patch M is recorded with
//! the shooter's own factor F_{Q→M}, and M spreads exactly that
//! irradiance over the pixels through which it sees Q. So the group
//! redistributes the power it was sent, no more and no less, and the
//! energy balance closes to rounding.

mod group;
mod hemisphere;
mod pixels;
mod scene_optics;
mod solver;
#[cfg(test)]
mod tests;

pub use hemisphere::{HemisphereError, HemisphereResolution, ReflectanceHemisphere};
pub use pixels::HemicubePixels;
pub use scene_optics::directional_optics;
pub use solver::{
    DirectionalError, DirectionalRefinement, DirectionalReport, DirectionalSystem, EnergyBalance,
    IncidentRule,
};

use crate::geom::Vec3;
use crate::material::Material;
use std::sync::Arc;

/// How a surface reflects in the directional solver. The reflectance of
/// [`Reflection::Lambertian`], [`Reflection::Isotropic`] and
/// [`Reflection::Mirror`] is the surface's in the [`super::RadiosityScene`].
#[derive(Clone, Debug)]
pub enum Reflection {
    /// Shoots its unshot radiosity as in the diffuse solver (Eq. 7).
    Lambertian,
    /// Ideal diffuse, but a member of the non-Lambertian group: its
    /// unshot radiance is computed from its incident radiance by Eq. 8 with
    /// ρ_bd = ρ / π (isotropic radiance in every direction). The slow twin
    /// of [`Reflection::Lambertian`]: the same solution by the other path.
    Isotropic,
    /// Ideal mirror (Eq. 10).
    Mirror,
    /// Any isotropic BRDF without delta lobes, through its reflectance
    /// hemisphere (Eqs. 15-17), or with `direct` by Eq. 8 pixel by pixel
    /// (O(N_pixel²), the slow twin).
    General { hemisphere: Arc<ReflectanceHemisphere>, material: Arc<Material>, direct: bool },
}

impl Reflection {
    /// A general reflector tabulated from `material` at `resolution`.
    pub fn general(
        material: &Material,
        resolution: HemisphereResolution,
    ) -> Result<Reflection, HemisphereError> {
        let hemisphere = Arc::new(ReflectanceHemisphere::new(material, resolution)?);
        Ok(Reflection::General { hemisphere, material: Arc::new(material.clone()), direct: false })
    }

    /// True for the surfaces that shoot in the non-Lambertian group.
    pub fn is_directional(&self) -> bool {
        !matches!(self, Reflection::Lambertian)
    }
}

/// A directional emitter on a surface: radiance `radiance` (W/(m² sr) per
/// band) times (ω · axis)^exponent inside the cone ω · axis >= cos_cutoff
/// around the unit world direction `axis`, zero outside (a spotlight).
#[derive(Clone, Debug, PartialEq)]
pub struct SpotEmission {
    pub radiance: Vec<f64>,
    pub axis: Vec3,
    pub exponent: f64,
    pub cos_cutoff: f64,
}

impl SpotEmission {
    /// The emitted radiance toward the unit world direction `w` in band `b`.
    pub fn radiance(&self, w: Vec3, band: usize) -> f64 {
        let c = w.dot(self.axis);
        if c < self.cos_cutoff || c <= 0.0 { 0.0 } else { self.radiance[band] * c.powf(self.exponent) }
    }
}

/// What the directional solver knows of one surface beyond the radiosity
/// scene: how it reflects and, for a spotlight, its directional emission
/// (its emission in the radiosity scene is then the diffuse part, usually 0).
#[derive(Clone, Debug)]
pub struct SurfaceOptics {
    pub reflection: Reflection,
    pub spot: Option<SpotEmission>,
}

impl SurfaceOptics {
    /// A Lambertian surface.
    pub const LAMBERTIAN: SurfaceOptics = SurfaceOptics { reflection: Reflection::Lambertian, spot: None };

    /// True for the surfaces that shoot in the non-Lambertian group.
    pub fn is_directional(&self) -> bool {
        self.reflection.is_directional() || self.spot.is_some()
    }
}
