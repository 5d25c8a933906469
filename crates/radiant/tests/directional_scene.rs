//! The opt-in directional solve of a scene (`render --integrator radiosity
//! --directional`, Hall & Rushmeier 1993) on a closed room whose one wall
//! is a mirror: off, the mirror counts only its diffuse part (none) and
//! absorbs what reaches it; on, it reflects 90 % of it back onto the
//! Lambertian walls. In a closed room with the same emission, the walls'
//! radiant exitance must therefore rise, to about that of a room whose wall
//! is a Lambertian of the mirror's reflectance (the same power returned,
//! spread differently); a scene without directional surfaces solves the
//! same either way.

use radiant::progress::Flow;
use radiant::radiosity::{RadiositySettings, RadiositySolution, StopRule, solve_radiosity};
use radiant::scene::{Scene, parse_scene};
use std::path::Path;

/// The room's rectangles: name, material, corner, edge1, edge2 (fronts
/// towards edge1 x edge2, inwards).
type Rectangle<'a> = (&'a str, &'a str, [f64; 3], [f64; 3], [f64; 3]);

/// A unit room (fronts inwards), a lamp under the ceiling, the `x = 1` wall
/// of material `side`.
fn room(side: &str) -> Scene {
    let (o, x, y, z) = ([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let rectangles: [Rectangle; 7] = [
        ("floor", "white", o, z, x),
        ("ceiling", "white", y, x, z),
        ("west", "white", o, y, z),
        ("east", side, x, z, y),
        ("south", "white", o, x, y),
        ("north", "white", z, y, x),
        ("lamp", "black", [0.4, 0.99, 0.4], [0.2, 0.0, 0.0], [0.0, 0.0, 0.2]),
    ];
    let mut text = String::from(
        r#"
[camera]
eye = [0.5, 0.5, 0.05]
target = [0.5, 0.5, 1]
fov = 60
width = 8
height = 8

[materials.white]
type = "diffuse"
reflectance = [0.5, 0.5, 0.5]

[materials.pale]
type = "diffuse"
reflectance = [0.9, 0.9, 0.9]

[materials.mirror]
type = "mirror"
reflectance = [0.9, 0.9, 0.9]

[materials.black]
type = "diffuse"
reflectance = [0, 0, 0]

[[emitter]]
type = "area"
surface = "lamp"
radiance = [10, 10, 10]
"#,
    );
    for (name, material, corner, edge1, edge2) in rectangles {
        text += &format!(
            "\n[[shape]]\nname = \"{name}\"\ntype = \"rectangle\"\nmaterial = \"{material}\"\n\
             corner = {corner:?}\nedge1 = {edge1:?}\nedge2 = {edge2:?}\n"
        );
    }
    parse_scene(&text, Path::new("room.toml")).expect("the test room is valid")
}

fn solve(scene: &Scene, directional: bool) -> RadiositySolution {
    let settings = RadiositySettings {
        stop: StopRule { unshot_fraction: 1e-3, ..StopRule::default() },
        directional,
        ..RadiositySettings::default()
    };
    solve_radiosity(scene, &settings, &mut |_, _, _| Flow::Continue).expect("solvable")
}

/// The radiant exitance of the white walls, summed over their elements and
/// the bands (W): Σ B_e A_e.
fn white_power(s: &RadiositySolution, scene: &Scene) -> f64 {
    let bands = s.system.bands();
    let elements = s.system.elements();
    let mut total = 0.0;
    for (e, p) in elements.patches().iter().enumerate() {
        let surface = &scene.mesh().surfaces()[p.surface as usize].name;
        if !matches!(surface.as_str(), "east" | "lamp") {
            total += s.state.radiosity[e * bands..(e + 1) * bands].iter().sum::<f64>() * p.area;
        }
    }
    total
}

#[test]
fn a_mirror_wall_reflects_only_in_the_directional_solve() {
    let scene = room("mirror");
    let (off, on) = (solve(&scene, false), solve(&scene, true));
    let (p_off, p_on) = (white_power(&off, &scene), white_power(&on, &scene));
    assert!(p_off.is_finite() && p_on.is_finite() && p_off > 0.0);
    // The mirror sees about a fifth of the room; 90 % of what reaches it
    // comes back, so the walls' exitance rises by a fifth or more.
    assert!(p_on > 1.2 * p_off, "directional {p_on} vs diffuse-only {p_off}");
    // A Lambertian wall of the mirror's reflectance sends the same power
    // back into the closed room, only spread differently: the walls'
    // exitance is then close to the directional one.
    let pale = solve(&room("pale"), false);
    let p_pale = white_power(&pale, &scene);
    eprintln!("white walls: diffuse-only {p_off:.4} W, directional {p_on:.4} W, pale wall {p_pale:.4} W");
    assert!((p_on / p_pale - 1.0).abs() < 0.03, "directional {p_on} vs pale Lambertian wall {p_pale}");
}

#[test]
fn without_directional_surfaces_the_switch_changes_nothing() {
    let scene = room("white");
    assert_eq!(solve(&scene, false).state.radiosity, solve(&scene, true).state.radiosity);
}
