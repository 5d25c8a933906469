//! The rooms of the progressive multi-pass paper (Chen, Rushmeier, Miller
//! & Turner 1991) as built-in scenes, by primitives ([`Recipe`]), so the
//! same rooms are written as Mitsuba 3 XML (`examples/`).
//!
//! - `pmm-room`: the paper's test scene (Fig. 3): a diffuse room lit by a
//!   diffuse area light and two spotlights, one aimed at a planar mirror
//!   (a caustic on the floor), one at a glass sphere; a mirrored sphere, a
//!   diffuse box and a stick sculpture of cylinders.
//! - `pmm-spot-wall`: the Fig. 8 room, lit only by a spotlight on a
//!   diffuse wall; a pole casts the soft shadow of that secondary source.
//! - `pmm-mirror-caustic`: a spotlight that reaches the floor only through
//!   a mirror (a caustic unidirectional path tracing cannot find, light
//!   and mirror being both delta), everything else lit by the caustic's
//!   interreflections.
//! - `pmm-window-spot`: its light-transport equivalent without a mirror:
//!   the spotlight's mirror image shines through a window where the mirror
//!   was, so a path tracer (Mitsuba's too) renders it; the two differ only
//!   in what is seen in the mirror / window.
//!
//! Lengths in metres, radiance in W/(m² sr), intensity in W/sr.

use super::model::{Scene, SceneError};
use super::recipe::{Part, Recipe, Shape, Spot};
use crate::geom::Vec3;
use crate::material::{Material, Rgb};

/// The built-in rooms' names.
pub const PMM_ROOMS: &[&str] = &["pmm-room", "pmm-spot-wall", "pmm-mirror-caustic", "pmm-window-spot"];

/// The recipe of a room by name.
pub fn pmm_recipe(name: &str) -> Option<Recipe> {
    match name {
        "pmm-room" => Some(test_room()),
        "pmm-spot-wall" => Some(spot_wall()),
        "pmm-mirror-caustic" => Some(mirror_caustic(false)),
        "pmm-window-spot" => Some(mirror_caustic(true)),
        _ => None,
    }
}

/// A built-in room by name.
pub fn pmm_room(name: &str) -> Option<Result<Scene, SceneError>> {
    pmm_recipe(name).map(|r| r.build())
}

fn v(x: f64, y: f64, z: f64) -> Vec3 {
    Vec3::new(x, y, z)
}

fn lambertian(r: f64, g: f64, b: f64) -> Material {
    Material::lambertian(Rgb::new(r, g, b)).expect("the rooms' reflectances are in [0, 1]")
}

fn part(name: &'static str, shape: Shape, material: usize) -> Part {
    Part { name, shape, material, radiance: None }
}

/// The room's walls, floor and ceiling: the inside of a box.
fn shell(lo: Vec3, hi: Vec3) -> Part {
    part("room", Shape::Cuboid { lo, hi, inward: true }, 0)
}

/// A downward-facing square light of half side `h` just below `y`.
fn ceiling_light(x: f64, y: f64, z: f64, h: f64, radiance: Rgb) -> Part {
    let shape = Shape::Rectangle { centre: v(x, y - 0.01, z), u: v(h, 0.0, 0.0), v: v(0.0, 0.0, h) };
    Part { name: "light", shape, material: 1, radiance: Some(radiance) }
}

