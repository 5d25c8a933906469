//! Mitsuba 3 BSDF plugins mapped onto radiant's materials, with
//! Mitsuba's defaults.
//!
//! | Mitsuba | radiant |
//! |---|---|
//! | `diffuse` | Lambertian, `reflectance` (0.5) |
//! | `conductor`, `roughconductor` | [`Conductor`](crate::material::Conductor): `eta`, `k` or a named `material` (default `none`, a perfect mirror; see [`crate::material::conductor_ior`]), `specular_reflectance`; rough: `distribution` (beckmann), `alpha` (0.1) or `alpha_u`, `alpha_v` |
//! | `dielectric` | smooth dielectric, `int_ior` (bk7) / `ext_ior` (air), numbers or names |
//! | `roughdielectric` | [`RoughDielectric`](crate::material::RoughDielectric), roughness as above |
//! | `thindielectric` | [`ThinDielectric`](crate::material::ThinDielectric) |
//! | `plastic`, `roughplastic` | [`Plastic`](crate::material::Plastic): `diffuse_reflectance` (0.5), `specular_reflectance` (1), `int_ior` (polypropylene), `nonlinear`; rough: isotropic `alpha` |
//! | `twosided` | one nested BSDF for both sides, or two (front, back) |
//! | `blendbsdf` | `weight` (0.5) between the first and the second nested BSDF |
//! | `mask` | `opacity` (0.5) over the nested BSDF |
//!
//! Textured parameters (`<texture>` or `<ref>` to one, see
//! [`super::textures`]): `diffuse.reflectance`,
//! `plastic.diffuse_reflectance`, `conductor.specular_reflectance`,
//! `blendbsdf.weight`, `mask.opacity`; a texture elsewhere stands in as its
//! mean value, with a warning naming its line (an error with `--strict`).
//! `sample_visible` is accepted and always true.

use super::MitsubaError;
use super::reader::Reader;
use crate::material::{
    Distribution, Material, Microfacet, Param, Plastic, Rgb, conductor_ior, conductor_names, dielectric_ior,
};
use roxmltree::Node;

/// BSDF plugins this importer knows.
pub(super) const SUPPORTED: &str = "diffuse, conductor, roughconductor, dielectric, roughdielectric, thindielectric, \
     plastic, roughplastic, twosided, blendbsdf, mask";

