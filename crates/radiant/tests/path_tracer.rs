//! Integration tests of the path tracer: a white furnace against its closed
//! form, determinism across thread counts, and the Cornell box against
//! Mitsuba 3's reference mean.
//!
//! Rays are cast by a brute-force caster (every triangle per ray): the slow
//! twin of the BVH, plenty for these few dozen triangles.

use radiant::accel::{Hit, Ray, RayCaster, Vec3f};
use radiant::geom::{Mesh, Vec3};
use radiant::material::{Material, Rgb};
use radiant::render::{
    Budget, Camera, Film, Flow, FovAxis, RenderOptions, RenderScene, Start, render, render_from,
};
use radiant::scene::{Emitter, NamedMaterial, Scene, cornell_box_mitsuba};
use std::time::{Duration, Instant};

/// Every triangle, every ray (Möller & Trumbore 1997), both sides.
struct BruteForce {
    triangles: Vec<[Vec3f; 3]>,
}

impl BruteForce {
    fn hit(&self, k: usize, ray: &Ray) -> Option<Hit> {
        let [a, b, c] = self.triangles[k];
        let (e1, e2) = (b - a, c - a);
        let p = ray.direction.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 {
            return None;
        }
        let inv = 1.0 / det;
        let s = ray.origin - a;
        let u = s.dot(p) * inv;
        let q = s.cross(e1);
        let v = ray.direction.dot(q) * inv;
        let t = e2.dot(q) * inv;
        let inside = u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > ray.t_min && t < ray.t_max;
        inside.then_some(Hit { t, triangle: k as u32, u, v })
    }
}

impl RayCaster for BruteForce {
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        (0..self.triangles.len()).filter_map(|k| self.hit(k, ray)).min_by(|x, y| x.t.total_cmp(&y.t))
    }

    fn occluded(&self, ray: &Ray) -> bool {
        (0..self.triangles.len()).any(|k| self.hit(k, ray).is_some())
    }
}

fn prepare(scene: &Scene) -> (RenderScene, BruteForce) {
    let rs = RenderScene::new(scene);
    let caster = BruteForce { triangles: rs.triangles().to_vec() };
    (rs, caster)
}

fn options(spp: u32, seed: u64) -> RenderOptions {
    RenderOptions { budget: Budget::Samples(spp), seed, ..RenderOptions::default() }
}

fn no_progress() -> impl FnMut(&radiant::render::Progress, &Film) -> Flow {
    |_, _| Flow::Continue
}

/// The image mean and its standard error per band, from the per-pixel
/// sample variances (pixels are independent).
fn mean_and_error(film: &Film) -> (Rgb, Rgb) {
    let pixels = film.layer("final").expect("final layer").pixels();
    let n = pixels.len() as f64;
    let mean = pixels.iter().fold(Rgb::BLACK, |a, p| a + p.mean()) / n;
    let var = pixels.iter().fold(Rgb::BLACK, |a, p| a + p.variance() / p.count() as f64) / (n * n);
    (mean, var.map(f64::sqrt))
}

/// The inside of the unit cube, every wall Lambertian with albedo `a` and
/// emitting `le` toward the inside.
fn furnace(a: f64, le: f64) -> Scene {
    let mut mesh = Mesh::new();
    let s = mesh.add_surface("walls");
    let v = |x: f64, y: f64, z: f64| Vec3::new(x, y, z);
    // Counter-clockwise seen from inside: normals point inwards.
    let quads = [
        [v(0., 0., 0.), v(1., 0., 0.), v(1., 1., 0.), v(0., 1., 0.)],
        [v(0., 0., 1.), v(0., 1., 1.), v(1., 1., 1.), v(1., 0., 1.)],
        [v(0., 0., 0.), v(0., 1., 0.), v(0., 1., 1.), v(0., 0., 1.)],
        [v(1., 0., 0.), v(1., 0., 1.), v(1., 1., 1.), v(1., 1., 0.)],
        [v(0., 0., 0.), v(0., 0., 1.), v(1., 0., 1.), v(1., 0., 0.)],
        [v(0., 1., 0.), v(1., 1., 0.), v(1., 1., 1.), v(0., 1., 1.)],
    ];
    for q in &quads {
        mesh.add_polygon(s, q).unwrap();
    }
    let material = NamedMaterial {
        name: "grey".into(),
        material: Material::lambertian(Rgb::splat(a)).unwrap(),
        spectrum: None,
    };
    let emitter = Emitter::Area { surface: s, radiance: Rgb::splat(le), spectrum: None };
    let camera =
        Camera::new(v(0.5, 0.5, 0.5), v(0.5, 0.5, 1.0), Vec3::Y, 80.0, FovAxis::Smaller, 16, 16).unwrap();
    Scene::new(mesh, vec![material], vec![0], vec![emitter], camera).unwrap()
}

