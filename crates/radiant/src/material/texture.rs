//! Textures: material parameters that vary over a surface with its
//! texture coordinates `uv` (Mitsuba 3's `bitmap` and `checkerboard`), and
//! the materials they are bound to.
//!
//! - `bitmap`: a [`Bitmap`] looked up bilinearly (or at the nearest texel)
//!   with a wrap mode, after the `to_uv` affine map.
//! - `checkerboard`: after `to_uv`, `color0` where the fractional parts of
//!   `u` and `v` are both below or both above 1/2, `color1` elsewhere (a
//!   2 x 2 checker per unit square, as Mitsuba 3's).
//!
//! A [`Textured`] material is a base material with some parameters bound
//! to textures; [`Material::at`] resolves them at a point. Float-valued
//! parameters (a blend's weight, a mask's opacity) take the luminance of
//! the texture's colour, as Mitsuba evaluates a colour texture as a float.

use super::{Bitmap, Material, MaterialError, NormalMap, Rgb, Wrap};
use std::borrow::Cow;
use std::sync::Arc;

/// An affine map of texture coordinates, `uv' = A uv + b`, rows `[a, b, c]`
/// giving `u' = a u + b v + c`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform(pub [[f64; 3]; 2]);

impl Default for UvTransform {
    fn default() -> Self {
        UvTransform([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    }
}

impl UvTransform {
    pub fn apply(&self, uv: [f64; 2]) -> [f64; 2] {
        let [r, s] = self.0;
        [r[0] * uv[0] + r[1] * uv[1] + r[2], s[0] * uv[0] + s[1] * uv[1] + s[2]]
    }
}

/// A colour that varies with texture coordinates.
#[derive(Clone, Debug, PartialEq)]
pub enum Texture {
    Bitmap { bitmap: Arc<Bitmap>, wrap: Wrap, to_uv: UvTransform, nearest: bool },
    Checkerboard { color0: Rgb, color1: Rgb, to_uv: UvTransform },
}

impl Texture {
    /// The colour at texture coordinates `uv`.
    pub fn eval(&self, uv: [f64; 2]) -> Rgb {
        match self {
            Texture::Bitmap { bitmap, wrap, to_uv, nearest } => {
                let [u, v] = to_uv.apply(uv);
                if *nearest {
                    let (x, y) = (u * bitmap.width() as f64, v * bitmap.height() as f64);
                    bitmap.texel(x.floor() as i64, y.floor() as i64, *wrap)
                } else {
                    bitmap.eval_uv([u, v], *wrap)
                }
            }
            Texture::Checkerboard { color0, color1, to_uv } => {
                let [u, v] = to_uv.apply(uv);
                let (hu, hv) = (u - u.floor() > 0.5, v - v.floor() > 0.5);
                if hu == hv { *color0 } else { *color1 }
            }
        }
    }

    /// The texture times `scale` (per band): a factor a format multiplies
    /// its texture by (glTF's `baseColorFactor`, MTL's `Kd`); a bitmap's
    /// texels are scaled once, here, rather than at every lookup.
    pub fn scaled(&self, scale: Rgb) -> Texture {
        if scale == Rgb::WHITE {
            return self.clone();
        }
        match self {
            Texture::Bitmap { bitmap, wrap, to_uv, nearest } => Texture::Bitmap {
                bitmap: Arc::new(bitmap.scaled(scale)),
                wrap: *wrap,
                to_uv: *to_uv,
                nearest: *nearest,
            },
            Texture::Checkerboard { color0, color1, to_uv } => {
                Texture::Checkerboard { color0: *color0 * scale, color1: *color1 * scale, to_uv: *to_uv }
            }
        }
    }

    /// The mean colour over the texture (what a surface looks like from
    /// afar; used where no coordinates are known).
    pub fn mean(&self) -> Rgb {
        match self {
            Texture::Bitmap { bitmap, .. } => bitmap.mean(),
            Texture::Checkerboard { color0, color1, .. } => (*color0 + *color1) * 0.5,
        }
    }
}

/// The material parameters a texture may drive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Param {
    /// A Lambertian's albedo.
    Reflectance,
    /// A plastic's substrate albedo; Ward's `rho_d`, Phong's `kd`.
    DiffuseReflectance,
    /// A conductor's specular scale; a mirror's reflectance, Ward's
    /// `rho_s`.
    SpecularReflectance,
    /// A blend's weight (luminance).
    Weight,
    /// A mask's opacity (luminance).
    Opacity,
}

/// A material with textured parameters and, optionally, a normal map.
#[derive(Clone, Debug, PartialEq)]
pub struct Textured {
    pub base: Material,
    pub bindings: Vec<(Param, Texture)>,
    /// Tilts the shading frame per point ([`Material::normal_map`]); the
    /// BSDF itself is `base`'s.
    pub normal_map: Option<NormalMap>,
}

/// Sets one parameter of `m` to `value` (colours clamped to [0, 1]).
fn set(m: &mut Material, p: Param, value: Rgb) -> Result<(), MaterialError> {
    let colour = value.map(|c| c.clamp(0.0, 1.0));
    let fraction = value.luminance().clamp(0.0, 1.0);
    match (m, p) {
        (Material::Lambertian(l), Param::Reflectance) => l.reflectance = colour,
        (Material::Plastic(pl), Param::DiffuseReflectance) => *pl = pl.with_diffuse(colour),
        (Material::Conductor(c), Param::SpecularReflectance) => c.specular = colour,
        (Material::Mirror(m), Param::SpecularReflectance) => m.reflectance = colour,
        (Material::Ward(w), Param::DiffuseReflectance) => *w = w.with_rho_d(colour),
        (Material::Ward(w), Param::SpecularReflectance) => *w = w.with_rho_s(colour),
        (Material::Phong(ph), Param::DiffuseReflectance) => *ph = ph.with_kd(colour),
        (Material::Blend(b), Param::Weight) => b.weight = fraction,
        (Material::Mask(k), Param::Opacity) => k.opacity = fraction,
        (other, p) => {
            return Err(MaterialError::Parameter(format!("{p:?} cannot be textured on {}", kind(other))));
        }
    }
    Ok(())
}

fn kind(m: &Material) -> &'static str {
    match m {
        Material::Lambertian(_) => "a diffuse material",
        Material::Plastic(_) => "a plastic",
        Material::Conductor(_) => "a conductor",
        Material::Mirror(_) => "a mirror",
        Material::Ward(_) => "a Ward material",
        Material::Phong(_) => "a Phong material",
        Material::Blend(_) => "a blend",
        Material::Mask(_) => "a mask",
        _ => "this material",
    }
}