impl Reader<'_> {
    /// The material of a `<bsdf>` element; mapping notes go to `warnings`.
    pub(super) fn bsdf(&self, node: Node, warnings: &mut Vec<String>) -> Result<Material, MitsubaError> {
        let kind = self.need(node, "type")?;
        let nested = |w: &mut Vec<String>| -> Result<Vec<Material>, MitsubaError> {
            let inner = node.children().filter(|c| c.is_element() && c.tag_name().name() == "bsdf");
            inner.map(|c| self.bsdf(c, w)).collect()
        };
        let mut tex = Vec::new();
        let material = match kind.as_str() {
            "diffuse" => Material::lambertian(self.color_param(
                node,
                "reflectance",
                Param::Reflectance,
                Rgb::splat(0.5),
                &mut tex,
            )?),
            "conductor" | "roughconductor" => {
                let (eta, k) = self.conductor_index(node)?;
                let specular = self.color_param(
                    node,
                    "specular_reflectance",
                    Param::SpecularReflectance,
                    Rgb::WHITE,
                    &mut tex,
                )?;
                let rough = if kind == "roughconductor" { Some(self.roughness(node, true)?) } else { None };
                Material::conductor(eta, k, specular, rough)
            }
            "dielectric" => Material::dielectric(self.relative_ior(node, 1.5046)?),
            "roughdielectric" => {
                Material::rough_dielectric(self.relative_ior(node, 1.5046)?, self.roughness(node, true)?)
            }
            "thindielectric" => Material::thin_dielectric(self.relative_ior(node, 1.5046)?),
            "plastic" | "roughplastic" => {
                let rough = if kind == "roughplastic" { Some(self.roughness(node, false)?) } else { None };
                Plastic::new(
                    self.color_param(
                        node,
                        "diffuse_reflectance",
                        Param::DiffuseReflectance,
                        Rgb::splat(0.5),
                        &mut tex,
                    )?,
                    self.color(node, "specular_reflectance")?.unwrap_or(Rgb::WHITE),
                    self.relative_ior(node, 1.49)?,
                    self.boolean(node, "nonlinear")?,
                    rough,
                )
                .map(Material::Plastic)
            }
            "twosided" => match &nested(warnings)?[..] {
                [one] => Material::two_sided(one.clone(), one.clone()),
                [front, back] => Material::two_sided(front.clone(), back.clone()),
                _ => return Err(self.error(node, "twosided needs one or two nested <bsdf>")),
            },
            "blendbsdf" => match &nested(warnings)?[..] {
                [a, b] => Material::blend(
                    self.float_param(node, "weight", Param::Weight, 0.5, &mut tex)?,
                    a.clone(),
                    b.clone(),
                ),
                _ => return Err(self.error(node, "blendbsdf needs two nested <bsdf>")),
            },
            "mask" => match &nested(warnings)?[..] {
                [inner] => Material::mask(
                    self.float_param(node, "opacity", Param::Opacity, 0.5, &mut tex)?,
                    inner.clone(),
                ),
                _ => return Err(self.error(node, "mask needs one nested <bsdf>")),
            },
            other => {
                return Err(
                    self.error(node, format!("unsupported bsdf plugin {other:?} (supported: {SUPPORTED})"))
                );
            }
        };
        material
            .and_then(|m| Material::textured(m, tex))
            .map_err(|e| self.error(node, format!("bsdf {kind:?}: {e}")))
    }

    /// `(eta, k)` from the properties or the named `material`.
    fn conductor_index(&self, node: Node) -> Result<(Rgb, Rgb), MitsubaError> {
        if let Some(eta) = self.color(node, "eta")? {
            return Ok((eta, self.color(node, "k")?.unwrap_or(Rgb::BLACK)));
        }
        let name = self.string(node, "material")?.unwrap_or_else(|| "none".into());
        conductor_ior(&name).ok_or_else(|| {
            let names = conductor_names().join(", ");
            self.error(
                node,
                format!("conductor material {name:?} unknown (known: none, {names}; or give eta and k)"),
            )
        })
    }

    /// `distribution` (beckmann) and `alpha` (0.1) or, where the plugin
    /// allows it, `alpha_u` / `alpha_v`.
    fn roughness(&self, node: Node, anisotropic: bool) -> Result<Microfacet, MitsubaError> {
        let name = self.string(node, "distribution")?.unwrap_or_else(|| "beckmann".into());
        let d = Distribution::from_name(&name)
            .ok_or_else(|| self.error(node, format!("distribution {name:?} unknown (beckmann, ggx)")))?;
        let alpha = self.float(node, "alpha")?.unwrap_or(0.1);
        let (ax, ay) = if anisotropic {
            let ax = self.float(node, "alpha_u")?.unwrap_or(alpha);
            (ax, self.float(node, "alpha_v")?.unwrap_or(ax))
        } else {
            (alpha, alpha)
        };
        Microfacet::new(d, ax, ay).map_err(|e| self.error(node, e))
    }

    /// `int_ior / ext_ior` (`ext_ior` defaults to air).
    fn relative_ior(&self, node: Node, int_default: f64) -> Result<f64, MitsubaError> {
        Ok(self.ior(node, "int_ior", int_default)? / self.ior(node, "ext_ior", 1.00028)?)
    }

    /// An index of refraction given as a number or a name.
    fn ior(&self, node: Node, name: &str, default: f64) -> Result<f64, MitsubaError> {
        let Some(p) = self.prop(node, name)? else { return Ok(default) };
        if p.tag_name().name() != "string" {
            return Ok(self.float(node, name)?.unwrap_or(default));
        }
        let value = self.need(p, "value")?;
        dielectric_ior(&value).ok_or_else(|| {
            let names: Vec<&str> = crate::material::DIELECTRIC_IORS.iter().map(|(n, _)| *n).collect();
            self.error(p, format!("unknown {name} {value:?} (known: {})", names.join(", ")))
        })
    }
}
