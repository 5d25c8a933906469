//! glTF's metallic-roughness materials mapped onto radiant's reflectance
//! models, and its photometric units onto radiant's radiometric ones.
//!
//! | glTF material (factors)                          | radiant                                                          |
//! |--------------------------------------------------|------------------------------------------------------------------|
//! | `KHR_materials_transmission` factor >= 0.5       | smooth dielectric, index `KHR_materials_ior` (1.5 when absent)    |
//! | metallic >= 0.5, roughness < 0.1                 | ideal mirror, reflectance = base colour                          |
//! | metallic >= 0.5, roughness >= 0.1                | Ward, `rho_d` = 0, `rho_s` = base colour, `alpha` = roughness²    |
//! | metallic < 0.5, roughness < 0.5                  | Ward, `rho_d` = 0.96 base colour, `rho_s` = 0.04, `alpha` = max(roughness², 0.01) |
//! | otherwise                                        | Lambertian, reflectance = base colour                            |
//!
//! - The base colour is glTF's `baseColorFactor` times the `COLOR_0`
//!   vertex colour and the base colour texture (spec 3.9.2); it is the
//!   conductor's normal-incidence reflectance `F0` and the dielectric's
//!   diffuse albedo (spec appendix B).
//! - glTF's dielectric specular is Fresnel with `F0 = 0.04` (spec appendix
//!   B.3.4, `ior` 1.5); the diffuse part keeps `1 - 0.04` of the energy.
//! - The microfacet roughness is `alpha = roughness²` (spec appendix B.3.2,
//!   after Burley 2012); Ward's RMS slope is taken equal to it, as Beckmann
//!   and GGX lobes of equal `alpha` are close for small `alpha` (Walter et
//!   al. 2007, "Microfacet models for refraction").
//! - metallic and transmission are thresholds at 0.5, not blends: radiant's
//!   models have no layered mix.
//! - Emission: the product of `emissiveFactor`, the emissive texture and
//!   `KHR_materials_emissive_strength` is a luminance in cd/m² (nits,
//!   KHR_materials_emissive_strength); radiant's radiance is W/(m² sr), so
//!   it is divided by [`LUMENS_PER_WATT`].
//! - `KHR_lights_punctual` point and spot intensities are candela (lm/sr,
//!   KHR_lights_punctual "Units"); radiant's intensity is W/sr, divided by
//!   the same constant.

use crate::material::{Material, MaterialError, Param, Rgb, Ward};

/// The luminous efficacy `K_m` = 683 lm/W that defines the candela (SI;
/// monochromatic 540 THz radiation): photometric quantities are divided by
/// it to give radiometric ones. It treats the light as if all of it were at
/// the eye's peak sensitivity, the convention of glTF exporters (Blender's
/// `PBR_WATTS_TO_LUMENS`).
pub const LUMENS_PER_WATT: f64 = 683.0;

/// Metallic at or above which a material is a conductor.
const METALLIC: f64 = 0.5;
/// Transmission at or above which a material is a dielectric.
const TRANSMISSION: f64 = 0.5;
/// Roughness below which a conductor is an ideal mirror.
const MIRROR_ROUGHNESS: f64 = 0.1;
/// Roughness below which a dielectric gets a glossy (Ward) coat.
const GLOSSY_ROUGHNESS: f64 = 0.5;
/// glTF's dielectric normal-incidence reflectance (spec appendix B.3.4).
const DIELECTRIC_F0: f64 = 0.04;
/// Smallest Ward roughness used: sharper lobes are better served by a
/// mirror, and tiny `alpha` makes Ward's sampling numerically stiff.
const MIN_ALPHA: f64 = MIRROR_ROUGHNESS * MIRROR_ROUGHNESS;
/// Index of refraction when `KHR_materials_ior` is absent (its default).
const DEFAULT_IOR: f64 = 1.5;

/// The metallic-roughness parameters of one glTF material, for one base
/// colour (the factor times texture and vertex colour where present).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Pbr {
    pub(super) base_colour: Rgb,
    pub(super) metallic: f64,
    pub(super) roughness: f64,
    /// `KHR_materials_transmission`'s factor (0 when absent).
    pub(super) transmission: f64,
    /// `KHR_materials_ior` (None when absent).
    pub(super) ior: Option<f64>,
}

/// The mapping of the module's table.
pub(super) fn map_pbr(p: &Pbr) -> Result<Material, MaterialError> {
    let alpha = p.roughness * p.roughness;
    if p.transmission >= TRANSMISSION {
        return Material::dielectric(p.ior.unwrap_or(DEFAULT_IOR));
    }
    if p.metallic >= METALLIC {
        if p.roughness < MIRROR_ROUGHNESS {
            return Material::mirror(p.base_colour);
        }
        return Ward::new(Rgb::BLACK, p.base_colour, alpha, alpha).map(Material::Ward);
    }
    if p.roughness < GLOSSY_ROUGHNESS {
        let (rho_d, rho_s) = (p.base_colour * (1.0 - DIELECTRIC_F0), Rgb::splat(DIELECTRIC_F0));
        let alpha = alpha.max(MIN_ALPHA);
        return Ward::new(rho_d, rho_s, alpha, alpha).map(Material::Ward);
    }
    Material::lambertian(p.base_colour)
}

