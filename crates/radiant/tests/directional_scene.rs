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

/// The room seen by `render --integrator radiosity` looking at its east
/// wall: with the mirror there, each pixel on the wall shows 0.9 times the
/// radiosity view (B / π, interpolated) of what the reflected rays meet,
/// traced here independently of the integrator; with a Lambertian wall,
/// the wall's own B / π. A pixel's one jittered sample lies somewhere in
/// the pixel, so it is checked against the range of the expected value
/// over a 5 x 5 grid of the pixel (2 % slack for the curvature between
/// grid points).
#[test]
fn the_radiosity_camera_sees_the_solution_through_a_mirror() {
    use radiant::accel::Ray;
    use radiant::geom::Vec3;
    use radiant::render::{
        Budget, Camera, Film, FovAxis, Integrator, Progress, RadiosityView, RenderOptions,
    };
    use radiant::render::{Start, render_scene};
    let settings = RadiositySettings {
        stop: StopRule { unshot_fraction: 1e-2, ..StopRule::default() },
        directional: true,
        ..RadiositySettings::default()
    };
    let (w, h) = (10u32, 10u32);
    let (eye, target) = (Vec3::new(0.3, 0.5, 0.5), Vec3::new(1.0, 0.55, 0.45));
    let camera = Camera::new(eye, target, Vec3::Y, 40.0, FovAxis::X, w, h).unwrap();
    for (side, mirrored) in [("mirror", true), ("pale", false)] {
        let scene = room(side).with_camera(camera);
        let options = RenderOptions {
            integrator: Integrator::Radiosity(settings),
            budget: Budget::Samples(1),
            ..RenderOptions::default()
        };
        let mut go = |_: &Progress, _: &Film| Flow::Continue;
        let film = render_scene(&scene, &options, Start::default(), &mut go).unwrap().film;
        let pixels = film.layer("final").unwrap().pixels();
        let view = RadiosityView::of_solution(
            &solve_radiosity(&scene, &settings, &mut |_, _, _| Flow::Continue).unwrap(),
        );
        // The expected radiance of the camera ray through film point (x, y).
        let expected = |x: f64, y: f64| {
            let ray = camera.ray(x, y);
            let (o, d) = (ray.origin.as_dvec3(), ray.direction.as_dvec3());
            let hit = o + d * ((1.0 - o.x) / d.x);
            if !mirrored {
                return view.radiance(&ray).max_component();
            }
            let reflected = Ray::new((hit - 1e-6 * Vec3::X).as_vec3(), Vec3::new(-d.x, d.y, d.z).as_vec3());
            0.9 * view.radiance(&reflected).max_component()
        };
        for y in 0..h {
            for x in 0..w {
                let grid: Vec<f64> = (0..25)
                    .map(|k| expected(x as f64 + (k % 5) as f64 / 4.0, y as f64 + (k / 5) as f64 / 4.0))
                    .collect();
                let (lo, hi) = grid.iter().fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
                let got = pixels[(y * w + x) as usize].mean().max_component();
                assert!(lo > 0.0, "{side} pixel ({x}, {y}) sees a lit surface");
                assert!(
                    got >= 0.98 * lo && got <= 1.02 * hi,
                    "{side} pixel ({x}, {y}): {got} not in [{lo}, {hi}]"
                );
            }
        }
    }
}
