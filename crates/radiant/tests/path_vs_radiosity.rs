//! The path tracer and the radiosity integrator see the same image of a
//! purely diffuse closed box (issue 4: "the path tracer converging to the
//! same image as the radiosity integrator on a purely diffuse scene within
//! the meshing error").
//!
//! Both solve the same equation: for Lambertian surfaces the rendering
//! equation (Chen, Rushmeier, Miller & Turner 1991, eq. 4) reduces to the radiosity equation B = E + ρ F B
//! with L = B / π (Cohen, Chen, Wallace & Greenberg 1988; Cohen & Greenberg 1985). The path
//! tracer is unbiased, so its region means differ from the truth by its
//! standard error only; the radiosity image differs by its discretisation
//! error (constant elements, Gouraud display, hemi-cube aliasing, shooting
//! from patch centroids), which shrinks as the mesh is refined.

use radiant::accel::Bvh;
use radiant::geom::{Mesh, Subdivision, Vec3};
use radiant::material::{Material, Rgb};
use radiant::progress;
use radiant::radiosity::{RadiositySettings, StopRule, solve_radiosity};
use radiant::render::{
    Budget, Camera, Film, Filter, Flow, FovAxis, RadiosityView, RenderOptions, RenderScene, render,
    render_radiosity,
};
use radiant::scene::{Emitter, NamedMaterial, Scene};

const SIZE: u32 = 40;
/// Regions: the five walls the camera sees (the light is left out: both
/// integrators show its emitted radiance exactly plus a little reflection).
const REGIONS: [&str; 5] = ["floor", "ceiling", "left", "right", "back"];

fn lambertian(name: &str, rgb: [f64; 3]) -> NamedMaterial {
    let material = Material::lambertian(Rgb::new(rgb[0], rgb[1], rgb[2])).expect("valid albedo");
    NamedMaterial { name: name.into(), material, spectrum: None }
}

/// The unit cube seen from inside: white floor, ceiling, back and front,
/// a red left and a green right wall, a square light (L = 4, albedo 0.5)
/// in the middle of the ceiling. Normals point inwards.
fn closed_box() -> Scene {
    let v = |x: f64, y: f64, z: f64| Vec3::new(x, y, z);
    let mut mesh = Mesh::new();
    let walls: [(&str, [Vec3; 4]); 5] = [
        ("floor", [v(0., 0., 0.), v(0., 0., 1.), v(1., 0., 1.), v(1., 0., 0.)]),
        ("left", [v(0., 0., 0.), v(0., 1., 0.), v(0., 1., 1.), v(0., 0., 1.)]),
        ("right", [v(1., 0., 0.), v(1., 0., 1.), v(1., 1., 1.), v(1., 1., 0.)]),
        ("back", [v(0., 0., 1.), v(0., 1., 1.), v(1., 1., 1.), v(1., 0., 1.)]),
        ("front", [v(0., 0., 0.), v(1., 0., 0.), v(1., 1., 0.), v(0., 1., 0.)]),
    ];
    for (name, quad) in &walls {
        let s = mesh.add_surface(*name);
        mesh.add_polygon(s, quad).expect("planar quad");
    }
    // The ceiling (y = 1, facing down) as a frame of four quads around the
    // light [a, b]^2.
    let (a, b) = (0.35, 0.65);
    let ceiling = mesh.add_surface("ceiling");
    let down =
        |x0: f64, x1: f64, z0: f64, z1: f64| [v(x0, 1., z0), v(x1, 1., z0), v(x1, 1., z1), v(x0, 1., z1)];
    for quad in [down(0., 1., 0., a), down(0., 1., b, 1.), down(0., a, a, b), down(b, 1., a, b)] {
        mesh.add_polygon(ceiling, &quad).expect("planar quad");
    }
    let light = mesh.add_surface("light");
    mesh.add_polygon(light, &down(a, b, a, b)).expect("planar quad");
    let materials = vec![
        lambertian("white", [0.7, 0.7, 0.7]),
        lambertian("red", [0.6, 0.1, 0.1]),
        lambertian("green", [0.1, 0.6, 0.1]),
        lambertian("lamp", [0.5, 0.5, 0.5]),
    ];
    // Surfaces: floor, left, right, back, front, ceiling, light.
    let surface_materials = vec![0, 1, 2, 0, 0, 0, 3];
    let emitter = Emitter::Area { surface: light, radiance: Rgb::splat(4.0), spectrum: None };
    let camera =
        Camera::new(v(0.5, 0.5, 0.01), v(0.5, 0.5, 1.0), Vec3::Y, 90.0, FovAxis::Smaller, SIZE, SIZE)
            .expect("valid camera");
    Scene::new(mesh, materials, surface_materials, vec![emitter], camera).expect("valid scene")
}

/// The region all of pixel (x, y) sees; None for the light and for pixels
/// across a region boundary (their jittered samples mix two regions).
fn region(camera: &Camera, x: u32, y: u32) -> Option<usize> {
    let (x, y) = (x as f64, y as f64);
    let corners = [(x, y), (x + 1.0, y), (x, y + 1.0), (x + 1.0, y + 1.0)];
    let first = region_at(camera, x + 0.5, y + 0.5)?;
    corners.iter().all(|&(u, v)| region_at(camera, u, v) == Some(first)).then_some(first)
}