#[test]
fn white_furnace_converges_to_le_over_one_minus_albedo() {
    for (a, le) in [(0.5, 1.0), (0.8, 0.3)] {
        let (rs, caster) = prepare(&furnace(a, le));
        let out = render(&rs, &caster, &options(64, 3), &mut no_progress()).unwrap();
        let (mean, error) = mean_and_error(&out.film);
        let expected = le / (1.0 - a);
        // 4 standard errors of the image mean (two-sided p ~ 6e-5).
        assert!(
            (mean.g - expected).abs() < 4.0 * error.g,
            "a {a}: {mean:?} +- {error:?}, expected {expected}"
        );
        assert!(error.g < 0.02 * expected, "the estimate is precise enough to mean something: {error:?}");
    }
}

#[test]
fn same_seed_same_image_for_any_thread_count() {
    let scene = cornell_box_mitsuba();
    let scene = scene.clone().with_camera(scene.camera().with_size(24, 24).unwrap());
    let (rs, caster) = prepare(&scene);
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| render(&rs, &caster, &options(6, 42), &mut no_progress()).unwrap().film)
    };
    let one = run(1);
    assert_eq!(one, run(2));
    let other_seed = render(&rs, &caster, &options(6, 43), &mut no_progress()).unwrap().film;
    assert_ne!(one, other_seed);
}

/// `mean_rgb` of Mitsuba's 4608 spp reference (ref_meta.json), RMSE 1.8e-3
/// per pixel, so its image mean is exact for this test's purposes.
const MITSUBA_MEAN: [f64; 3] = [0.24443970798582468, 0.14145052211844655, 0.06001417041100255];

/// At the reference's own resolution and filter (256 x 256, Gaussian 0.5
/// px): at lower resolutions the filter reaches relatively further past the
/// frame and darkens the border (measured: -0.4 % at 64 x 64).
#[test]
fn cornell_box_mean_matches_mitsuba() {
    let (rs, caster) = prepare(&cornell_box_mitsuba());
    let start = Instant::now();
    let out = render(&rs, &caster, &options(4, 7), &mut no_progress()).unwrap();
    let (mean, error) = mean_and_error(&out.film);
    let rate = out.samples as f64 / start.elapsed().as_secs_f64();
    eprintln!(
        "cornell-box-mitsuba 256x256 4 spp: mean {mean:?} +- {error:?}, {rate:.0} samples/s (brute force)"
    );
    for (band, (m, e)) in [(mean.r, error.r), (mean.g, error.g), (mean.b, error.b)].into_iter().enumerate() {
        assert!(
            (m - MITSUBA_MEAN[band]).abs() < 4.0 * e,
            "band {band}: {m} +- {e} vs Mitsuba {}",
            MITSUBA_MEAN[band]
        );
    }
}

#[test]
fn progress_callback_can_stop_and_sees_snapshots() {
    let scene = cornell_box_mitsuba();
    let scene = scene.clone().with_camera(scene.camera().with_size(16, 16).unwrap());
    let (rs, caster) = prepare(&scene);
    let mut seen = Vec::new();
    let mut stop_after_two = |p: &radiant::render::Progress, film: &Film| {
        seen.push((p.wave, p.min_spp, film.sample_count("final")));
        if p.wave == 2 { Flow::Stop } else { Flow::Continue }
    };
    // Reports at wave ends only: mid-wave reports come by wall time (a
    // wave slower than `report_every` on a loaded machine adds one).
    let waves_only = Start { report_every: Duration::from_secs(3600), ..Start::default() };
    let out = render_from(&rs, &caster, &options(100, 1), waves_only, &mut stop_after_two).unwrap();
    assert!(out.stopped);
    // Waves double: 1 then 2 more samples per pixel.
    assert_eq!(seen, vec![(1, 1, 256), (2, 3, 768)]);
}

