//! Keyframes in radiant's TOML scene format (docs/guide/animation.md):
//! `[[animation]]` tables beside the scene's `[camera]`, `[[shape]]` and
//! `[[emitter]]`, each moving surfaces, one point or spot light, or the
//! camera:
//!
//! ```toml
//! [[animation]]
//! surfaces = ["slider"]           # surface names; "name" also takes "name/part"
//! interpolation = "smooth"        # step, linear (default) or smooth
//! times = [0.0, 1.0, 2.0]         # seconds, increasing
//! translate = [[0, 0, 0], [-100, 0, 0], [-250, 0, 0]]
//! rotate = [[0, 1, 0, 0], [0, 1, 0, 30], [0, 1, 0, 30]]   # axis, degrees
//! scale = [1, 1, 1.2]             # or [sx, sy, sz] per key
//! pivot = [400, 0, 300]           # default: the centre of what moves
//! ```
//!
//! Each key is an offset from the scene as loaded, about the pivot:
//! M(t) = Tr(c) T(t) R(t) S(t) Tr(-c) ([`Motion::about_pivot`]). Every
//! channel given has one value per time; channels left out stay at rest.
//! Rotations between keys turn the short way (keys more than 180 degrees
//! apart need a key between them). Errors name the file and the line of
//! the `[[animation]]` table.

use super::motion::{Animation, Motion, Target, Trs, TrsTracks};
use super::pose::AnimatedScene;
use super::track::{Interpolation, Track};
use crate::geom::{Aabb, SurfaceId};
use crate::scene::{Emitter, Scene, SceneFileError, SceneLoadError};
use glam::{DQuat, DVec3};
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

