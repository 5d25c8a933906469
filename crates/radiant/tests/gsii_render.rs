//! GSII end to end on a scene with a cluster: a closed room lit by a
//! ceiling panel, with a 3 x 3 x 3 lattice of small cubes (the complex
//! surfaces of Eq. 3 at α = 0.3) on the floor in front of the camera.
//! The simplified scene replaces the lattice by one method-2 box; the
//! image, its view and shadow rays on the detailed cubes, must agree with
//! a path-traced image of the detailed scene.

use radiant::geom::{Subdivision, Vec3};
use radiant::material::{Material, Rgb};
use radiant::render::gsii::{
    ClusterGeometry, GsiiSettings, SimplifyOptions, SurfaceClass, absorbed_fraction, shrunk_box, simplify,
};
use radiant::render::pmm::{PmmSettings, PrrStop};
use radiant::render::{
    Adaptive, Budget, Film, Filter, Flow, Integrator, PathTracer, Progress, RenderOptions, Start,
    render_scene,
};
use radiant::scene::{Part, Recipe, Scene, Shape};

/// The room (2 m cube), its light and the lattice (cubes of side 0.05 at
/// a pitch of 0.12, reflectance 0.7; walls 0.6).
fn room_with_lattice() -> Scene {
    let mut parts = vec![
        Part {
            name: "room",
            shape: Shape::Cuboid { lo: Vec3::ZERO, hi: Vec3::splat(2.0), inward: true },
            material: 0,
            radiance: None,
        },
        Part {
            name: "light",
            shape: Shape::Rectangle {
                centre: Vec3::new(1.0, 1.999, 1.0),
                u: Vec3::new(0.0, 0.0, 0.25),
                v: Vec3::new(0.25, 0.0, 0.0),
            },
            material: 2,
            radiance: Some(Rgb::splat(10.0)),
        },
    ];
    parts.extend(lattice(3, 0.05, 0.12, Vec3::new(0.85, 0.0, 0.85), 1));
    let lambertian = |r: f64| Material::lambertian(Rgb::splat(r)).unwrap();
    Recipe {
        materials: vec![("walls", lambertian(0.6)), ("cubes", lambertian(0.7)), ("light", lambertian(0.0))],
        parts,
        spots: Vec::new(),
        eye: Vec3::new(1.0, 0.9, 0.1),
        target: Vec3::new(1.0, 0.3, 1.2),
        fov_deg: 60.0,
        width: 16,
        height: 12,
    }
    .build()
    .unwrap()
}

/// `n³` outward cubes of side `side` on a lattice of pitch `pitch` from
/// `origin`, one surface each (`lattice/k`), of material `material`.
fn lattice(n: usize, side: f64, pitch: f64, origin: Vec3, material: usize) -> Vec<Part> {
    (0..n * n * n)
        .map(|i| {
            let c = origin + Vec3::new((i / (n * n)) as f64, (i / n % n) as f64, (i % n) as f64) * pitch;
            let name: &'static str = Box::leak(format!("lattice/{i}").into_boxed_str());
            Part {
                name,
                shape: Shape::Cuboid { lo: c, hi: c + side, inward: false },
                material,
                radiance: None,
            }
        })
        .collect()
}

fn options() -> SimplifyOptions {
    SimplifyOptions { alpha: 0.3, rays: 1024, ..SimplifyOptions::default() }
}

/// The multi-pass settings, small: patches of at most 0.25 m, hemi-cube
/// 64, I_final at 0.2 % unshot.
fn settings() -> GsiiSettings {
    let mut pmm = PmmSettings::default();
    pmm.radiosity.patches = Subdivision { factor: 1, max_area: Some(0.25 * 0.25) };
    pmm.radiosity.hemicube.resolution = 64;
    pmm.prr_stop = PrrStop { unshot_fraction: 0.05, seconds: None };
    pmm.final_fraction = 2e-3;
    pmm.specular_rays = 32;
    pmm.delta_rays = 2048;
    pmm.photons = 5000;
    let trials = Adaptive { accuracy: 0.02, min_samples: 64, max_samples: 64 };
    pmm.high = trials;
    pmm.low = Some(trials);
    GsiiSettings { pmm, simplify: options(), r_close: None }
}

fn render(scene: &Scene, integrator: Integrator, budget: Budget) -> Film {
    let options = RenderOptions { integrator, budget, seed: 5, filter: Filter::Box };
    let mut go = |_: &Progress, _: &Film| Flow::Continue;
    render_scene(scene, &options, Start::default(), &mut go).unwrap().film
}