impl Material {
    /// `base` with parameters bound to textures; checked (each parameter
    /// must exist on `base`). Untextured uses see the textures' means.
    pub fn textured(base: Material, bindings: Vec<(Param, Texture)>) -> Result<Material, MaterialError> {
        let mut mean = base.clone();
        for (p, t) in &bindings {
            set(&mut mean, *p, t.mean())?;
        }
        if bindings.is_empty() {
            return Ok(base);
        }
        Ok(Material::Textured(Box::new(Textured { base: mean, bindings, normal_map: None })))
    }

    /// `m` with the normal map `map` (replacing one it had).
    pub fn normal_mapped(m: Material, map: NormalMap) -> Material {
        match m {
            Material::Textured(mut t) => {
                t.normal_map = Some(map);
                Material::Textured(t)
            }
            base => {
                Material::Textured(Box::new(Textured { base, bindings: Vec::new(), normal_map: Some(map) }))
            }
        }
    }

    /// The normal map that tilts the shading frame of this material (of
    /// its front side for a two-sided one), if any.
    pub fn normal_map(&self) -> Option<&NormalMap> {
        match self {
            Material::Textured(t) => t.normal_map.as_ref(),
            Material::TwoSided(t) => t.front.normal_map(),
            _ => None,
        }
    }

    /// True when some part of the material is textured.
    pub fn is_textured(&self) -> bool {
        match self {
            Material::Textured(_) => true,
            Material::TwoSided(t) => t.front.is_textured() || t.back.is_textured(),
            Material::Blend(b) => b.a.is_textured() || b.b.is_textured(),
            Material::Mask(m) => m.inner.is_textured(),
            _ => false,
        }
    }

