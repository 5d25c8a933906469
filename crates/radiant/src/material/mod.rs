//! Reflectance models (BRDFs / BSDFs) for image synthesis and, later, for
//! the non-Lambertian radiosity passes.
//!
//! A closed set, so an `enum` ([`Material`]) over one type per model, each
//! with `eval` (the BRDF `f_r(w_o, w_i)` in 1/sr), `pdf` (the solid-angle
//! density its `sample` draws `w_i` from) and `sample` (importance
//! sampling, returning the weight `f_r cos(theta_i) / pdf`). Directions are
//! unit vectors in the local frame of [`Frame`] (`z` = the surface's front
//! normal), both pointing away from the surface.
//!
//! Opaque models are one-sided like the hemi-cube paper's surfaces ("each
//! surface is visible from only one side", Rushmeier, Baum & Hall 1991): they reflect nothing
//! when `w_o` is below the surface. The dielectric is two-sided.
//!
//! [`Material::split`] reports the decomposition of a reflectance
//! into a weakly directional ("diffuse-like", `rho_l`) and a strongly
//! directional ("specular-like", `rho_h`) part, `rho_bd = rho_l + rho_h`
//! (Chen, Rushmeier, Miller & Turner 1991, eq. 5), which the progressive multi-pass method
//! uses to route paths to radiosity or to Monte Carlo.

mod bitmap;
mod composite;
mod conductor;
mod dielectric;
mod frame;
mod fresnel;
mod ior;
mod lambertian;
mod microfacet;
mod mirror;
mod normal_map;
mod phong;
mod plastic;
mod rgb;
mod rough_dielectric;
mod sandford_robertson;
mod special;
mod spectrum;
mod texture;
mod thin_dielectric;
mod ward;

#[cfg(test)]
mod tests;

pub use bitmap::{Bitmap, Encoding, Wrap, srgb_decode};
pub use composite::{Blend, Mask, TwoSided};
pub use conductor::Conductor;
pub use dielectric::{Dielectric, fresnel_dielectric};
pub use frame::{Frame, concentric_disk, cosine_hemisphere, spherical};
pub use fresnel::{diffuse_fresnel_reflectance, fresnel_conductor};
pub use ior::{DIELECTRIC_IORS, conductor_ior, conductor_names, dielectric_ior};
pub use lambertian::Lambertian;
pub use microfacet::{Distribution, MIN_ALPHA, Microfacet};
pub use mirror::Mirror;
pub use normal_map::NormalMap;
pub use phong::Phong;
pub use plastic::Plastic;
pub use rgb::Rgb;
pub use rough_dielectric::RoughDielectric;
pub use sandford_robertson::{SandfordRobertson, grazing_mean};
pub use spectrum::{SampledSpectrum, SpectrumError};
pub use texture::{Param, Texture, Textured, UvTransform};
pub use thin_dielectric::ThinDielectric;
pub use ward::{Ward, WardNormalisation};

use crate::geom::Vec3;
use thiserror::Error;

/// Why material parameters were rejected.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum MaterialError {
    #[error("reflectance {0:?} is outside [0, 1] or not finite")]
    Reflectance([f64; 3]),
    #[error("reflectances sum to {0:?}, more than 1 in a band: the surface would create energy")]
    NotEnergyConserving([f64; 3]),
    #[error("{0}")]
    Parameter(String),
}

/// A sampled incident direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// Incident direction (local frame, unit length).
    pub wi: Vec3,
    /// `f_r cos(theta_i) / pdf`; for delta lobes the lobe's weight.
    pub weight: Rgb,
    /// Density of `wi` per steradian; for delta lobes the probability of
    /// choosing that lobe.
    pub pdf: f64,
    /// True for a Dirac delta lobe (mirror, smooth refraction), which
    /// `eval`/`pdf` cannot represent and light sampling cannot reach.
    pub delta: bool,
}

