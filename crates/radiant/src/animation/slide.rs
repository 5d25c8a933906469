//! Built-in animated scenes: `cornell-slide`, the measured Cornell box
//! ([`crate::scene::cornell_box`]) with its short block replaced by a white
//! box of 150 mm that slides across the floor from beside the red wall to
//! beside the green one (smooth keys, at rest at both ends), in front of
//! the tall block. The walls' colours bleed onto the box as it passes, and
//! its shadow and the light it reflects move over the floor and walls.

use super::motion::{Animation, Motion, Target, Trs, TrsTracks};
use super::pose::AnimatedScene;
use super::track::{Interpolation, Track};
use crate::geom::{Mesh, Vec3};
use crate::scene::{Scene, box_polygons, cornell_box};
use glam::DVec3;

/// Names of the built-in animated scenes.
pub const BUILTIN_ANIMATIONS: &[&str] = &["cornell-slide"];

/// The box's corners at the start (mm).
const SLIDER_MIN: [f64; 3] = [380.0, 0.0, 70.0];
const SLIDER_MAX: [f64; 3] = [530.0, 150.0, 220.0];
/// How far it slides along x (mm) and in how long (s).
const SLIDE: f64 = -350.0;
const SLIDE_SECONDS: f64 = 2.0;

/// A built-in animated scene by name.
pub fn builtin_animation(name: &str) -> Option<AnimatedScene> {
    match name {
        "cornell-slide" => Some(cornell_slide()),
        _ => None,
    }
}

/// The `cornell-slide` scene (module docs).
///
/// # Panics
/// Never: it is built from the checked Cornell box and a valid box.
pub fn cornell_slide() -> AnimatedScene {
    let original = cornell_box();
    let rest = original.mesh();
    let (mut mesh, mut assign) = (Mesh::new(), Vec::new());
    for (s, surface) in rest.surfaces().iter().enumerate().filter(|(_, x)| x.name != "short_block") {
        let id = mesh.add_surface(surface.name.clone());
        assign.push(original.surface_materials()[s]);
        for p in rest.patches().iter().filter(|p| p.surface as usize == s) {
            mesh.add_polygon(id, p.polygon.vertices()).expect("the Cornell box's polygons are valid");
        }
    }
    let slider = mesh.add_surface("slider");
    let white = original.materials().iter().position(|m| m.name == "white").expect("the box has white");
    assign.push(white);
    for quad in box_polygons(Vec3::from_array(SLIDER_MIN), Vec3::from_array(SLIDER_MAX)) {
        mesh.add_polygon(slider, &quad).expect("the slider's faces are valid");
    }
    let scene = Scene::new(
        mesh,
        original.materials().to_vec(),
        assign,
        original.emitters().to_vec(),
        *original.camera(),
    )
    .expect("the light keeps its surface index: only a later surface was taken out");
    let keys = vec![DVec3::ZERO, DVec3::new(SLIDE, 0.0, 0.0)];
    let translation = Track::new(vec![0.0, SLIDE_SECONDS], keys, Interpolation::Smooth).expect("valid keys");
    let tracks =
        TrsTracks { rest: Trs::IDENTITY, translation: Some(translation), rotation: None, scale: None };
    let motion = Motion::about_pivot(tracks, DVec3::ZERO);
    AnimatedScene { scene, animation: Animation { motions: vec![(Target::Surfaces(vec![slider]), motion)] } }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_box_slides_between_the_walls_without_touching_the_tall_block() {
        let animated = cornell_slide();
        assert_eq!(animated.animation.end(), SLIDE_SECONDS);
        let mesh = animated.scene.mesh();
        assert!(mesh.surfaces().iter().all(|s| s.name != "short_block"));
        let id = |name: &str| mesh.surfaces().iter().position(|s| s.name == name).unwrap() as u32;
        let bounds = |scene: &Scene, s: u32| {
            scene
                .mesh()
                .patches()
                .iter()
                .filter(|p| p.surface == s)
                .fold(crate::geom::Aabb::EMPTY, |b, p| b.union(p.polygon.bounds()))
        };
        let tall = bounds(&animated.scene, id("tall_block"));
        for k in 0..=20 {
            let at = animated.at(f64::from(k) * 0.1).unwrap();
            let b = bounds(&at, id("slider"));
            // Inside the room (x 0-556), on the floor, clear of the tall block.
            assert!(b.min.x > 0.0 && b.max.x < 549.6 && b.min.y == 0.0, "{b:?}");
            assert!(b.max.z < tall.min.z || b.max.x < tall.min.x, "{b:?} against {tall:?}");
        }
        let end = bounds(&animated.at(SLIDE_SECONDS).unwrap(), id("slider"));
        assert!((end.min.x - (SLIDER_MIN[0] + SLIDE)).abs() < 1e-9);
        assert!(builtin_animation("cornell-slide").is_some() && builtin_animation("nothing").is_none());
    }
}
