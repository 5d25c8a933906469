//! Curved and finite enclosures for the meshed validation: concentric
//! spheres (UV spheres), concentric finite cylinders with closed ends, and
//! finite square plates closed by a surround.

use super::{Case, eb, error};
use radiant::formfactor::closed_form::parallel_rectangles;
use radiant::geom::{Mesh, Vec3};
use radiant::heat::Boundary;
use radiant::heat::validation::{closed_problem, gray, two_surface_heat_flux};
use std::f64::consts::PI;

/// The cases of this module (their meshes are refined by re-tessellating,
/// not by splitting a fixed mesh).
pub const CURVED_OR_PLATES: [&str; 4] = [
    "concentric spheres",
    "concentric cylinders L/r2 = 10",
    "plates s/d = 4, re-radiating",
    "plates s/d = 4, black",
];

/// Finest level of the convergence table (curved meshes grow fast).
pub fn max_level(name: &str) -> u32 {
    if CURVED_OR_PLATES.contains(&name) { 4 } else { 8 }
}

/// Finest hemi-cube resolution of the convergence table (to keep it to
/// minutes on two cores).
pub fn max_resolution(name: &str) -> u32 {
    if CURVED_OR_PLATES.contains(&name) { 256 } else { 512 }
}

fn surface(mesh: &mut Mesh, name: &str) -> u32 {
    match mesh.surfaces().iter().position(|s| s.name == name) {
        Some(id) => id as u32,
        None => mesh.add_surface(name),
    }
}

/// Adds `v` (counter-clockwise seen from the front when `front`, else
/// reversed) to surface `name`, dropping repeated vertices (sphere poles).
fn face(mesh: &mut Mesh, name: &str, mut v: Vec<Vec3>, front: bool) {
    v.dedup_by(|a, b| (*a - *b).length() < 1e-12);
    if v.len() > 3 && (v[0] - v[v.len() - 1]).length() < 1e-12 {
        v.pop();
    }
    if !front {
        v.reverse();
    }
    let id = surface(mesh, name);
    mesh.add_polygon(id, &v).unwrap();
}

/// A UV sphere of radius r about the origin, `stacks` x 2 `stacks` facets
/// (planar trapezoids, triangles at the poles), facing out or in.
fn sphere(mesh: &mut Mesh, name: &str, r: f64, stacks: usize, outward: bool) {
    let slices = 2 * stacks;
    let point = |i: usize, j: usize| {
        let (theta, phi) = (PI * i as f64 / stacks as f64, 2.0 * PI * j as f64 / slices as f64);
        r * Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
    };
    for i in 0..stacks {
        for j in 0..slices {
            // Counter-clockwise seen from outside.
            let v = vec![point(i, j), point(i + 1, j), point(i + 1, j + 1), point(i, j + 1)];
            face(mesh, name, v, outward);
        }
    }
}

/// Concentric finite cylinders about the z axis, 0 ≤ z ≤ `length`: the
/// inner one's side (outward, "inner") spans the full length; the outer
/// side and the two end annuli face inward ("outer"). Both sides are
/// n-gon prisms, split into segments about as tall as they are wide.
fn cylinders(r1: f64, r2: f64, length: f64, n: usize) -> Mesh {
    let mut mesh = Mesh::new();
    surface(&mut mesh, "outer");
    let segments = (length * n as f64 / (2.0 * PI * r2)).ceil() as usize;
    let at = |r: f64, j: usize, z: f64| {
        let phi = 2.0 * PI * j as f64 / n as f64;
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    };
    for j in 0..n {
        for s in 0..segments {
            let (z0, z1) = (length * s as f64 / segments as f64, length * (s + 1) as f64 / segments as f64);
            for (r, name, outward) in [(r1, "inner", true), (r2, "outer", false)] {
                let v = vec![at(r, j, z0), at(r, j + 1, z0), at(r, j + 1, z1), at(r, j, z1)];
                face(&mut mesh, name, v, outward);
            }
        }
        // End annuli, facing into the gap (+z at z = 0, -z at z = L).
        let bottom = vec![at(r1, j, 0.0), at(r2, j, 0.0), at(r2, j + 1, 0.0), at(r1, j + 1, 0.0)];
        face(&mut mesh, "outer", bottom, true);
        let top = vec![at(r1, j, length), at(r2, j, length), at(r2, j + 1, length), at(r1, j + 1, length)];
        face(&mut mesh, "outer", top, false);
    }
    mesh
}

/// Square plates of side s, gap d ("bottom" facing up at z = 0, "top"
/// facing down), closed by four side walls of height d ("surround",
/// facing in); each split into about square patches, `k` along a plate.
fn plates(s: f64, d: f64, k: u32) -> Mesh {
    let mut mesh = Mesh::new();
    let n = k as usize * 4;
    let rows = (n as f64 * d / s).ceil().max(1.0) as usize;
    let p = |x: f64, y: f64, z: f64| Vec3::new(x, y, z);
    let h = s / n as f64;
    for i in 0..n {
        for j in 0..n {
            let (x0, y0) = (i as f64 * h, j as f64 * h);
            let square = vec![p(x0, y0, 0.0), p(x0 + h, y0, 0.0), p(x0 + h, y0 + h, 0.0), p(x0, y0 + h, 0.0)];
            face(&mut mesh, "bottom", square.clone(), true);
            face(&mut mesh, "top", square.iter().map(|v| *v + d * Vec3::Z).collect(), false);
        }
    }
    // Walls: the square's boundary, counter-clockwise from above; a wall
    // along an edge faces in when its quad is listed clockwise from inside.
    let corners = [p(0.0, 0.0, 0.0), p(s, 0.0, 0.0), p(s, s, 0.0), p(0.0, s, 0.0)];
    for c in 0..4 {
        let (a, b) = (corners[c], corners[(c + 1) % 4]);
        for i in 0..n {
            for r in 0..rows {
                let (u0, u1) = (i as f64 / n as f64, (i + 1) as f64 / n as f64);
                let (z0, z1) = (d * r as f64 / rows as f64, d * (r + 1) as f64 / rows as f64);
                let at = |u: f64, z: f64| a + u * (b - a) + z * Vec3::Z;
                face(&mut mesh, "surround", vec![at(u0, z0), at(u0, z1), at(u1, z1), at(u1, z0)], true);
            }
        }
    }
    mesh
}