impl BsdfSample {
    /// A sample of a mixture of the cosine distribution and a glossy lobe
    /// (Ward's, Sandford-Robertson's): with probability `p_lobe` the lobe's
    /// half vector `half_vector(u[1..])` reflected about `wo`, else a
    /// cosine-distributed direction; weighted by `f cos(theta_i) / pdf` of
    /// the mixture (`f` and `pdf` as functions of `wi`). `None` below the
    /// surface or where the density vanishes.
    pub(crate) fn glossy_mixture(
        wo: Vec3,
        u: [f64; 3],
        p_lobe: f64,
        half_vector: impl FnOnce([f64; 2]) -> Vec3,
        f: impl FnOnce(Vec3) -> Rgb,
        pdf: impl FnOnce(Vec3) -> f64,
    ) -> Option<BsdfSample> {
        let wi = if u[0] < p_lobe {
            let h = half_vector([u[1], u[2]]);
            2.0 * wo.dot(h) * h - wo
        } else {
            frame::cosine_hemisphere([u[1], u[2]])
        };
        let pdf = pdf(wi);
        if wi.z <= 0.0 || pdf <= 0.0 || !pdf.is_finite() {
            return None;
        }
        Some(BsdfSample { wi, weight: f(wi) * (wi.z / pdf), pdf, delta: false })
    }
}

/// The split `rho_bd = rho_l + rho_h` (Chen, Rushmeier, Miller & Turner 1991, eq. 5) as the hemispherical
/// reflectance (normal incidence) of each part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionalSplit {
    /// Weakly directional ("diffuse-like") part, `rho_l`.
    pub weak: Rgb,
    /// Strongly directional ("specular-like") part, `rho_h`; reflection
    /// plus transmission for a dielectric.
    pub strong: Rgb,
}

/// A reflectance model.
#[derive(Clone, Debug, PartialEq)]
#[expect(
    clippy::large_enum_variant,
    reason = "Sandford-Robertson carries its 64-node lobe normalisation table inline"
)]
pub enum Material {
    Lambertian(Lambertian),
    Mirror(Mirror),
    Dielectric(Dielectric),
    Phong(Phong),
    Ward(Ward),
    /// Smooth or rough metal.
    Conductor(Conductor),
    RoughDielectric(RoughDielectric),
    ThinDielectric(ThinDielectric),
    /// Smooth or rough coated diffuse.
    Plastic(Plastic),
    TwoSided(Box<TwoSided>),
    Blend(Box<Blend>),
    Mask(Box<Mask>),
    /// A material with textured parameters; resolved per point by
    /// [`Material::at`], and seen with the textures' means otherwise.
    Textured(Box<Textured>),
    SandfordRobertson(SandfordRobertson),
}

impl Material {
    /// A Lambertian reflector, checked to be in [0, 1].
    pub fn lambertian(reflectance: Rgb) -> Result<Material, MaterialError> {
        check_reflectances(reflectance, Rgb::BLACK)?;
        Ok(Material::Lambertian(Lambertian { reflectance }))
    }

    /// An ideal mirror, checked to be in [0, 1].
    pub fn mirror(reflectance: Rgb) -> Result<Material, MaterialError> {
        check_reflectances(reflectance, Rgb::BLACK)?;
        Ok(Material::Mirror(Mirror { reflectance }))
    }

    /// A smooth dielectric with relative index `ior` > 0 (glass 1.5).
    pub fn dielectric(ior: f64) -> Result<Material, MaterialError> {
        check_ior(ior)?;
        Ok(Material::Dielectric(Dielectric { ior }))
    }

    /// A metal of complex index `eta + i k` (finite, `eta, k >= 0`) scaled
    /// by `specular` in [0, 1]; rough when `roughness` is given.
    pub fn conductor(
        eta: Rgb,
        k: Rgb,
        specular: Rgb,
        roughness: Option<Microfacet>,
    ) -> Result<Material, MaterialError> {
        check_reflectances(specular, Rgb::BLACK)?;
        if !(eta.is_finite() && k.is_finite() && eta.min_component() >= 0.0 && k.min_component() >= 0.0) {
            return Err(MaterialError::Parameter(format!(
                "conductor eta {eta:?} and k {k:?} must be finite and >= 0"
            )));
        }
        Ok(Material::Conductor(Conductor { eta, k, specular, roughness }))
    }

    /// A rough dielectric interface of relative index `ior`.
    pub fn rough_dielectric(ior: f64, roughness: Microfacet) -> Result<Material, MaterialError> {
        check_ior(ior)?;
        Ok(Material::RoughDielectric(RoughDielectric { ior, roughness }))
    }

