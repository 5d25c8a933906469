//! The materials of radiant's TOML scene format (docs/scene-format.md,
//! "Materials"): their plain description, how it is built into a
//! [`Material`], and how a material is written back. Composite materials
//! (`twosided`, `blend`, `mask`) hold their parts as inline tables.

use super::model::NamedMaterial;
use super::toml_scene::{SpectrumDesc, need, rgb, spectrum_desc};
use crate::material::{
    Conductor, Distribution, Material, Microfacet, Phong, Plastic, SandfordRobertson, Ward,
    WardNormalisation, conductor_ior,
};
use serde::{Deserialize, Serialize};

/// One `[materials.NAME]` table (or an inline part of a composite).
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MaterialDesc {
    #[serde(rename = "type")]
    kind: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    reflectance: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ior: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    kd: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ks: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    exponent: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rho_d: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rho_s: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    alpha_x: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    alpha_y: Option<f64>,
    /// Ward: `"bounded"` (default) or `"ward1992"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    normalisation: Option<String>,
    /// Sandford-Robertson: hemispherical emissivity.
    #[serde(skip_serializing_if = "Option::is_none")]
    epsilon: Option<[f64; 3]>,
    /// Sandford-Robertson: lobe width.
    #[serde(skip_serializing_if = "Option::is_none")]
    e: Option<f64>,
    /// `ggx` (default) or `beckmann`.
    #[serde(skip_serializing_if = "Option::is_none")]
    distribution: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    metal: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    eta: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    k: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    specular: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    diffuse: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    nonlinear: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    weight: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    opacity: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    front: Option<Box<MaterialDesc>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    back: Option<Box<MaterialDesc>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    a: Option<Box<MaterialDesc>>,
    /// A blend's second part, or Sandford-Robertson's grazing parameter.
    #[serde(skip_serializing_if = "Option::is_none")]
    b: Option<NumberOrPart>,
    #[serde(skip_serializing_if = "Option::is_none")]
    inner: Option<Box<MaterialDesc>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) spectrum: Option<SpectrumDesc>,
}

/// `b`: a number (Sandford-Robertson's `b`) or an inline material (a
/// blend's second part).
#[derive(Debug, Deserialize, Serialize)]
#[serde(untagged)]
enum NumberOrPart {
    Number(f64),
    Part(Box<MaterialDesc>),
}

const KINDS: &str = "diffuse, mirror, dielectric, phong, ward, sandford-robertson, conductor, rough_dielectric, \
                     thin_dielectric, plastic, twosided, blend, mask";

/// The roughness of a microfacet material: none without `alpha_x`.
fn roughness(m: &MaterialDesc) -> Result<Option<Microfacet>, String> {
    let Some(ax) = m.alpha_x else { return Ok(None) };
    let name = m.distribution.as_deref().unwrap_or("ggx");
    let d = Distribution::from_name(name)
        .ok_or_else(|| format!("unknown distribution {name:?} (ggx, beckmann)"))?;
    Microfacet::new(d, ax, m.alpha_y.unwrap_or(ax)).map(Some)
}

fn part(p: &Option<Box<MaterialDesc>>, what: &str, kind: &str) -> Result<Material, String> {
    build_material(need(p.as_deref(), what, kind)?)
}

pub(super) fn build_material(m: &MaterialDesc) -> Result<Material, String> {
    let k = m.kind.as_str();
    let result = match k {
        "diffuse" => Material::lambertian(rgb(need(m.reflectance, "reflectance", k)?)),
        "mirror" => Material::mirror(rgb(m.reflectance.unwrap_or([1.0; 3]))),
        "dielectric" => Material::dielectric(need(m.ior, "ior", k)?),
        "phong" => {
            Phong::new(rgb(need(m.kd, "kd", k)?), rgb(need(m.ks, "ks", k)?), need(m.exponent, "exponent", k)?)
                .map(Material::Phong)
        }
        "ward" => {
            let ax = need(m.alpha_x, "alpha_x", k)?;
            let ay = m.alpha_y.unwrap_or(ax);
            let normalisation = match m.normalisation.as_deref() {
                None | Some("bounded") => WardNormalisation::BoundedAlbedo,
                Some("ward1992") => WardNormalisation::Ward1992,
                Some(other) => {
                    return Err(format!("unknown Ward normalisation {other:?} (bounded, ward1992)"));
                }
            };
            Ward::new(rgb(need(m.rho_d, "rho_d", k)?), rgb(need(m.rho_s, "rho_s", k)?), ax, ay)
                .map(|w| Material::Ward(w.with_normalisation(normalisation)))
        }
        "sandford-robertson" => {
            let b = match &m.b {
                Some(NumberOrPart::Number(b)) => *b,
                Some(NumberOrPart::Part(_)) => {
                    return Err("type \"sandford-robertson\": `b` must be a number".into());
                }
                None => return Err("type \"sandford-robertson\" needs `b`".into()),
            };
            SandfordRobertson::new(
                rgb(need(m.rho_d, "rho_d", k)?),
                rgb(need(m.epsilon, "epsilon", k)?),
                b,
                need(m.e, "e", k)?,
            )
            .map(Material::SandfordRobertson)
        }
        "conductor" => {
            let (eta, kk) = match (&m.metal, m.eta, m.k) {
                (Some(name), None, None) => {
                    conductor_ior(name).ok_or_else(|| format!("unknown metal {name:?}"))?
                }
                (None, Some(e), kk) => (rgb(e), rgb(kk.unwrap_or([0.0; 3]))),
                _ => return Err("type \"conductor\" needs `metal` or `eta` (and `k`), not both".into()),
            };
            Material::conductor(eta, kk, rgb(m.specular.unwrap_or([1.0; 3])), roughness(m)?)
        }
        "rough_dielectric" => {
            let r = roughness(m)?.ok_or("type \"rough_dielectric\" needs `alpha_x`")?;
            Material::rough_dielectric(need(m.ior, "ior", k)?, r)
        }
        "thin_dielectric" => Material::thin_dielectric(need(m.ior, "ior", k)?),
        "plastic" => Plastic::new(
            rgb(m.diffuse.unwrap_or([0.5; 3])),
            rgb(m.specular.unwrap_or([1.0; 3])),
            m.ior.unwrap_or(1.49),
            m.nonlinear.unwrap_or(false),
            roughness(m)?,
        )
        .map(Material::Plastic),
        "twosided" => {
            let front = part(&m.front, "front", k)?;
            let back = if m.back.is_some() { part(&m.back, "back", k)? } else { front.clone() };
            Material::two_sided(front, back)
        }
        "blend" => {
            let second = match &m.b {
                Some(NumberOrPart::Part(p)) => build_material(p)?,
                Some(NumberOrPart::Number(_)) => {
                    return Err("type \"blend\": `b` must be a material table".into());
                }
                None => return Err("type \"blend\" needs `b`".into()),
            };
            Material::blend(need(m.weight, "weight", k)?, part(&m.a, "a", k)?, second)
        }
        "mask" => Material::mask(need(m.opacity, "opacity", k)?, part(&m.inner, "inner", k)?),
        _ => return Err(format!("unknown material type {k:?} ({KINDS})")),
    };
    result.map_err(|e| e.to_string())
}