/// Which region the ray through film point (x, y) meets: the face of the
/// cube where it leaves it; None for the light.
fn region_at(camera: &Camera, x: f64, y: f64) -> Option<usize> {
    let (o, d) = (camera.eye(), camera.direction(x, y));
    let exit = |o: f64, d: f64| {
        if d > 0.0 {
            (1.0 - o) / d
        } else if d < 0.0 {
            -o / d
        } else {
            f64::INFINITY
        }
    };
    let t = [exit(o.x, d.x), exit(o.y, d.y), exit(o.z, d.z)];
    let axis = (0..3).min_by(|&i, &j| t[i].total_cmp(&t[j]))?;
    let p = o + t[axis] * d;
    let name = match (axis, d[axis] > 0.0) {
        (0, false) => "left",
        (0, true) => "right",
        (1, false) => "floor",
        (1, true) if (0.35..0.65).contains(&p.x) && (0.35..0.65).contains(&p.z) => return None,
        (1, true) => "ceiling",
        _ => "back",
    };
    REGIONS.iter().position(|r| *r == name)
}

/// Per region: mean radiance and the standard error of that mean (pixels
/// are independent; each pixel's error from its sample variance).
fn region_means(film: &Film, camera: &Camera) -> Vec<(Rgb, Rgb)> {
    let pixels = film.layer("final").expect("final layer").pixels();
    let mut sums = vec![(Rgb::BLACK, Rgb::BLACK, 0.0); REGIONS.len()];
    for y in 0..SIZE {
        for x in 0..SIZE {
            let Some(r) = region(camera, x, y) else { continue };
            let p = &pixels[(y * SIZE + x) as usize];
            sums[r].0 += p.mean();
            sums[r].1 += p.variance() / p.count() as f64;
            sums[r].2 += 1.0;
        }
    }
    sums.into_iter().map(|(m, v, n)| (m / n, (v / (n * n)).map(f64::sqrt))).collect()
}

fn options(spp: u32) -> RenderOptions {
    RenderOptions { budget: Budget::Samples(spp), seed: 11, filter: Filter::Box, ..RenderOptions::default() }
}

fn path_traced(scene: &Scene) -> Vec<(Rgb, Rgb)> {
    let rs = RenderScene::new(scene);
    let bvh = Bvh::new(rs.triangles());
    let out = render(&rs, &bvh, &options(256), &mut |_, _| Flow::Continue).expect("valid options");
    region_means(&out.film, scene.camera())
}

/// The radiosity image with `patches` x `patches` shooting patches per
/// polygon, each split into `elements` x `elements` elements, solved to an
/// unshot fraction of 1e-4 (so the iteration error is far below the
/// meshing error).
fn radiosity(scene: &Scene, patches: u32, elements: u32) -> Vec<(Rgb, Rgb)> {
    let settings = RadiositySettings {
        patches: Subdivision { factor: patches, max_area: None },
        elements: Subdivision { factor: elements, max_area: None },
        stop: StopRule { unshot_fraction: 1e-4, ..StopRule::default() },
        ..RadiositySettings::default()
    };
    let solution =
        solve_radiosity(scene, &settings, &mut |_, _, _| progress::Flow::Continue).expect("solvable");
    let out =
        render_radiosity(&RadiosityView::of_solution(&solution), scene.camera(), &options(4), &mut |_, _| {
            Flow::Continue
        })
        .expect("valid options");
    region_means(&out.film, scene.camera())
}

/// Per region and band: |difference| / (meshing tolerance × path mean + 4
/// combined standard errors); the largest is returned with the largest
/// relative difference.
fn compare(path: &[(Rgb, Rgb)], rad: &[(Rgb, Rgb)], meshing: f64) -> (f64, f64) {
    let (mut worst_ratio, mut worst_rel) = (0.0f64, 0.0f64);
    for (r, ((pm, pe), (rm, re))) in path.iter().zip(rad).enumerate() {
        for b in 0..3 {
            let (pm, rm) = (pm.to_array()[b], rm.to_array()[b]);
            let se = pe.to_array()[b].hypot(re.to_array()[b]);
            let ratio = (pm - rm).abs() / (meshing * pm + 4.0 * se);
            eprintln!(
                "{} band {b}: path {pm:.5} +- {se:.5}, radiosity {rm:.5}, ratio {ratio:.2}",
                REGIONS[r]
            );
            worst_ratio = worst_ratio.max(ratio);
            worst_rel = worst_rel.max((pm - rm).abs() / pm);
        }
    }
    (worst_ratio, worst_rel)
}

#[test]
fn path_and_radiosity_agree_on_a_diffuse_box_within_the_meshing_error() {
    let scene = closed_box();
    let path = path_traced(&scene);
    let (_, coarse) = compare(&path, &radiosity(&scene, 1, 2), f64::INFINITY);
    // 3 % of the region mean: the measured discretisation error of the
    // 4 x 4 patch, 2 x 2 element mesh (hemi-cube R = 150) is below 2 %.
    let (ratio, fine) = compare(&path, &radiosity(&scene, 4, 2), 0.03);
    eprintln!("largest relative difference: coarse {coarse:.4}, fine {fine:.4}");
    assert!(ratio <= 1.0, "radiosity and path tracing differ beyond the meshing error: {ratio}");
    assert!(fine < 0.7 * coarse, "refining the mesh must shrink the error: {coarse} -> {fine}");
}