    /// A thin dielectric sheet of relative index `ior`.
    pub fn thin_dielectric(ior: f64) -> Result<Material, MaterialError> {
        check_ior(ior)?;
        Ok(Material::ThinDielectric(ThinDielectric { ior }))
    }

    /// The two sides' materials; each must be one-sided.
    pub fn two_sided(front: Material, back: Material) -> Result<Material, MaterialError> {
        if front.is_two_sided() || back.is_two_sided() {
            return Err(MaterialError::Parameter("twosided needs one-sided materials inside".into()));
        }
        Ok(Material::TwoSided(Box::new(TwoSided { front, back })))
    }

    /// `(1 - weight) a + weight b`, `weight` in [0, 1].
    pub fn blend(weight: f64, a: Material, b: Material) -> Result<Material, MaterialError> {
        check_fraction("blend weight", weight)?;
        Ok(Material::Blend(Box::new(Blend { weight, a, b })))
    }

    /// `inner` seen with opacity `opacity` in [0, 1].
    pub fn mask(opacity: f64, inner: Material) -> Result<Material, MaterialError> {
        check_fraction("opacity", opacity)?;
        Ok(Material::Mask(Box::new(Mask { opacity, inner })))
    }

    /// The BRDF value `f_r(w_o, w_i)` (1/sr); zero for delta lobes.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        match self {
            Material::Lambertian(m) => m.eval(wo, wi),
            Material::Phong(m) => m.eval(wo, wi),
            Material::Ward(m) => m.eval(wo, wi),
            Material::Conductor(m) => m.eval(wo, wi),
            Material::RoughDielectric(m) => m.eval(wo, wi),
            Material::Plastic(m) => m.eval(wo, wi),
            Material::TwoSided(m) => m.eval(wo, wi),
            Material::Blend(m) => m.eval(wo, wi),
            Material::Mask(m) => m.eval(wo, wi),
            Material::Textured(t) => t.base.eval(wo, wi),
            Material::SandfordRobertson(m) => m.eval(wo, wi),
            Material::Mirror(_) | Material::Dielectric(_) | Material::ThinDielectric(_) => Rgb::BLACK,
        }
    }

    /// The density (1/sr) with which `sample` returns `wi`; zero for delta
    /// lobes.
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        match self {
            Material::Lambertian(m) => m.pdf(wo, wi),
            Material::Phong(m) => m.pdf(wo, wi),
            Material::Ward(m) => m.pdf(wo, wi),
            Material::Conductor(m) => m.pdf(wo, wi),
            Material::RoughDielectric(m) => m.pdf(wo, wi),
            Material::Plastic(m) => m.pdf(wo, wi),
            Material::TwoSided(m) => m.pdf(wo, wi),
            Material::Blend(m) => m.pdf(wo, wi),
            Material::Mask(m) => m.pdf(wo, wi),
            Material::Textured(t) => t.base.pdf(wo, wi),
            Material::SandfordRobertson(m) => m.pdf(wo, wi),
            Material::Mirror(_) | Material::Dielectric(_) | Material::ThinDielectric(_) => 0.0,
        }
    }

    /// Draws `wi` given `wo` from three uniform numbers in [0, 1).
    pub fn sample(&self, wo: Vec3, u: [f64; 3]) -> Option<BsdfSample> {
        match self {
            Material::Lambertian(m) => m.sample(wo, [u[1], u[2]]),
            Material::Mirror(m) => m.sample(wo),
            Material::Dielectric(m) => m.sample(wo, u[0]),
            Material::Phong(m) => m.sample(wo, u),
            Material::Ward(m) => m.sample(wo, u),
            Material::Conductor(m) => m.sample(wo, [u[1], u[2]]),
            Material::RoughDielectric(m) => m.sample(wo, u),
            Material::ThinDielectric(m) => m.sample(wo, u[0]),
            Material::Plastic(m) => m.sample(wo, u),
            Material::TwoSided(m) => m.sample(wo, u),
            Material::Blend(m) => m.sample(wo, u),
            Material::Mask(m) => m.sample(wo, u),
            Material::Textured(t) => t.base.sample(wo, u),
            Material::SandfordRobertson(m) => m.sample(wo, u),
        }
    }

    /// True when every lobe is a Dirac delta (light sampling is useless).
    pub fn is_delta(&self) -> bool {
        match self {
            Material::Mirror(_) | Material::Dielectric(_) | Material::ThinDielectric(_) => true,
            Material::Conductor(c) => c.roughness.is_none(),
            Material::TwoSided(t) => t.front.is_delta() && t.back.is_delta(),
            Material::Blend(b) => b.a.is_delta() && b.b.is_delta(),
            Material::Mask(m) => m.inner.is_delta(),
            Material::Textured(t) => t.base.is_delta(),
            _ => false,
        }
    }

    /// True when light can arrive from and leave to the back side.
    pub fn is_two_sided(&self) -> bool {
        match self {
            Material::Dielectric(_)
            | Material::RoughDielectric(_)
            | Material::ThinDielectric(_)
            | Material::TwoSided(_)
            | Material::Mask(_) => true,
            Material::Blend(b) => b.a.is_two_sided() || b.b.is_two_sided(),
            Material::Textured(t) => t.base.is_two_sided(),
            _ => false,
        }
    }

    /// The `rho_l + rho_h` decomposition of Chen, Rushmeier, Miller &
    /// Turner 1991 (eq. 5), at normal incidence. Diffuse lobes (Lambertian,
    /// the plastics' substrate) are weakly directional; glossy lobes (Phong,
    /// Ward, Sandford-Robertson, microfacets), mirrors, dielectrics and a
    /// mask's pass-through are strongly directional.
    pub fn split(&self) -> DirectionalSplit {
        let (weak, strong) = match self {
            Material::Lambertian(m) => (m.reflectance, Rgb::BLACK),
            Material::Mirror(m) => (Rgb::BLACK, m.reflectance),
            Material::Dielectric(_) | Material::RoughDielectric(_) | Material::ThinDielectric(_) => {
                (Rgb::BLACK, Rgb::WHITE)
            }
            Material::Phong(m) => (m.kd(), m.ks()),
            Material::Ward(m) => (m.rho_d(), m.rho_s()),
            Material::Conductor(c) => (Rgb::BLACK, c.fresnel(1.0)),
            Material::Plastic(p) => p.split(),
            Material::TwoSided(t) => return t.front.split(),
            Material::Textured(t) => return t.base.split(),
            Material::Blend(b) => {
                let (a, c) = (b.a.split(), b.b.split());
                let w = b.weight;
                (a.weak * (1.0 - w) + c.weak * w, a.strong * (1.0 - w) + c.strong * w)
            }
            Material::Mask(m) => {
                let s = m.inner.split();
                (s.weak * m.opacity, s.strong * m.opacity + Rgb::splat(1.0 - m.opacity))
            }
            Material::SandfordRobertson(m) => (m.diffuse_reflectance(1.0), m.specular_reflectance(1.0)),
        };
        DirectionalSplit { weak, strong }
    }
}