/// The paper's test room (Fig. 3), 6 x 3 x 5 m.
fn test_room() -> Recipe {
    let materials = vec![
        ("walls", lambertian(0.7, 0.7, 0.68)),
        ("light", lambertian(0.0, 0.0, 0.0)),
        ("mirror", Material::mirror(Rgb::splat(0.9)).expect("valid")),
        ("chrome", Material::mirror(Rgb::new(0.85, 0.85, 0.8)).expect("valid")),
        ("glass", Material::dielectric(1.5).expect("valid")),
        ("box", lambertian(0.7, 0.25, 0.2)),
        ("sticks", lambertian(0.75, 0.7, 0.4)),
        ("floor", lambertian(0.45, 0.45, 0.5)),
    ];
    let mut parts = vec![
        shell(v(0.0, 0.0, 0.0), v(6.0, 3.0, 5.0)),
        part(
            "floor",
            Shape::Rectangle { centre: v(3.0, 0.001, 2.5), u: v(0.0, 0.0, 2.5), v: v(3.0, 0.0, 0.0) },
            7,
        ),
        ceiling_light(3.0, 3.0, 2.5, 0.3, Rgb::splat(25.0)),
        part(
            "mirror",
            Shape::Rectangle { centre: v(0.01, 1.4, 2.25), u: v(0.0, 0.6, 0.0), v: v(0.0, 0.0, 0.75) },
            2,
        ),
        part("chrome_sphere", Shape::Sphere { centre: v(3.9, 0.4, 1.4), radius: 0.4 }, 3),
        part("glass_sphere", Shape::Sphere { centre: v(2.0, 0.36, 1.6), radius: 0.35 }, 4),
        part("box", Shape::Cuboid { lo: v(4.3, 0.0, 2.8), hi: v(5.1, 0.8, 3.6), inward: false }, 5),
    ];
    // The stick sculpture: a cube frame of twelve cylinders.
    let (lo, hi, r) = (v(1.0, 0.0, 3.0), v(1.7, 0.9, 3.7), 0.03);
    let corner = |i: usize, j: usize, k: usize| v([lo.x, hi.x][i], [lo.y, hi.y][j], [lo.z, hi.z][k]);
    let mut edges = Vec::new();
    for a in 0..2 {
        for b in 0..2 {
            edges.push((corner(0, a, b), corner(1, a, b)));
            edges.push((corner(a, 0, b), corner(a, 1, b)));
            edges.push((corner(a, b, 0), corner(a, b, 1)));
        }
    }
    parts.extend(edges.into_iter().map(|(p0, p1)| part("sticks", Shape::Cylinder { p0, p1, radius: r }, 6)));
    let spots = vec![
        Spot {
            position: v(4.6, 2.85, 2.25),
            target: v(0.01, 1.4, 2.25),
            intensity: Rgb::splat(60.0),
            cone_deg: 8.0,
            beam_deg: 6.0,
        },
        Spot {
            position: v(2.6, 2.9, 2.2),
            target: v(2.0, 0.36, 1.6),
            intensity: Rgb::new(40.0, 36.0, 28.0),
            cone_deg: 12.0,
            beam_deg: 9.0,
        },
    ];
    Recipe {
        materials,
        parts,
        spots,
        eye: v(5.6, 1.8, 4.8),
        target: v(2.0, 0.7, 2.0),
        fov_deg: 70.0,
        width: 320,
        height: 180,
    }
}

/// The Fig. 8 room, 4 x 3 x 4 m: a spotlight on the back wall, a pole.
fn spot_wall() -> Recipe {
    let materials = vec![
        ("walls", lambertian(0.75, 0.75, 0.75)),
        ("light", lambertian(0.0, 0.0, 0.0)),
        ("pole", lambertian(0.6, 0.6, 0.6)),
    ];
    let parts = vec![
        shell(v(0.0, 0.0, 0.0), v(4.0, 3.0, 4.0)),
        part("pole", Shape::Cylinder { p0: v(2.0, 0.0, 1.6), p1: v(2.0, 2.2, 1.6), radius: 0.06 }, 2),
    ];
    let spots = vec![Spot {
        position: v(2.0, 2.8, 3.6),
        target: v(2.0, 1.6, 0.0),
        intensity: Rgb::splat(12.0),
        cone_deg: 15.0,
        beam_deg: 11.0,
    }];
    Recipe {
        materials,
        parts,
        spots,
        eye: v(2.0, 1.5, 3.9),
        target: v(2.0, 0.7, 0.5),
        fov_deg: 75.0,
        width: 256,
        height: 192,
    }
}