/// The keyframe tables of a scene file; everything else in it is the
/// scene's ([`crate::scene::parse_scene`]).
#[derive(Debug, Deserialize)]
struct KeyedFile {
    #[serde(default)]
    animation: Vec<Spanned<MotionDesc>>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum ScaleKey {
    Uniform(f64),
    PerAxis([f64; 3]),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MotionDesc {
    #[serde(default)]
    surfaces: Vec<String>,
    #[serde(default)]
    camera: bool,
    /// Index of a point or spot light among the `[[emitter]]` tables, from 0.
    emitter: Option<usize>,
    pivot: Option<[f64; 3]>,
    #[serde(default = "linear")]
    interpolation: String,
    times: Vec<f64>,
    translate: Option<Vec<[f64; 3]>>,
    rotate: Option<Vec<[f64; 4]>>,
    scale: Option<Vec<ScaleKey>>,
}

fn linear() -> String {
    "linear".into()
}

/// Loads an animated scene from a TOML scene file (its `[[animation]]`
/// keys) or a `.gltf` / `.glb` file (its node animations,
/// [`crate::scene::GltfScene::animation`]), with the loader's warnings.
pub fn load_animated(path: &Path) -> Result<(AnimatedScene, Vec<String>), SceneLoadError> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if matches!(ext.as_deref(), Some("gltf" | "glb")) {
        let loaded = crate::scene::load_gltf(path)?;
        return Ok((AnimatedScene { scene: loaded.scene, animation: loaded.animation }, loaded.warnings));
    }
    Ok((load_animated_scene(path)?, Vec::new()))
}

/// Loads a scene file and its keyframes.
pub fn load_animated_scene(path: &Path) -> Result<AnimatedScene, SceneFileError> {
    let text = crate::io::input::read_to_string(path)
        .map_err(|source| SceneFileError::Io { file: path.into(), source })?;
    parse_animated_scene(&text, path)
}

/// Parses scene text and its keyframes; `file` names it in errors.
pub fn parse_animated_scene(text: &str, file: &Path) -> Result<AnimatedScene, SceneFileError> {
    let scene = crate::scene::parse_scene(text, file)?;
    let line = |offset: usize| text[..offset.min(text.len())].matches('\n').count() + 1;
    let fail = |offset: usize, message: String| SceneFileError::Invalid {
        file: file.into(),
        line: line(offset),
        message,
    };
    let keyed: KeyedFile =
        toml::from_str(text).map_err(|e| fail(e.span().map_or(0, |s| s.start), e.message().to_string()))?;
    let motions = keyed
        .animation
        .iter()
        .map(|m| motion(m.get_ref(), &scene).map_err(|e| fail(m.span().start, format!("animation: {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(AnimatedScene { scene, animation: Animation { motions } })
}

/// One `[[animation]]` table as a target and its motion.
fn motion(desc: &MotionDesc, scene: &Scene) -> Result<(Target, Motion), String> {
    let (target, centre) = target(desc, scene)?;
    let interpolation = Interpolation::from_name(&desc.interpolation)
        .ok_or_else(|| format!("unknown interpolation {:?} (step, linear, smooth)", desc.interpolation))?;
    let times = desc.times.clone();
    let track = |name: &str, n: usize| {
        if n == times.len() { Ok(()) } else { Err(format!("{name} has {n} keys for {} times", times.len())) }
    };
    let translation = match &desc.translate {
        Some(keys) => {
            track("translate", keys.len())?;
            let values = keys.iter().map(|k| DVec3::from_array(*k)).collect();
            Some(Track::new(times.clone(), values, interpolation).map_err(|e| format!("translate: {e}"))?)
        }
        None => None,
    };
    let rotation = match &desc.rotate {
        Some(keys) => {
            track("rotate", keys.len())?;
            let values = keys.iter().map(|k| axis_angle(*k)).collect::<Result<Vec<_>, _>>()?;
            Some(Track::new(times.clone(), values, interpolation).map_err(|e| format!("rotate: {e}"))?)
        }
        None => None,
    };
    let scale = match &desc.scale {
        Some(keys) => {
            track("scale", keys.len())?;
            let values: Vec<DVec3> = keys
                .iter()
                .map(|k| match k {
                    ScaleKey::Uniform(s) => DVec3::splat(*s),
                    ScaleKey::PerAxis(a) => DVec3::from_array(*a),
                })
                .collect();
            if let Some(k) = values.iter().position(|s| !(s.x > 0.0 && s.y > 0.0 && s.z > 0.0)) {
                return Err(format!("scale key {k}: every factor must be positive (no mirroring)"));
            }
            Some(Track::new(times.clone(), values, interpolation).map_err(|e| format!("scale: {e}"))?)
        }
        None => None,
    };
    if translation.is_none() && rotation.is_none() && scale.is_none() {
        return Err("give at least one of translate, rotate, scale".into());
    }
    if let Some(k) = times.iter().position(|t| !t.is_finite()) {
        return Err(format!("time {k} is not finite"));
    }
    let tracks = TrsTracks { rest: Trs::IDENTITY, translation, rotation, scale };
    let pivot = desc.pivot.map_or(centre, DVec3::from_array);
    Ok((target, Motion::about_pivot(tracks, pivot)))
}

/// `[x, y, z, degrees]` as a unit quaternion.
fn axis_angle([x, y, z, degrees]: [f64; 4]) -> Result<DQuat, String> {
    let axis = DVec3::new(x, y, z).try_normalize().ok_or("a rotation axis is zero")?;
    Ok(DQuat::from_axis_angle(axis, degrees.to_radians()))
}

/// What the table moves, and the default pivot: the centre of the
/// surfaces' box, the light's position, the camera's eye.
fn target(desc: &MotionDesc, scene: &Scene) -> Result<(Target, DVec3), String> {
    let chosen = usize::from(!desc.surfaces.is_empty())
        + usize::from(desc.camera)
        + usize::from(desc.emitter.is_some());
    if chosen != 1 {
        return Err("give exactly one of surfaces = [...], camera = true, emitter = N".into());
    }
    if desc.camera {
        return Ok((Target::Camera, scene.camera().eye()));
    }
    if let Some(k) = desc.emitter {
        return match scene.emitters().get(k) {
            Some(Emitter::Point { position, .. } | Emitter::Spot { position, .. }) => {
                Ok((Target::Emitter(k), *position))
            }
            Some(Emitter::Area { .. }) => {
                Err(format!("emitter {k} is an area light: animate its surface instead"))
            }
            Some(Emitter::Constant { .. } | Emitter::Environment { .. } | Emitter::Directional { .. }) => {
                Err(format!("emitter {k} is a light at infinity: it has no position to animate"))
            }
            None => Err(format!(
                "emitter {k}: the scene has {} emitters (counted from 0)",
                scene.emitters().len()
            )),
        };
    }
    let mesh = scene.mesh();
    let mut ids: Vec<SurfaceId> = Vec::new();
    for name in &desc.surfaces {
        let part = format!("{name}/");
        let found: Vec<SurfaceId> = (0..mesh.surfaces().len() as SurfaceId)
            .filter(|&s| {
                let n = &mesh.surfaces()[s as usize].name;
                n == name || n.starts_with(&part)
            })
            .collect();
        if found.is_empty() {
            return Err(format!("unknown surface {name:?}"));
        }
        ids.extend(found);
    }
    ids.sort_unstable();
    ids.dedup();
    let bounds = mesh
        .patches()
        .iter()
        .filter(|p| ids.binary_search(&p.surface).is_ok())
        .fold(Aabb::EMPTY, |b, p| b.union(p.polygon.bounds()));
    Ok((Target::Surfaces(ids), bounds.center()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const SCENE: &str = r#"
[camera]
eye = [0.5, 0.5, -2.0]
target = [0.5, 0.5, 0.0]
fov = 40
width = 32
height = 32

[materials.grey]
type = "diffuse"
reflectance = [0.5, 0.5, 0.5]

[[shape]]
type = "box"
name = "crate"
min = [0.0, 0.0, 0.0]
max = [0.2, 0.2, 0.2]
material = "grey"

[[shape]]
type = "rectangle"
name = "floor"
corner = [-1, 0, -1]
edge1 = [0, 0, 2]
edge2 = [2, 0, 0]
material = "grey"

[[emitter]]
type = "point"
position = [0.5, 2.0, 0.5]
intensity = [1, 1, 1]
"#;

    fn parse(extra: &str) -> Result<AnimatedScene, SceneFileError> {
        parse_animated_scene(&format!("{SCENE}{extra}"), Path::new("scene.toml"))
    }

    #[test]
    fn keys_move_the_named_surfaces_about_their_centre() {
        let animated = parse(
            r#"
[[animation]]
surfaces = ["crate"]
times = [0.0, 2.0]
translate = [[0, 0, 0], [1, 0, 0]]
rotate = [[0, 1, 0, 0], [0, 1, 0, 90]]
"#,
        )
        .unwrap();
        assert_eq!(animated.animation.motions.len(), 1);
        assert_eq!(animated.animation.end(), 2.0);
        let at = |t: f64| animated.at(t).unwrap();
        // At rest the scene is as loaded.
        assert_eq!(
            at(0.0).mesh().patches()[0].polygon.vertices(),
            animated.scene.mesh().patches()[0].polygon.vertices()
        );
        // At the end: turned a quarter about +y through (0.1, 0.1, 0.1), then
        // moved 1 along x; the corner (0, 0, 0) goes to (0, 0, 0.2) + (1, 0, 0).
        let moved = at(2.0);
        let corner = moved.mesh().patches()[0].polygon.vertices()[0];
        assert_relative_eq!(corner.distance(DVec3::new(1.0, 0.0, 0.2)), 0.0, epsilon = 1e-12);
        // The floor stays.
        let floor = moved.mesh().patches().iter().find(|p| p.surface == 1).unwrap();
        assert_eq!(floor.polygon.vertices()[0], DVec3::new(-1.0, 0.0, -1.0));
    }

    #[test]
    fn the_camera_and_a_point_light_can_move() {
        let animated = parse(
            r#"
[[animation]]
camera = true
times = [0.0, 1.0]
translate = [[0, 0, 0], [0, 1, 0]]

[[animation]]
emitter = 0
interpolation = "step"
times = [0.0, 1.0]
translate = [[0, 0, 0], [0, 0, 3]]
"#,
        )
        .unwrap();
        let scene = animated.at(1.0).unwrap();
        assert_relative_eq!(scene.camera().eye().y, 1.5, epsilon = 1e-12);
        assert_relative_eq!(scene.camera().target().y, 1.5, epsilon = 1e-12);
        match scene.emitters()[0] {
            Emitter::Point { position, .. } => assert_relative_eq!(position.z, 3.5, epsilon = 1e-12),
            _ => panic!("a point light"),
        }
    }

    #[test]
    fn bad_tables_name_their_line() {
        let line_of_table = SCENE.lines().count() + 2;
        let cases = [
            ("surfaces = [\"nothing\"]\ntimes = [0.0]\ntranslate = [[0, 0, 0]]", "unknown surface"),
            ("surfaces = [\"crate\"]\ntimes = [0.0, 1.0]\ntranslate = [[0, 0, 0]]", "1 keys for 2 times"),
            ("surfaces = [\"crate\"]\ntimes = [1.0, 0.0]\ntranslate = [[0, 0, 0], [1, 0, 0]]", "increasing"),
            ("surfaces = [\"crate\"]\ntimes = [0.0]", "at least one of"),
            ("surfaces = [\"crate\"]\ncamera = true\ntimes = [0.0]\ntranslate = [[0, 0, 0]]", "exactly one"),
            ("surfaces = [\"crate\"]\ntimes = [0.0]\nscale = [-1]", "positive"),
            ("surfaces = [\"crate\"]\ntimes = [0.0]\nrotate = [[0, 0, 0, 10]]", "axis is zero"),
            (
                "surfaces = [\"crate\"]\ninterpolation = \"bouncy\"\ntimes = [0.0]\nscale = [1]",
                "interpolation",
            ),
            ("emitter = 3\ntimes = [0.0]\nscale = [1]", "counted from 0"),
        ];
        for (body, expected) in cases {
            let e = parse(&format!("\n[[animation]]\n{body}\n")).unwrap_err().to_string();
            assert!(e.contains(expected), "{e}");
            assert!(e.starts_with(&format!("scene.toml:{line_of_table}:")), "{e}");
        }
        let e = parse("\n[[animation]]\nsurface = [\"crate\"]\n").unwrap_err().to_string();
        assert!(e.contains("unknown field"), "{e}");
    }
}