fn check_ior(ior: f64) -> Result<(), MaterialError> {
    if ior > 0.0 && ior.is_finite() {
        Ok(())
    } else {
        Err(MaterialError::Parameter(format!("index of refraction must be > 0, got {ior}")))
    }
}

fn check_fraction(what: &str, x: f64) -> Result<(), MaterialError> {
    if (0.0..=1.0).contains(&x) {
        Ok(())
    } else {
        Err(MaterialError::Parameter(format!("{what} must be in [0, 1], got {x}")))
    }
}

/// Checks two reflectances that share a surface: each in [0, 1] and their
/// sum at most 1 in every band.
/// `a` (clamped to `[0, 1]`) lowered per band to at most `1 - b`, so that
/// `a + b <= 1` holds.
pub(crate) fn within_budget(a: Rgb, b: Rgb) -> Rgb {
    Rgb::new(
        a.r.clamp(0.0, (1.0 - b.r).max(0.0)),
        a.g.clamp(0.0, (1.0 - b.g).max(0.0)),
        a.b.clamp(0.0, (1.0 - b.b).max(0.0)),
    )
}

pub(crate) fn check_reflectances(a: Rgb, b: Rgb) -> Result<(), MaterialError> {
    for c in [a, b] {
        if !c.is_finite() || c.min_component() < 0.0 || c.max_component() > 1.0 {
            return Err(MaterialError::Reflectance(c.to_array()));
        }
    }
    if (a + b).max_component() > 1.0 {
        return Err(MaterialError::NotEnergyConserving((a + b).to_array()));
    }
    Ok(())
}