#[test]
fn adaptive_sampling_stops_converged_pixels() {
    let (rs, caster) = prepare(&furnace(0.5, 1.0));
    let adaptive = radiant::render::Adaptive { accuracy: 0.05, min_samples: 10, max_samples: 30 };
    let opts = RenderOptions { budget: Budget::Adaptive(adaptive), ..options(1, 5) };
    let out = render(&rs, &caster, &opts, &mut no_progress()).unwrap();
    for p in out.film.layer("final").unwrap().pixels() {
        assert!((10..=30).contains(&p.count()));
        let converged = p.std_error().luminance() <= 0.05 * p.mean().luminance();
        assert!(converged || p.count() == 30, "{} samples, not converged", p.count());
    }
}

#[test]
#[ignore = "throughput measurement; run with --ignored --nocapture"]
fn throughput_cornell_box() {
    let scene = cornell_box_mitsuba();
    let (rs, caster) = prepare(&scene);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let out = pool.install(|| render(&rs, &caster, &options(8, 1), &mut no_progress()).unwrap());
        let rate = out.samples as f64 / out.elapsed.as_secs_f64();
        eprintln!("{threads} thread(s): {} samples in {:.2?}: {rate:.0} samples/s", out.samples, out.elapsed);
    }
}

/// The original box: red wall on the image's left, green on its right, as
/// in every photograph of it; a sane, finite image. Under the reddish light
/// (RGB ~ (20.7, 10.9, 2.8)) directly lit green paint reflects G/R =
/// (0.378 * 10.9) / (0.105 * 20.7) ~ 1.9 and red paint R/G ~ 24.
#[test]
fn original_cornell_box_is_oriented_and_lit() {
    let scene = radiant::scene::cornell_box();
    let (rs, caster) = prepare(&scene.clone().with_camera(scene.camera().with_size(32, 32).unwrap()));
    let image =
        render(&rs, &caster, &options(8, 2), &mut no_progress()).unwrap().film.mean_image("final").unwrap();
    let (left, right) = (image.pixel(1, 16), image.pixel(30, 16));
    assert!(left.r > 5.0 * left.g && right.g > 1.2 * right.r, "left {left:?} right {right:?}");
    let mean = image.mean();
    assert!(mean.is_finite() && mean.g > 0.05 && mean.r > mean.b, "{mean:?}");
}

/// A Lambertian floor (rho = 0.5) one unit below a point source of
/// intensity pi: the radiance straight below is `rho/pi * I cos / d^2 =
/// 0.5` (closed form; the 0.2 degree view spans a 0.1 % change of cos/d^2).
/// A spot light aimed there gives the same inside its cone and nothing
/// outside it.
#[test]
fn point_and_spot_lights_match_the_inverse_square_law() {
    let mut mesh = Mesh::new();
    let s = mesh.add_surface("floor");
    let v = |x: f64, z: f64| Vec3::new(x, 0.0, z);
    mesh.add_polygon(s, &[v(-5.0, -5.0), v(-5.0, 5.0), v(5.0, 5.0), v(5.0, -5.0)]).unwrap();
    let material = NamedMaterial {
        name: "grey".into(),
        material: Material::lambertian(Rgb::splat(0.5)).unwrap(),
        spectrum: None,
    };
    let below =
        |x: f64| Camera::new(Vec3::new(x, 3.0, 0.0), v(x, 0.0), Vec3::Z, 0.2, FovAxis::Y, 4, 4).unwrap();
    let light = Vec3::new(0.0, 1.0, 0.0);
    let intensity = Rgb::splat(std::f64::consts::PI);
    let spot = Emitter::Spot {
        position: light,
        direction: -Vec3::Y,
        intensity,
        cone_angle_deg: 30.0,
        falloff_start_deg: 20.0,
    };
    for (emitter, x, expected) in [
        (Emitter::Point { position: light, intensity }, 0.0, 0.5),
        (spot.clone(), 0.0, 0.5),
        (spot, 1.0, 0.0), // 45 degrees off the axis: outside the cone
    ] {
        let scene =
            Scene::new(mesh.clone(), vec![material.clone()], vec![0], vec![emitter], below(x)).unwrap();
        let (rs, caster) = prepare(&scene);
        let (mean, _) =
            mean_and_error(&render(&rs, &caster, &options(4, 1), &mut no_progress()).unwrap().film);
        assert!((mean.g - expected).abs() < 1e-3, "at x = {x}: {mean:?}, expected {expected}");
    }
}
