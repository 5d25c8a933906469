//! glTF node animations read as radiant's rigid motions, on a file our own
//! generator writes (`support/animated_gltf.rs`): a LINEAR translation of
//! a parent node, a STEP rotation and a CUBICSPLINE scale of its child
//! mesh, a point light and the camera on the parent; the positions at
//! several times against the glTF 2.0 formulas computed here (spec 3.11,
//! appendix C), `.gltf` + `.bin` and `.glb` alike; morph weights and skins
//! warned and ignored; broken channels an error naming the channel, never
//! a panic.

#[path = "support/animated_gltf.rs"]
mod animated_gltf;

use animated_gltf::{CARD_SCALE, animated_scene};
use radiant::animation::{AnimatedScene, load_animated};
use radiant::geom::Vec3;
use radiant::scene::{Emitter, Scene, load_gltf};
use serde_json::Value;
use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("radiant-gltf-animation-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The card's uniform scale at `t` (s): the cubic Hermite curve of glTF's
/// CUBICSPLINE, p = h00 v0 + h10 h b0 + h01 v1 + h11 h a1 (appendix C).
fn card_scale(t: f64) -> f64 {
    let h = 2.0;
    let s = (t / h).clamp(0.0, 1.0);
    let [(_, v0, b0), (a1, v1, _)] = CARD_SCALE.map(|(a, v, o)| (f64::from(a), f64::from(v), f64::from(o)));
    (2.0 * s.powi(3) - 3.0 * s * s + 1.0) * v0
        + (s.powi(3) - 2.0 * s * s + s) * h * b0
        + (-2.0 * s.powi(3) + 3.0 * s * s) * v1
        + (s.powi(3) - s * s) * h * a1
}

/// Where the card's local point `v` is at `t`: rig (t, 0, 0) (LINEAR over
/// 0..2 s), card (0, 0.5, 0), rotated 90° about +y from 1 s on (STEP),
/// scaled by [`card_scale`].
fn card_point(v: Vec3, t: f64) -> Vec3 {
    let scaled = v * card_scale(t);
    let turned = if t >= 1.0 { Vec3::new(scaled.z, scaled.y, -scaled.x) } else { scaled };
    Vec3::new(t.clamp(0.0, 2.0), 0.0, 0.0) + Vec3::new(0.0, 0.5, 0.0) + turned
}

fn card_ids(scene: &Scene) -> Vec<u32> {
    let surfaces = scene.mesh().surfaces().iter().enumerate();
    surfaces.filter(|(_, s)| s.name.starts_with("card/")).map(|(k, _)| k as u32).collect()
}

fn close(a: Vec3, b: Vec3) -> bool {
    a.distance(b) <= 1e-6
}

fn check_poses(animated: &AnimatedScene) {
    let rest = &animated.scene;
    let ids = card_ids(rest);
    assert_eq!(ids.len(), 1);
    assert_eq!(animated.animation.end(), 2.0);
    for t in [0.0, 0.5, 0.999, 1.0, 1.5, 2.0, 3.0] {
        let posed = animated.at(t).unwrap();
        let mut checked = 0;
        for (p, q) in rest.mesh().patches().iter().zip(posed.mesh().patches()) {
            let on_card = ids.contains(&p.surface);
            for (a, b) in p.polygon.vertices().iter().zip(q.polygon.vertices()) {
                if on_card {
                    // The rest pose is the file's static transforms: a
                    // corner of the 0.5 m square at y = 0.5.
                    let local = *a - Vec3::new(0.0, 0.5, 0.0);
                    assert!(local.y == 0.0 && local.x.abs() == 0.25 && local.z.abs() == 0.25, "rest {a}");
                    assert!(close(*b, card_point(local, t)), "t = {t}: {b} vs {}", card_point(local, t));
                    checked += 1;
                } else {
                    assert_eq!(a, b, "t = {t}: the floor and ceiling stay");
                }
            }
        }
        assert_eq!(checked, 6, "two triangles of the card");
        let light = posed.emitters().iter().find_map(|e| match e {
            Emitter::Point { position, .. } => Some(*position),
            _ => None,
        });
        assert!(close(light.unwrap(), Vec3::new(t.min(2.0), 1.5, 0.0)), "t = {t}: {light:?}");
        assert!(close(posed.camera().eye(), Vec3::new(t.min(2.0), 1.0, 4.0)), "t = {t}");
        let forward = (posed.camera().target() - posed.camera().eye()).normalize();
        assert!(close(forward, Vec3::new(0.0, 0.0, -1.0)), "the camera only slides");
    }
}

#[test]
fn node_channels_move_meshes_lights_and_the_camera_as_gltf_says() {
    let dir = scratch("poses");
    let gltf = animated_scene();
    let glb = dir.join("scene.glb");
    std::fs::write(&glb, gltf.glb()).unwrap();
    let text = gltf.write_gltf(&dir, "scene");
    for path in [&glb, &text] {
        let (animated, warnings) = load_animated(path).unwrap_or_else(|e| panic!("{e}"));
        check_poses(&animated);
        let all = warnings.join("\n");
        assert!(all.contains("morph target weights of node 5"), "{all}");
        assert!(all.contains("node 5: skins"), "{all}");
    }
    // A plain load has the same rest scene and the animation beside it.
    let loaded = load_gltf(&glb).unwrap();
    assert_eq!(loaded.animation.motions.len(), 3, "card, lamp, camera");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A change that breaks the generated file.
type Edit = dyn Fn(&mut Value);

#[test]
fn broken_channels_are_errors_naming_the_channel() {
    let dir = scratch("broken");
    let cases: Vec<(&str, Box<Edit>, &str)> = vec![
        (
            "cubic",
            Box::new(|j| j["animations"][0]["samplers"][0]["interpolation"] = "CUBICSPLINE".into()),
            "animation 0 channel 0: a CUBICSPLINE sampler needs 3 outputs per key",
        ),
        (
            "count",
            Box::new(|j| j["animations"][0]["samplers"][1]["input"] = 2.into()),
            "animation 0 channel 1",
        ),
        (
            "type",
            Box::new(|j| {
                let turn = j["animations"][0]["samplers"][1]["output"].as_u64().unwrap() as usize;
                j["accessors"][turn]["componentType"] = 5125.into();
            }),
            "animation 0 channel 1: output accessor",
        ),
        (
            "times",
            Box::new(|j| {
                let times = j["animations"][0]["samplers"][0]["input"].as_u64().unwrap() as usize;
                j["accessors"][times]["type"] = "VEC2".into();
                j["accessors"][times]["count"] = 1.into();
            }),
            "input accessor",
        ),
    ];
    for (name, edit, expected) in cases {
        let mut gltf = animated_scene();
        edit(&mut gltf.json);
        let path = dir.join(format!("{name}.glb"));
        std::fs::write(&path, gltf.glb()).unwrap();
        let message = match load_gltf(&path) {
            Ok(_) => panic!("{name}: loaded"),
            Err(e) => e.to_string(),
        };
        assert!(message.contains(expected), "{name}: {message}");
        assert!(message.starts_with(&path.display().to_string()), "{name}: {message}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