    /// The material at texture coordinates `uv`: itself when untextured,
    /// else a copy with every texture looked up.
    pub fn at(&self, uv: [f64; 2]) -> Cow<'_, Material> {
        if !self.is_textured() {
            return Cow::Borrowed(self);
        }
        Cow::Owned(self.resolved(uv))
    }

    fn resolved(&self, uv: [f64; 2]) -> Material {
        match self {
            Material::Textured(t) => {
                let mut m = t.base.resolved(uv);
                for (p, tex) in &t.bindings {
                    // Checked when the binding was made.
                    let _ = set(&mut m, *p, tex.eval(uv));
                }
                m
            }
            Material::TwoSided(t) => Material::TwoSided(Box::new(super::TwoSided {
                front: t.front.resolved(uv),
                back: t.back.resolved(uv),
            })),
            Material::Blend(b) => Material::Blend(Box::new(super::Blend {
                weight: b.weight,
                a: b.a.resolved(uv),
                b: b.b.resolved(uv),
            })),
            Material::Mask(m) => {
                Material::Mask(Box::new(super::Mask { opacity: m.opacity, inner: m.inner.resolved(uv) }))
            }
            other => other.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkerboard_alternates_per_half_unit() {
        let t = Texture::Checkerboard {
            color0: Rgb::splat(0.2),
            color1: Rgb::splat(0.4),
            to_uv: UvTransform([[8.0, 0.0, 0.0], [0.0, 8.0, 0.0]]),
        };
        assert_eq!(t.eval([0.01, 0.01]), Rgb::splat(0.2));
        assert_eq!(t.eval([0.07, 0.01]), Rgb::splat(0.4));
        assert_eq!(t.eval([0.07, 0.07]), Rgb::splat(0.2));
        assert_eq!(t.eval([-0.01, 0.01]), Rgb::splat(0.4));
        assert!(t.mean().to_array().iter().all(|c| (c - 0.3).abs() < 1e-15), "{:?}", t.mean());
        let half = Rgb::new(0.5, 1.0, 0.25);
        assert_eq!(t.scaled(half).eval([0.07, 0.01]), Rgb::splat(0.4) * half);
        let bitmap = Arc::new(Bitmap::new(2, 1, vec![Rgb::splat(0.2), Rgb::splat(0.6)], "b").unwrap());
        let b = Texture::Bitmap { bitmap, wrap: Wrap::Repeat, to_uv: UvTransform::default(), nearest: false };
        for u in [0.1, 0.5, 0.8] {
            let (scaled, direct) = (b.scaled(half).eval([u, 0.5]), b.eval([u, 0.5]) * half);
            assert!((scaled - direct).map(f64::abs).max_component() < 1e-15, "{u}: {scaled:?} vs {direct:?}");
        }
    }

    #[test]
    fn textured_materials_resolve_per_point_and_average_elsewhere() {
        let t = Texture::Checkerboard {
            color0: Rgb::splat(0.2),
            color1: Rgb::splat(0.6),
            to_uv: UvTransform::default(),
        };
        let m = Material::textured(
            Material::lambertian(Rgb::WHITE).unwrap(),
            vec![(Param::Reflectance, t.clone())],
        )
        .unwrap();
        assert_eq!(*m.at([0.75, 0.25]), Material::lambertian(Rgb::splat(0.6)).unwrap());
        assert_eq!(m.split().weak, Rgb::splat(0.4), "the untextured view is the mean");
        let two = Material::two_sided(m.clone(), m).unwrap();
        let Material::TwoSided(t2) = two.at([0.25, 0.25]).into_owned() else { panic!() };
        assert_eq!(t2.back, Material::lambertian(Rgb::splat(0.2)).unwrap());
        let mirror = Material::mirror(Rgb::WHITE).unwrap();
        assert!(Material::textured(mirror, vec![(Param::Reflectance, t)]).is_err());
    }

    /// Diffuse textures of Phong and Ward materials keep each point's
    /// reflectances energy-conserving (`kd + ks <= 1` per band).
    #[test]
    fn textured_phong_and_ward_stay_within_energy() {
        let bright = Texture::Checkerboard {
            color0: Rgb::splat(0.3),
            color1: Rgb::splat(0.95),
            to_uv: UvTransform::default(),
        };
        let phong =
            Material::Phong(super::super::Phong::new(Rgb::splat(0.5), Rgb::splat(0.2), 10.0).unwrap());
        let m = Material::textured(phong, vec![(Param::DiffuseReflectance, bright.clone())]).unwrap();
        let Material::Phong(dark) = m.at([0.25, 0.25]).into_owned() else { panic!() };
        let Material::Phong(lit) = m.at([0.75, 0.25]).into_owned() else { panic!() };
        assert_eq!((dark.kd(), lit.kd(), lit.ks()), (Rgb::splat(0.3), Rgb::splat(0.8), Rgb::splat(0.2)));
        let ward = Material::Ward(super::super::Ward::new(Rgb::BLACK, Rgb::splat(0.5), 0.2, 0.2).unwrap());
        let m = Material::textured(ward, vec![(Param::SpecularReflectance, bright)]).unwrap();
        let Material::Ward(w) = m.at([0.75, 0.25]).into_owned() else { panic!() };
        assert_eq!((w.rho_d(), w.rho_s()), (Rgb::BLACK, Rgb::splat(0.95)));
    }
}