/// The parameter of [`map_pbr`]'s material that the base colour texture
/// drives, and the factor between the base colour and it (the glossy
/// dielectric's diffuse part keeps `1 - 0.04`); None for the dielectric,
/// which has no colour.
pub(super) fn texture_binding(p: &Pbr) -> Option<(Param, f64)> {
    if p.transmission >= TRANSMISSION {
        return None;
    }
    if p.metallic >= METALLIC {
        return Some((Param::SpecularReflectance, 1.0));
    }
    if p.roughness < GLOSSY_ROUGHNESS {
        return Some((Param::DiffuseReflectance, 1.0 - DIELECTRIC_F0));
    }
    Some((Param::Reflectance, 1.0))
}

/// Radiance (W/(m² sr) per band) of a glTF emissive luminance (cd/m²).
pub(super) fn radiance_from_nits(nits: Rgb) -> Rgb {
    nits * (1.0 / LUMENS_PER_WATT)
}

/// Radiant intensity (W/sr per band) of a glTF light: `color` (linear,
/// per band) times `intensity` (cd).
pub(super) fn intensity_from_candela(colour: [f32; 3], candela: f32) -> Rgb {
    Rgb::from_array(colour.map(f64::from)) * (f64::from(candela) / LUMENS_PER_WATT)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pbr(metallic: f64, roughness: f64) -> Pbr {
        Pbr { base_colour: Rgb::new(0.8, 0.5, 0.2), metallic, roughness, transmission: 0.0, ior: None }
    }

    #[test]
    fn rough_dielectric_is_lambertian_with_the_base_colour() {
        assert_eq!(map_pbr(&pbr(0.0, 1.0)), Material::lambertian(Rgb::new(0.8, 0.5, 0.2)));
    }

    #[test]
    fn smooth_metal_is_a_mirror_of_the_base_colour() {
        assert_eq!(map_pbr(&pbr(1.0, 0.0)), Material::mirror(Rgb::new(0.8, 0.5, 0.2)));
    }

    #[test]
    fn rough_metal_is_ward_with_alpha_roughness_squared() {
        let Ok(Material::Ward(w)) = map_pbr(&pbr(1.0, 0.6)) else { panic!("expected Ward") };
        assert_eq!((w.rho_d(), w.rho_s()), (Rgb::BLACK, Rgb::new(0.8, 0.5, 0.2)));
        assert!((w.alpha().0 - 0.36).abs() < 1e-12 && w.alpha().0 == w.alpha().1);
    }

    /// The glossy dielectric keeps glTF's energy split: 4 % specular, the
    /// rest of the base colour diffuse, never above 1 in a band.
    #[test]
    fn glossy_dielectric_splits_four_percent_specular() {
        let Ok(Material::Ward(w)) = map_pbr(&pbr(0.0, 0.0)) else { panic!("expected Ward") };
        assert_eq!(w.rho_s(), Rgb::splat(0.04));
        assert!((w.rho_d().r - 0.8 * 0.96).abs() < 1e-12);
        assert_eq!(w.alpha().0, MIN_ALPHA);
        let white = Pbr { base_colour: Rgb::WHITE, ..pbr(0.0, 0.3) };
        assert!(map_pbr(&white).is_ok(), "0.96 + 0.04 = 1 conserves energy");
    }

    #[test]
    fn transmission_is_a_dielectric_with_the_ior_extension() {
        let glass = Pbr { transmission: 1.0, ior: Some(1.33), ..pbr(0.0, 0.0) };
        assert_eq!(map_pbr(&glass), Material::dielectric(1.33));
        assert_eq!(map_pbr(&Pbr { ior: None, ..glass }), Material::dielectric(1.5));
    }

    /// Every mapped material but the dielectric takes the base colour
    /// texture on the parameter the base colour sets: the texture's mean
    /// times the factor gives the untextured material again.
    #[test]
    fn the_texture_drives_what_the_base_colour_sets() {
        use crate::material::{Bitmap, Texture, UvTransform, Wrap};
        let grey = Rgb::splat(0.5);
        for (metallic, roughness) in [(0.0, 1.0), (0.0, 0.2), (1.0, 0.0), (1.0, 0.6)] {
            let p = pbr(metallic, roughness);
            let (param, scale) = texture_binding(&p).unwrap();
            let flat = map_pbr(&Pbr { base_colour: p.base_colour * grey, ..p }).unwrap();
            let scaled = Bitmap::new(1, 1, vec![grey * p.base_colour * scale], "t").unwrap();
            let texture = Texture::Bitmap {
                bitmap: std::sync::Arc::new(scaled),
                wrap: Wrap::Repeat,
                to_uv: UvTransform::default(),
                nearest: true,
            };
            let textured = Material::textured(map_pbr(&p).unwrap(), vec![(param, texture)]).unwrap();
            assert_eq!(*textured.at([0.5, 0.5]), flat, "metallic {metallic}, roughness {roughness}");
        }
        assert_eq!(texture_binding(&Pbr { transmission: 1.0, ..pbr(0.0, 0.0) }), None);
    }

    #[test]
    fn base_colour_above_one_is_rejected() {
        assert!(map_pbr(&Pbr { base_colour: Rgb::splat(1.2), ..pbr(0.0, 1.0) }).is_err());
    }

    /// 683 cd of white light is 1 W/sr per band.
    #[test]
    fn candela_to_watts_per_steradian() {
        let i = intensity_from_candela([1.0, 0.5, 0.0], 683.0);
        assert!((i.r - 1.0).abs() < 1e-12 && (i.g - 0.5).abs() < 1e-12 && i.b == 0.0);
        assert!((radiance_from_nits(Rgb::splat(1366.0)).g - 2.0).abs() < 1e-12);
    }
}
