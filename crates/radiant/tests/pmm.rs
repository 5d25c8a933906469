//! The progressive multi-pass method (`Integrator::Pmm`) as a whole: on a
//! scene without specular surfaces it converges to the path tracer's
//! image; negative light leaves no negative pixel; a render interrupted
//! in any pass and resumed from its checkpoint is bit-identical to an
//! uninterrupted one.

use radiant::geom::Subdivision;
use radiant::render::checkpoint::{Checkpoint, options_key, scene_fingerprint};
use radiant::render::pmm::{INDIRECT, PmmSettings, PrrStop};
use radiant::render::{
    Adaptive, Budget, Film, Filter, Flow, Integrator, PathTracer, Progress, RenderOptions, RenderScene,
    RenderState, Start, render_scene,
};
use radiant::scene::{Scene, builtin_scene};
use std::time::Duration;

fn sized(name: &str, w: u32, h: u32) -> Scene {
    let scene = builtin_scene(name).unwrap();
    let camera = scene.camera().with_size(w, h).unwrap();
    scene.with_camera(camera)
}

/// Coarse, quick settings: patches of a fifth of the scene's diagonal.
fn quick(scene: &Scene, high: Adaptive, low: Option<Adaptive>) -> PmmSettings {
    let side = scene.mesh().bounds().extent().length() / 5.0;
    let mut s = PmmSettings::default();
    s.radiosity.patches = Subdivision { factor: 1, max_area: Some(side * side) };
    s.radiosity.hemicube.resolution = 64;
    s.prr_stop = PrrStop { unshot_fraction: 0.05, seconds: None };
    s.final_fraction = 1e-3;
    s.specular_rays = 64;
    s.delta_rays = 4096;
    s.photons = 20_000;
    s.high = high;
    s.low = low;
    s
}

fn pmm_options(settings: PmmSettings) -> RenderOptions {
    RenderOptions {
        integrator: Integrator::Pmm(settings),
        budget: Budget::Samples(1),
        seed: 2,
        filter: Filter::Box,
    }
}

fn run(scene: &Scene, options: &RenderOptions, start: Start, stop_at: usize) -> (Film, RenderState, bool) {
    let mut reports = 0;
    let mut stop = |_: &Progress, _: &Film| {
        reports += 1;
        if reports == stop_at { Flow::Stop } else { Flow::Continue }
    };
    let out = render_scene(scene, options, start, &mut stop).unwrap();
    let state = RenderState { film: out.film.clone(), position: out.position };
    (out.film, state, out.stopped)
}

/// Quadrant means of the Cornell box without the light and its 3 px
/// halo (where adaptive trials that saw no light in a pixel's first
/// samples stop early: the known bias of per-pixel stopping rules), with
/// their standard errors from the per-pixel sample variances.
fn quadrants(film: &Film, layers: &[&str], mask: &[bool]) -> Vec<(f64, f64)> {
    let (w, h) = (film.width() as usize, film.height() as usize);
    let image = film.display_image();
    (0..4)
        .map(|q| {
            let (mut sum, mut var, mut n) = (0.0, 0.0, 0.0);
            for y in (q / 2) * h / 2..(q / 2 + 1) * h / 2 {
                for x in (q % 2) * w / 2..(q % 2 + 1) * w / 2 {
                    let k = y * w + x;
                    if !mask[k] {
                        continue;
                    }
                    sum += image.pixels[k].luminance();
                    for l in layers {
                        let p = film.layer(l).unwrap().pixels()[k];
                        if p.count() > 1 {
                            var += p.std_error().luminance().powi(2);
                        }
                    }
                    n += 1.0;
                }
            }
            (sum / n, var.sqrt() / n)
        })
        .collect()
}

