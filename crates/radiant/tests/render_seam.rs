//! The pass-level render seam runs the integrators that existed before it
//! bit-identically: each film below is hashed (FNV-1a over the exact bits
//! of every pixel's Welford statistics and splat sums of the "final"
//! layer) and compared with the hash the pre-seam code (commit 37b94e9)
//! produced for the same scene, options and seed.

use radiant::accel::Bvh;
use radiant::material::{Material, Phong, Rgb};
use radiant::radiosity::{RadiositySettings, StopRule, solve_radiosity};
use radiant::render::{
    Adaptive, Budget, Film, Filter, Flow, RadiosityView, RenderOptions, RenderScene, render, render_radiosity,
};
use radiant::scene::{NamedMaterial, Scene, builtin_scene};

/// FNV-1a (64 bit) over the final layer's exact bits.
fn film_hash(film: &Film) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut feed = |bytes: &[u8]| {
        for b in bytes {
            h = (h ^ *b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    };
    let layer = film.layer("final").expect("a final layer");
    for (p, s) in layer.pixels().iter().zip(layer.splats()) {
        feed(&p.count().to_le_bytes());
        for c in [p.mean(), p.m2(), s.sum] {
            c.to_array().iter().for_each(|x| feed(&x.to_bits().to_le_bytes()));
        }
        feed(&s.weight.to_bits().to_le_bytes());
    }
    h
}

fn sized(scene: Scene, w: u32, h: u32) -> Scene {
    let camera = scene.camera().with_size(w, h).unwrap();
    scene.with_camera(camera)
}

/// The measured Cornell box with a mirror tall block, a glass short block
/// and a glossy back wall: every material kind of the path tracer.
fn specular_box() -> Scene {
    let scene = builtin_scene("cornell-box").unwrap();
    let named = |name: &str, material| NamedMaterial { name: name.into(), material, spectrum: None };
    let mut materials = scene.materials().to_vec();
    materials.push(named("mirror", Material::mirror(Rgb::splat(0.9)).unwrap()));
    materials.push(named("glass", Material::dielectric(1.5).unwrap()));
    let phong = Phong::new(Rgb::splat(0.3), Rgb::splat(0.5), 40.0).unwrap();
    materials.push(named("glossy", Material::Phong(phong)));
    let n = materials.len();
    let mut assignment = scene.surface_materials().to_vec();
    for (s, surface) in scene.mesh().surfaces().iter().enumerate() {
        match surface.name.as_str() {
            "tall_block" => assignment[s] = n - 3,
            "short_block" => assignment[s] = n - 2,
            "back" => assignment[s] = n - 1,
            _ => {}
        }
    }
    Scene::new(scene.mesh().clone(), materials, assignment, scene.emitters().to_vec(), *scene.camera())
        .unwrap()
}

fn path_hash(scene: &Scene, options: &RenderOptions) -> u64 {
    let rs = RenderScene::new(scene);
    let bvh = Bvh::new(rs.triangles());
    film_hash(&render(&rs, &bvh, options, &mut |_, _| Flow::Continue).unwrap().film)
}

#[test]
fn path_tracer_films_are_those_of_the_pre_seam_code() {
    let boxed = sized(builtin_scene("cornell-box").unwrap(), 24, 21);
    let samples = RenderOptions { budget: Budget::Samples(12), seed: 3, ..RenderOptions::default() };
    let specular = sized(specular_box(), 20, 16);
    let boxed_filter = RenderOptions { budget: Budget::Samples(8), seed: 5, filter: Filter::Box, ..samples };
    let adaptive = Adaptive { accuracy: 0.2, min_samples: 2, max_samples: 9 };
    let adaptive = RenderOptions { budget: Budget::Adaptive(adaptive), seed: 7, ..samples };
    let hashes =
        [path_hash(&boxed, &samples), path_hash(&specular, &boxed_filter), path_hash(&boxed, &adaptive)];
    println!("{hashes:#x?}");
    assert_eq!(hashes, EXPECTED_PATH);
}

#[test]
fn radiosity_films_are_those_of_the_pre_seam_code() {
    let scene = sized(builtin_scene("cornell-box").unwrap(), 16, 12);
    let settings = RadiositySettings {
        stop: StopRule { unshot_fraction: 0.05, ..StopRule::default() },
        ..RadiositySettings::default()
    };
    let solution =
        solve_radiosity(&scene, &settings, &mut |_, _, _| radiant::progress::Flow::Continue).unwrap();
    let options = RenderOptions { budget: Budget::Samples(4), seed: 1, ..RenderOptions::default() };
    let film =
        render_radiosity(&RadiosityView::of_solution(&solution), scene.camera(), &options, &mut |_, _| {
            Flow::Continue
        })
        .unwrap()
        .film;
    let hash = film_hash(&film);
    println!("{hash:#x}");
    assert_eq!(hash, EXPECTED_RADIOSITY);
}

const EXPECTED_PATH: [u64; 3] = [0x245c_6062_d3e5_5c99, 0x104f_6807_3385_2b98, 0x1dd5_8648_a781_03a1];
const EXPECTED_RADIOSITY: u64 = 0x2959_babd_fe9d_a40e;

/// The light tracer (the seam's splat level: paths from the lights onto
/// any pixel) sees the diffuse Cornell box as the path tracer does: the
/// image means agree within four standard errors (the light tracer's
/// from four independent seeds), per band.
#[test]
fn light_tracing_splats_converge_to_the_path_traced_image() {
    use radiant::render::{Integrator, LightTracer, Start, render_scene};
    let scene = sized(builtin_scene("cornell-box").unwrap(), 32, 32);
    let path = RenderOptions {
        budget: Budget::Samples(64),
        seed: 1,
        filter: Filter::Box,
        ..RenderOptions::default()
    };
    let rs = RenderScene::new(&scene);
    let bvh = Bvh::new(rs.triangles());
    let film = render(&rs, &bvh, &path, &mut |_, _| Flow::Continue).unwrap().film;
    let pixels = film.layer("final").unwrap().pixels();
    let n = pixels.len() as f64;
    let path_mean = pixels.iter().fold(Rgb::BLACK, |a, p| a + p.mean()) / n;
    let path_var = pixels.iter().fold(Rgb::BLACK, |a, p| a + p.variance() / p.count() as f64) / (n * n);
    let means: Vec<Rgb> = (0..4)
        .map(|seed| {
            let options = RenderOptions {
                integrator: Integrator::Light(LightTracer::default()),
                budget: Budget::Samples(64),
                seed: 10 + seed,
                ..path
            };
            let out =
                render_scene(&scene, &options, Start::default(), &mut |_: &_, _: &_| Flow::Continue).unwrap();
            assert_eq!(out.film.layer("light").unwrap().light_paths(), 64 * 32 * 32);
            out.film.display_image().mean()
        })
        .collect();
    let light_mean = means.iter().fold(Rgb::BLACK, |a, m| a + *m) / 4.0;
    let light_var =
        means.iter().fold(Rgb::BLACK, |a, m| a + (*m - light_mean) * (*m - light_mean)) / (3.0 * 4.0);
    for ((p, l), var) in
        path_mean.to_array().into_iter().zip(light_mean.to_array()).zip((path_var + light_var).to_array())
    {
        let sigma = var.sqrt();
        assert!((p - l).abs() < 4.0 * sigma, "path {path_mean:?}, light {light_mean:?} +- {sigma}");
        assert!(sigma < 0.02 * p, "precise enough to mean something: {sigma} of {p}");
    }
}
