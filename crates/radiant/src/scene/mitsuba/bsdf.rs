//! Mitsuba 3 BSDF plugins mapped onto radiant's materials.
//!
//! | Mitsuba | radiant | how |
//! |---|---|---|
//! | `diffuse` | Lambertian | `reflectance` (default 0.5) |
//! | `conductor` | ideal mirror | reflectance = normal-incidence Fresnel `F0` of `eta`, `k` (or of a named `material`), times `specular_reflectance` |
//! | `roughconductor` | Ward, `rho_d = 0` | `rho_s = F0`, Ward `alpha` = `alpha` / `alpha_u`, `alpha_v` (both are RMS slopes; Beckmann and GGX lobes differ in their tails) |
//! | `dielectric`, `roughdielectric` | smooth dielectric | `ior = int_ior / ext_ior`; roughness dropped (warning) |
//! | `plastic`, `roughplastic` | Ward | `rho_d = diffuse_reflectance (1 - F0)`, `rho_s = specular_reflectance F0`, `F0` of `int_ior / ext_ior`; `alpha` (smooth: 0.01) |
//! | `twosided` | its inner BSDF | radiant's opaque surfaces are one-sided: the front side (as in the file) is used (warning) |
//!
//! `F0 = ((eta - 1)^2 + k^2) / ((eta + 1)^2 + k^2)` (Born & Wolf; Siegel &
//! Howell eq. 3.59 at normal incidence). Named conductors use linear-sRGB
//! `F0` values from Hoffman's table (Real-Time Rendering, 4th ed., table
//! 9.2); named dielectrics use the index table of Mitsuba 3's manual.

use super::MitsubaError;
use super::reader::Reader;
use crate::material::{Material, Rgb, Ward};
use roxmltree::Node;

/// BSDF plugins this importer knows.
pub(super) const SUPPORTED: &str =
    "diffuse, conductor, roughconductor, dielectric, roughdielectric, plastic, roughplastic, twosided";

/// Indices of refraction by name (Mitsuba 3 manual, "IOR values").
const IORS: &[(&str, f64)] = &[
    ("vacuum", 1.0),
    ("helium", 1.00004),
    ("hydrogen", 1.00013),
    ("air", 1.00028),
    ("carbon dioxide", 1.00045),
    ("water", 1.3330),
    ("acetone", 1.36),
    ("ethanol", 1.361),
    ("carbon tetrachloride", 1.461),
    ("glycerol", 1.4729),
    ("benzene", 1.501),
    ("silicone oil", 1.52045),
    ("bromine", 1.661),
    ("water ice", 1.31),
    ("fused quartz", 1.458),
    ("pyrex", 1.470),
    ("acrylic glass", 1.49),
    ("polypropylene", 1.49),
    ("bk7", 1.5046),
    ("sodium chloride", 1.544),
    ("amber", 1.55),
    ("pet", 1.575),
    ("diamond", 2.419),
];

/// Normal-incidence reflectance of named conductors (linear sRGB).
const CONDUCTORS: &[(&str, [f64; 3])] = &[
    ("none", [1.0, 1.0, 1.0]),
    ("Au", [1.0, 0.71, 0.29]),
    ("Ag", [0.95, 0.93, 0.88]),
    ("Al", [0.91, 0.92, 0.92]),
    ("Cu", [0.95, 0.64, 0.54]),
];

/// Normal-incidence Fresnel reflectance of a dielectric of relative index `eta`.
fn f0_dielectric(eta: f64) -> f64 {
    ((eta - 1.0) / (eta + 1.0)).powi(2)
}