/// Without specular surfaces, every path is direct light (next-event
/// estimation from the sources) or a radiosity path whose second
/// diffuse vertex takes the converged radiosity: the image is the path
/// tracer's up to the radiosity's discretisation error at that second
/// vertex, which is reflected once more (measured 0.4 % of the image on
/// this box at these settings, 1 % allowed) and the sampling error
/// (four standard errors of both images).
#[test]
fn pmm_converges_to_the_path_image_without_specular_surfaces() {
    let scene = sized("cornell-box", 24, 24);
    let trials = Adaptive { accuracy: 0.02, min_samples: 32, max_samples: 512 };
    let (film, _, _) = run(&scene, &pmm_options(quick(&scene, trials, Some(trials))), Start::default(), 0);
    let path = RenderOptions {
        integrator: Integrator::Path(PathTracer::default()),
        budget: Budget::Samples(1024),
        seed: 5,
        filter: Filter::Box,
    };
    let (reference, _, _) = run(&scene, &path, Start::default(), 0);
    let lit = reference.display_image();
    let (w, h) = (24i64, 24i64);
    let light = |x: i64, y: i64| lit.pixels[(y * w + x) as usize].luminance() > 1.0;
    let mask: Vec<bool> = (0..w * h)
        .map(|k| {
            let (x, y) = (k % w, k / w);
            !(-3..=3).any(|dy| {
                (-3..=3).any(|dx| {
                    let (i, j) = (x + dx, y + dy);
                    (0..w).contains(&i) && (0..h).contains(&j) && light(i, j)
                })
            })
        })
        .collect();
    let pmm = quadrants(&film, &["hf", INDIRECT], &mask);
    let truth = quadrants(&reference, &["final"], &mask);
    for ((m, sm), (t, st)) in pmm.iter().zip(&truth) {
        let sigma = (sm * sm + st * st).sqrt();
        assert!(sigma < 0.01 * t, "precise enough to mean something: {sigma} of {t}");
        assert!((m - t).abs() < 4.0 * sigma + 0.01 * t, "pmm {m} vs path {t} +- {sigma}");
    }
}

/// The test room with its mirror, glass and spotlights, after the high
/// frequency pass: every pixel of the displayed image and of every layer
/// is finite and non-negative, and the negative light did remove light
/// (the radiosity estimate of the sources' direct light is not empty).
#[test]
fn negative_light_leaves_no_negative_pixels() {
    let scene = sized("pmm-room", 48, 27);
    let trials = Adaptive { accuracy: 0.1, min_samples: 4, max_samples: 16 };
    let (film, _, _) = run(&scene, &pmm_options(quick(&scene, trials, None)), Start::default(), 0);
    let display = film.display_image();
    assert!(display.pixels.iter().all(|p| p.is_finite() && p.min_component() >= 0.0));
    for layer in film.layers() {
        let image = film.mean_image(layer.name()).unwrap();
        assert!(image.pixels.iter().all(|p| p.is_finite() && p.min_component() >= 0.0), "{}", layer.name());
    }
    assert!(film.mean_image("direct_prr").unwrap().mean().luminance() > 0.0);
    assert!(
        film.mean_image("caustic").unwrap().mean().luminance() > 0.0,
        "the spotlights' caustics are found"
    );
}

/// Stopped inside the radiosity view, the high-frequency and the
/// low-frequency pass, checkpointed and resumed (each finished pre-pass
/// replayed by its shot count), the render ends bit-identical to an
/// uninterrupted one.
#[test]
fn interrupted_and_resumed_pmm_is_bit_identical() {
    let scene = sized("pmm-mirror-caustic", 20, 15);
    let trials = Adaptive { accuracy: 0.2, min_samples: 2, max_samples: 8 };
    let options = pmm_options(quick(&scene, trials, Some(trials)));
    let every = || Start { from: None, report_every: Duration::ZERO, ..Start::default() };
    let (whole, _, _) = run(&scene, &options, every(), 0);
    // The report numbers (1-based) of the second report of each pass.
    let mut passes = Vec::new();
    let mut record = |p: &Progress, _: &Film| {
        passes.push(p.pass);
        Flow::Continue
    };
    render_scene(&scene, &options, every(), &mut record).unwrap();
    let stops: Vec<usize> =
        (0..3).filter_map(|k| passes.iter().position(|p| *p == k).map(|i| i + 2)).collect();
    assert_eq!(stops.len(), 3, "three passes reported: {passes:?}");
    let (fp, key) = (scene_fingerprint(&RenderScene::new(&scene)), options_key(&options));
    let mut passes_seen = Vec::new();
    for stop_at in stops {
        let (_, cut, stopped) = run(&scene, &options, every(), stop_at);
        assert!(stopped, "stop at report {stop_at}");
        passes_seen.push(cut.position.pass);
        let bytes = Checkpoint::encode(fp, &key, &cut.film, cut.position);
        let read = Checkpoint::decode(&bytes).unwrap();
        read.check(fp, &key).unwrap();
        let (resumed, _, _) = run(&scene, &options, Start { from: Some(read.state), ..every() }, 0);
        assert_eq!(resumed, whole, "stopped at report {stop_at} in pass {}", cut.position.pass);
    }
    passes_seen.dedup();
    assert_eq!(passes_seen, [0, 1, 2], "the stops fall in every pass");
}