/// Mean luminance of the displayed image and its standard error (the
/// pixels' standard errors are independent).
fn mean_and_error(film: &Film) -> (f64, f64) {
    let image = film.display_image();
    let n = image.pixels.len() as f64;
    let mean = image.pixels.iter().map(|p| p.luminance()).sum::<f64>() / n;
    let se = film.display_std_error_image();
    let var: f64 = se.pixels.iter().map(|p| p.luminance().powi(2)).sum::<f64>() / (n * n);
    (mean, var.sqrt())
}

/// The lattice is one cluster of 27 complex surfaces, replaced by one
/// box; the gsii image has every pixel finite and its mean agrees with
/// the path tracer's on the detailed scene. The tolerance: 4 standard
/// errors of the difference plus 3 % for the radiosity solution's own
/// error (0.2 % unshot, patches of 0.25 m seen beyond r_close = 0.6 m,
/// the box for the lattice), the bias the method accepts.
#[test]
fn a_clustered_scene_renders_as_the_path_tracer_sees_it() {
    let scene = room_with_lattice();
    let simplified = simplify(&scene, &options()).unwrap();
    let complex = simplified.classes.iter().filter(|c| **c == SurfaceClass::Complex).count();
    assert_eq!(complex, 27, "{:?}", simplified.report(&scene));
    assert_eq!(simplified.clusters.len(), 1);
    assert!(simplified.dropped.is_empty());
    let gsii = render(&scene, Integrator::Gsii(settings()), Budget::Samples(1));
    let path = render(&scene, Integrator::Path(PathTracer::default()), Budget::Samples(256));
    assert!(
        gsii.display_image().pixels.iter().all(|p| p.r.is_finite() && p.g.is_finite() && p.b.is_finite())
    );
    let ((g, g_se), (p, p_se)) = (mean_and_error(&gsii), mean_and_error(&path));
    let tolerance = 4.0 * (g_se * g_se + p_se * p_se).sqrt() + 0.03 * p;
    assert!((g - p).abs() < tolerance, "gsii mean {g} +- {g_se}, path {p} +- {p_se}");
}

/// Where method 2's box (Rushmeier et al. 1993, Fig. 5) loses the energy
/// balance of a sparse cluster seen from outside (4³ cubes of side 0.1 at
/// pitch 0.25, uniform diffuse field entering the bounding box, 40,000
/// rays: standard error below 0.0025). Its two terms, each a property of
/// the method rather than of the shrink formula:
/// - interception: black cubes absorb what they intercept; the box is
///   sized by axis-parallel rays, along which the lattice's columns hide
///   each other, so it intercepts far less of a diffuse field than the
///   cluster does;
/// - trapping: with ρ = 0.6 the convex box absorbs exactly (1 - ρ) of
///   what it intercepts, the cluster more (light reflected between the
///   cubes meets them again).
#[test]
fn method_2_loses_a_sparse_clusters_interception_and_trapping() {
    let measure = |rho: f64| {
        let lambertian = |r: f64| Material::lambertian(Rgb::splat(r)).unwrap();
        let scene = Recipe {
            materials: vec![("cubes", lambertian(rho))],
            parts: lattice(4, 0.1, 0.25, Vec3::ZERO, 0),
            spots: Vec::new(),
            eye: Vec3::new(-3.0, 0.5, -3.0),
            target: Vec3::splat(0.5),
            fov_deg: 40.0,
            width: 8,
            height: 8,
        }
        .build()
        .unwrap();
        let all: Vec<u32> = (0..scene.mesh().surfaces().len() as u32).collect();
        let g = ClusterGeometry::of_surfaces(&scene, &all);
        let b = ClusterGeometry::of_box(&shrunk_box(&g, g.bounds(), 4096, 3));
        (absorbed_fraction(&g, g.bounds(), 40_000, 4).g, absorbed_fraction(&b, g.bounds(), 40_000, 4).g)
    };
    let ((cluster_hit, box_hit), (cluster, boxed)) = (measure(0.0), measure(0.6));
    eprintln!(
        "intercepted: cluster {cluster_hit:.4}, box {box_hit:.4}; absorbed at 0.6: cluster {cluster:.4}, box {boxed:.4}"
    );
    let sigma = 0.0025;
    assert!((boxed - 0.4 * box_hit).abs() < 4.0 * sigma, "box absorbs {boxed}, intercepts {box_hit}");
    assert!(cluster > 0.4 * cluster_hit + 4.0 * sigma, "cluster absorbs {cluster}, intercepts {cluster_hit}");
    assert!(cluster_hit > 2.0 * box_hit, "cluster intercepts {cluster_hit}, box {box_hit}");
}