impl Reader<'_> {
    /// The material of a `<bsdf>` element; mapping notes go to `warnings`.
    pub(super) fn bsdf(&self, node: Node, warnings: &mut Vec<String>) -> Result<Material, MitsubaError> {
        let kind = self.need(node, "type")?;
        let note =
            |w: &mut Vec<String>, what: &str| w.push(format!("{}: bsdf {kind:?}: {what}", self.place(node)));
        let material = match kind.as_str() {
            "twosided" => {
                note(warnings, "radiant's surfaces are one-sided; the front side is used");
                let inner = node.children().find(|c| c.is_element() && c.tag_name().name() == "bsdf");
                let inner = inner.ok_or_else(|| self.error(node, "twosided needs a nested <bsdf>"))?;
                return self.bsdf(inner, warnings);
            }
            "diffuse" => Material::lambertian(self.color(node, "reflectance")?.unwrap_or(Rgb::splat(0.5))),
            "conductor" => Material::mirror(self.conductor_f0(node)?),
            "roughconductor" => {
                let (ax, ay) = self.alphas(node, 0.1)?;
                note(warnings, "microfacet lobe mapped to Ward's with the same alpha");
                Ward::new(Rgb::BLACK, self.conductor_f0(node)?, ax, ay).map(Material::Ward)
            }
            "dielectric" | "roughdielectric" => {
                if kind == "roughdielectric" {
                    note(warnings, "roughness dropped: mapped to the smooth dielectric");
                }
                Material::dielectric(self.ior(node, "int_ior", 1.5046)? / self.ior(node, "ext_ior", 1.00028)?)
            }
            "plastic" | "roughplastic" => {
                let alpha = if kind == "plastic" { 0.01 } else { self.alphas(node, 0.1)?.0 };
                note(warnings, "mapped to Ward (diffuse + glossy lobe, Fresnel at normal incidence)");
                let eta = self.ior(node, "int_ior", 1.49)? / self.ior(node, "ext_ior", 1.00028)?;
                let f0 = f0_dielectric(eta);
                let kd = self.color(node, "diffuse_reflectance")?.unwrap_or(Rgb::splat(0.5));
                let ks = self.color(node, "specular_reflectance")?.unwrap_or(Rgb::WHITE);
                Ward::new(kd * (1.0 - f0), ks * f0, alpha, alpha).map(Material::Ward)
            }
            other => {
                return Err(
                    self.error(node, format!("unsupported bsdf plugin {other:?} (supported: {SUPPORTED})"))
                );
            }
        };
        material.map_err(|e| self.error(node, format!("bsdf {kind:?}: {e}")))
    }

    fn conductor_f0(&self, node: Node) -> Result<Rgb, MitsubaError> {
        let scale = self.color(node, "specular_reflectance")?.unwrap_or(Rgb::WHITE);
        let f0 = match (self.color(node, "eta")?, self.color(node, "k")?) {
            (Some(eta), k) => {
                let k = k.unwrap_or(Rgb::BLACK);
                let band = |n: f64, k: f64| ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k);
                Rgb::new(band(eta.r, k.r), band(eta.g, k.g), band(eta.b, k.b))
            }
            (None, _) => {
                let name = self.string(node, "material")?.unwrap_or_else(|| "none".into());
                let known = CONDUCTORS.iter().find(|(n, _)| *n == name).map(|(_, f)| Rgb::from_array(*f));
                known.ok_or_else(|| {
                    let names: Vec<&str> = CONDUCTORS.iter().map(|(n, _)| *n).collect();
                    self.error(
                        node,
                        format!(
                            "conductor material {name:?} unknown (known: {}; or give eta and k)",
                            names.join(", ")
                        ),
                    )
                })?
            }
        };
        Ok(f0 * scale)
    }

    fn alphas(&self, node: Node, default: f64) -> Result<(f64, f64), MitsubaError> {
        let alpha = self.float(node, "alpha")?.unwrap_or(default);
        let ax = self.float(node, "alpha_u")?.unwrap_or(alpha);
        Ok((ax, self.float(node, "alpha_v")?.unwrap_or(ax)))
    }

    /// An index of refraction given as a number or a name.
    fn ior(&self, node: Node, name: &str, default: f64) -> Result<f64, MitsubaError> {
        let Some(p) = self.prop(node, name) else { return Ok(default) };
        if p.tag_name().name() != "string" {
            return Ok(self.float(node, name)?.unwrap_or(default));
        }
        let value = self.need(p, "value")?;
        IORS.iter().find(|(n, _)| n.eq_ignore_ascii_case(&value)).map(|(_, v)| *v).ok_or_else(|| {
            let names: Vec<&str> = IORS.iter().map(|(n, _)| *n).collect();
            self.error(p, format!("unknown {name} {value:?} (known: {})", names.join(", ")))
        })
    }
}
