//! The emitters of radiant's TOML scene format (docs/scene-format.md,
//! "Emitters"): their plain description, how it is built into an
//! [`Emitter`], and how an emitter is written back.

use super::model::Emitter;
use super::toml_scene::{Source, SpectrumDesc, TomlSceneError, build_spectrum, need, rgb, spectrum_desc, v3};
use crate::geom::{Mesh, Vec3};
use crate::material::{Bitmap, Encoding};
use crate::render::EnvironmentMap;
use glam::{DMat3, DQuat};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;
use toml::Spanned;

/// One `[[emitter]]` table.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct EmitterDesc {
    #[serde(rename = "type")]
    kind: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    surface: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    radiance: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    spectrum: Option<SpectrumDesc>,
    #[serde(skip_serializing_if = "Option::is_none")]
    position: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    intensity: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    direction: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    cone_angle: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    falloff_start: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    irradiance: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    file: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    scale: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rotate: Option<[f64; 4]>,
}

const KINDS: &str = "area, point, spot, constant, envmap, directional";

pub(super) fn build_emitter(
    item: &Spanned<EmitterDesc>,
    src: &Source,
    mesh: &Mesh,
    dir: &Path,
) -> Result<Emitter, TomlSceneError> {
    let e = item.get_ref();
    let k = e.kind.as_str();
    let fail = |m: String| src.at(item, format!("emitter: {m}"));
    match k {
        "area" => {
            let name = need(e.surface.as_ref(), "surface", k).map_err(fail)?;
            let surface = mesh.surfaces().iter().position(|s| s.name == *name);
            let surface = surface.ok_or_else(|| fail(format!("unknown surface {name:?}")))? as u32;
            let spectrum = e.spectrum.as_ref().map(build_spectrum).transpose().map_err(fail)?;
            let radiance = match (&e.radiance, &spectrum) {
                (Some(r), _) => rgb(*r),
                (None, Some(s)) => s.to_linear_srgb(),
                (None, None) => return Err(fail("type \"area\" needs `radiance` or `spectrum`".into())),
            };
            Ok(Emitter::Area { surface, radiance, spectrum })
        }
        "point" => Ok(Emitter::Point {
            position: v3(need(e.position, "position", k).map_err(fail)?),
            intensity: rgb(need(e.intensity, "intensity", k).map_err(fail)?),
        }),
        "spot" => {
            let cone = need(e.cone_angle, "cone_angle", k).map_err(fail)?;
            Ok(Emitter::Spot {
                position: v3(need(e.position, "position", k).map_err(fail)?),
                direction: v3(need(e.direction, "direction", k).map_err(fail)?),
                intensity: rgb(need(e.intensity, "intensity", k).map_err(fail)?),
                cone_angle_deg: cone,
                falloff_start_deg: e.falloff_start.unwrap_or(cone),
            })
        }
        "constant" => Ok(Emitter::Constant { radiance: rgb(need(e.radiance, "radiance", k).map_err(fail)?) }),
        "directional" => Ok(Emitter::Directional {
            direction: v3(need(e.direction, "direction", k).map_err(fail)?),
            irradiance: rgb(need(e.irradiance, "irradiance", k).map_err(fail)?),
        }),
        "envmap" => envmap(e, dir).map_err(fail),
        _ => Err(fail(format!("unknown emitter type {k:?} ({KINDS})"))),
    }
}

/// An `envmap` emitter: the image relative to the scene file, its scale
/// and an axis-angle rotation (degrees) into the world.
fn envmap(e: &EmitterDesc, dir: &Path) -> Result<Emitter, String> {
    let file = need(e.file.as_ref(), "file", "envmap")?;
    let path = crate::io::input::resolve(dir, Path::new(file)).map_err(|err| format!("{file}: {err}"))?;
    let path = std::fs::canonicalize(&path).map_err(|err| format!("{}: {err}", path.display()))?;
    let bitmap = Bitmap::read(&path, Encoding::ByFormat)?;
    let rotation = match e.rotate {
        None => DMat3::IDENTITY,
        Some([x, y, z, angle]) => {
            let axis = Vec3::new(x, y, z).try_normalize().ok_or("rotation axis is zero")?;
            DMat3::from_axis_angle(axis, angle.to_radians())
        }
    };
    let map = EnvironmentMap::new(Arc::new(bitmap), e.scale.unwrap_or(1.0), rotation)?;
    Ok(Emitter::Environment { map })
}

pub(super) fn emitter_desc(e: &Emitter, mesh: &Mesh) -> EmitterDesc {
    let base = |kind: &str| EmitterDesc { kind: kind.into(), ..Default::default() };
    match e {
        Emitter::Area { surface, radiance, spectrum } => EmitterDesc {
            surface: Some(mesh.surfaces()[*surface as usize].name.clone()),
            radiance: Some(radiance.to_array()),
            spectrum: spectrum.as_ref().map(spectrum_desc),
            ..base("area")
        },
        Emitter::Point { position, intensity } => EmitterDesc {
            position: Some(position.to_array()),
            intensity: Some(intensity.to_array()),
            ..base("point")
        },
        Emitter::Spot { position, direction, intensity, cone_angle_deg, falloff_start_deg } => EmitterDesc {
            position: Some(position.to_array()),
            direction: Some(direction.to_array()),
            intensity: Some(intensity.to_array()),
            cone_angle: Some(*cone_angle_deg),
            falloff_start: Some(*falloff_start_deg),
            ..base("spot")
        },
        Emitter::Constant { radiance } => {
            EmitterDesc { radiance: Some(radiance.to_array()), ..base("constant") }
        }
        Emitter::Directional { direction, irradiance } => EmitterDesc {
            direction: Some(direction.to_array()),
            irradiance: Some(irradiance.to_array()),
            ..base("directional")
        },
        Emitter::Environment { map } => {
            let (axis, angle) = DQuat::from_mat3(&map.world_from_map()).to_axis_angle();
            EmitterDesc {
                file: Some(map.bitmap().name().to_string()),
                scale: Some(map.scale()),
                rotate: (angle != 0.0).then(|| [axis.x, axis.y, axis.z, angle.to_degrees()]),
                ..base("envmap")
            }
        }
    }
}