/// The mirror-caustic room, 4 x 3 x 4 m, or (with `window`) its
/// light-transport equivalent: the spot mirrored to the far side of the
/// left wall, shining through a window in the mirror's place.
fn mirror_caustic(window: bool) -> Recipe {
    let materials = vec![
        ("walls", lambertian(0.7, 0.7, 0.7)),
        ("light", lambertian(0.0, 0.0, 0.0)),
        ("mirror", Material::mirror(Rgb::splat(0.9)).expect("valid")),
        ("floor", lambertian(0.6, 0.55, 0.45)),
    ];
    // The mirror (or window) on the left wall x = 0: y 0.5..1.5, z 1.5..2.5.
    let (y0, y1, z0, z1) = (0.5, 1.5, 1.5, 2.5);
    let mut parts = Vec::new();
    if window {
        // The box without its left wall, and the left wall around the
        // window (every wall facing in: u x v inward).
        let wall = |name, centre: Vec3, u: Vec3, w: Vec3| part(name, Shape::Rectangle { centre, u, v: w }, 0);
        parts.push(wall("ceiling", v(2.0, 3.0, 2.0), v(2.0, 0.0, 0.0), v(0.0, 0.0, 2.0)));
        parts.push(wall("right", v(4.0, 1.5, 2.0), v(0.0, 0.0, 2.0), v(0.0, 1.5, 0.0)));
        parts.push(wall("back", v(2.0, 1.5, 0.0), v(0.0, 1.5, 0.0), v(-2.0, 0.0, 0.0)));
        parts.push(wall("front", v(2.0, 1.5, 4.0), v(0.0, 1.5, 0.0), v(2.0, 0.0, 0.0)));
        // Left wall (x = 0, facing +x: u x v = +x with u = +y, v = +z) around the window.
        let left = |name, ya: f64, yb: f64, za: f64, zb: f64| {
            wall(
                name,
                v(0.0, 0.5 * (ya + yb), 0.5 * (za + zb)),
                v(0.0, 0.5 * (yb - ya), 0.0),
                v(0.0, 0.0, 0.5 * (zb - za)),
            )
        };
        parts.push(left("left_low", 0.0, y0, 0.0, 4.0));
        parts.push(left("left_high", y1, 3.0, 0.0, 4.0));
        parts.push(left("left_back", y0, y1, 0.0, z0));
        parts.push(left("left_front", y0, y1, z1, 4.0));
    } else {
        parts.push(shell(v(0.0, 0.0, 0.0), v(4.0, 3.0, 4.0)));
        let mirror = Shape::Rectangle {
            centre: v(0.01, 0.5 * (y0 + y1), 0.5 * (z0 + z1)),
            u: v(0.0, 0.5 * (y1 - y0), 0.0),
            v: v(0.0, 0.0, 0.5 * (z1 - z0)),
        };
        parts.push(part("mirror", mirror, 2));
    }
    parts.push(part(
        "floor",
        Shape::Rectangle { centre: v(2.0, 0.001, 2.0), u: v(0.0, 0.0, 2.0), v: v(2.0, 0.0, 0.0) },
        3,
    ));
    let (position, target) = (v(3.0, 2.8, 2.0), v(0.01, 1.0, 2.0));
    // The mirror plane is x = 0.01: the image of the spot.
    let mirrored = |p: Vec3| v(0.02 - p.x, p.y, p.z);
    let spot = Spot {
        position: if window { mirrored(position) } else { position },
        target: if window { mirrored(target) } else { target },
        intensity: Rgb::splat(if window { 0.9 * 150.0 } else { 150.0 }),
        cone_deg: 6.0,
        beam_deg: 4.5,
    };
    Recipe {
        materials,
        parts,
        spots: vec![spot],
        eye: v(3.2, 1.7, 3.9),
        target: v(1.2, 0.4, 1.6),
        fov_deg: 70.0,
        width: 256,
        height: 192,
    }
}