fn rough_desc(r: Option<Microfacet>, base: MaterialDesc) -> MaterialDesc {
    let Some(r) = r else { return base };
    let name = match r.distribution {
        Distribution::Ggx => "ggx",
        Distribution::Beckmann => "beckmann",
    };
    MaterialDesc {
        alpha_x: Some(r.alpha_x),
        alpha_y: Some(r.alpha_y),
        distribution: Some(name.into()),
        ..base
    }
}

fn boxed(m: &Material) -> Option<Box<MaterialDesc>> {
    Some(Box::new(desc(m)))
}

fn desc(m: &Material) -> MaterialDesc {
    let base = |kind: &str| MaterialDesc { kind: kind.into(), ..Default::default() };
    match m {
        Material::Lambertian(l) => {
            MaterialDesc { reflectance: Some(l.reflectance.to_array()), ..base("diffuse") }
        }
        Material::Mirror(l) => MaterialDesc { reflectance: Some(l.reflectance.to_array()), ..base("mirror") },
        Material::Dielectric(d) => MaterialDesc { ior: Some(d.ior), ..base("dielectric") },
        Material::Phong(p) => MaterialDesc {
            kd: Some(p.kd().to_array()),
            ks: Some(p.ks().to_array()),
            exponent: Some(p.exponent()),
            ..base("phong")
        },
        Material::Ward(w) => MaterialDesc {
            rho_d: Some(w.rho_d().to_array()),
            rho_s: Some(w.rho_s().to_array()),
            alpha_x: Some(w.alpha().0),
            alpha_y: Some(w.alpha().1),
            normalisation: (w.normalisation() == WardNormalisation::Ward1992).then(|| "ward1992".into()),
            ..base("ward")
        },
        Material::SandfordRobertson(m) => MaterialDesc {
            rho_d: Some(m.rho_d().to_array()),
            epsilon: Some(m.epsilon().to_array()),
            b: Some(NumberOrPart::Number(m.b())),
            e: Some(m.e()),
            ..base("sandford-robertson")
        },
        Material::Conductor(Conductor { eta, k, specular, roughness }) => rough_desc(
            *roughness,
            MaterialDesc {
                eta: Some(eta.to_array()),
                k: Some(k.to_array()),
                specular: Some(specular.to_array()),
                ..base("conductor")
            },
        ),
        Material::RoughDielectric(d) => {
            rough_desc(Some(d.roughness), MaterialDesc { ior: Some(d.ior), ..base("rough_dielectric") })
        }
        Material::ThinDielectric(d) => MaterialDesc { ior: Some(d.ior), ..base("thin_dielectric") },
        Material::Plastic(p) => rough_desc(
            p.roughness(),
            MaterialDesc {
                diffuse: Some(p.diffuse().to_array()),
                specular: Some(p.specular().to_array()),
                ior: Some(p.ior()),
                nonlinear: Some(p.nonlinear()),
                ..base("plastic")
            },
        ),
        Material::TwoSided(t) => {
            MaterialDesc { front: boxed(&t.front), back: boxed(&t.back), ..base("twosided") }
        }
        Material::Blend(b) => {
            let second = boxed(&b.b).map(NumberOrPart::Part);
            MaterialDesc { weight: Some(b.weight), a: boxed(&b.a), b: second, ..base("blend") }
        }
        Material::Mask(m) => {
            MaterialDesc { opacity: Some(m.opacity), inner: boxed(&m.inner), ..base("mask") }
        }
        // The format has no textures: a textured material is written with
        // the textures' mean values.
        Material::Textured(t) => desc(&t.base),
    }
}

pub(super) fn material_desc(m: &NamedMaterial) -> MaterialDesc {
    MaterialDesc { spectrum: m.spectrum.as_ref().map(spectrum_desc), ..desc(&m.material) }
}