/// q₁ of plate 1 for the network of two equal plates (area 1 each,
/// F₁₂ = F₂₁ = f, F₁R = F₂R = 1 - f) and a black surround at E_bR:
/// (E_b1 - J₁)/R₁ = f (J₁ - J₂) + (1 - f)(J₁ - E_bR), likewise for plate 2,
/// with R = (1 - ε)/ε > 0; solved as a 2 x 2 linear system.
fn black_surround_flux(f: f64, e: [f64; 2], t: [f64; 3]) -> f64 {
    let r = e.map(|e| (1.0 - e) / e);
    let (b1, b2, br) = (eb(t[0]), eb(t[1]), eb(t[2]));
    // (1 + R₁) J₁ - R₁ f J₂ = E_b1 + R₁ (1 - f) E_bR, and symmetrically.
    let (a11, a12, c1) = (1.0 + r[0], -r[0] * f, b1 + r[0] * (1.0 - f) * br);
    let (a21, a22, c2) = (-r[1] * f, 1.0 + r[1], b2 + r[1] * (1.0 - f) * br);
    let j1 = (c1 * a22 - a12 * c2) / (a11 * a22 - a12 * a21);
    (b1 - j1) / r[0]
}

pub fn cases() -> Vec<Case> {
    let (t1, t2, e1, e2) = (800.0, 300.0, 0.7, 0.5);
    let nested = |i: &str, o: &str| {
        closed_problem(vec![gray(o, e2, Boundary::Temperature(t2)), gray(i, e1, Boundary::Temperature(t1))])
    };
    // Cylinders r₁ = 0.5, r₂ = 1, L = 10 with the end annuli part of the
    // outer surface: F₁₂ = 1 still (the inner side is convex), and the
    // nested formula holds with A₁/A₂ = r₁L / (r₂L + r₂² - r₁²) = 0.4651;
    // the infinite-cylinder ratio r₁/r₂ = 0.5 would put q₁ 1.8 % low here
    // (the end effect), which is why the finite ratio is the reference.
    let (r1, r2, length) = (0.5, 1.0, 10.0);
    let cylinder_ratio = r1 * length / (r2 * length + r2 * r2 - r1 * r1);
    // Plates s = 1, d = 0.25: exact finite F₁₂ = 0.6320 (the infinite
    // plates' 1 in the middle resistance becomes 1/(F₁₂ + F₁R/2) with a
    // re-radiating surround); gray plates ε 0.8 and 0.6 at 1000 K, 300 K.
    let (s, d) = (1.0, 0.25);
    let f12 = parallel_rectangles(s, s, d);
    let plates_problem = |surround| {
        closed_problem(vec![
            gray("bottom", 0.8, Boundary::Temperature(1000.0)),
            gray("top", 0.6, Boundary::Temperature(300.0)),
            surround,
        ])
    };
    let q_reradiating = (eb(1000.0) - eb(300.0)) / (0.25 + 1.0 / (f12 + (1.0 - f12) / 2.0) + 0.4 / 0.6);
    vec![
        Case {
            name: "concentric spheres",
            mesh: Box::new(|k| {
                let mut mesh = Mesh::new();
                sphere(&mut mesh, "outer", 1.0, 6 * k as usize, false);
                sphere(&mut mesh, "inner", 0.5, 6 * k as usize, true);
                mesh
            }),
            problem: nested("inner", "outer"),
            surface: "inner",
            exact: two_surface_heat_flux(t1, t2, e1, e2, 0.25),
        },
        Case {
            name: "concentric cylinders L/r2 = 10",
            mesh: Box::new(move |k| cylinders(r1, r2, length, 8 * k as usize)),
            problem: nested("inner", "outer"),
            surface: "inner",
            exact: two_surface_heat_flux(t1, t2, e1, e2, cylinder_ratio),
        },
        Case {
            name: "plates s/d = 4, re-radiating",
            mesh: Box::new(move |k| plates(s, d, k)),
            problem: plates_problem(gray("surround", 0.5, Boundary::HeatFlux(0.0))),
            surface: "bottom",
            exact: q_reradiating,
        },
        Case {
            name: "plates s/d = 4, black",
            mesh: Box::new(move |k| plates(s, d, k)),
            problem: plates_problem(gray("surround", 1.0, Boundary::Temperature(400.0))),
            surface: "bottom",
            exact: black_surround_flux(f12, [0.8, 0.6], [1000.0, 300.0, 400.0]),
        },
    ]
}

#[test]
fn curved_and_finite_enclosures_converge_to_their_closed_forms() {
    for case in cases() {
        let coarse = error(&case, 1, 64);
        let fine = error(&case, 2, 256);
        eprintln!("{}: {coarse:.3e} -> {fine:.3e}", case.name);
        if super::nested(case.name) {
            assert!(coarse < 1e-9 && fine < 1e-9, "{}: {coarse} {fine}", case.name);
            continue;
        }
        assert!(fine < coarse, "{}: {coarse} {fine}", case.name);
        assert!(fine < 2e-2, "{}: {fine}", case.name);
    }
}
