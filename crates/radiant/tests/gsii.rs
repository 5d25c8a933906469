//! GSII (`Integrator::Gsii`, Rushmeier, Patterson & Veerasamy 1993) as a
//! whole: on a scene with no complex surfaces and `r_close = 0` it is the
//! multi-pass method, bit for bit; simplification is deterministic (a
//! scene with a cluster rendered end to end: `gsii_render.rs`).

use radiant::geom::Subdivision;
use radiant::render::gsii::{GsiiSettings, SimplifyOptions, SurfaceClass, simplify};
use radiant::render::pmm::{PmmSettings, PrrStop};
use radiant::render::{
    Adaptive, Budget, Film, Filter, Flow, Integrator, Progress, RenderOptions, Start, render_scene,
};
use radiant::scene::{Scene, builtin_scene};

fn sized(name: &str, w: u32, h: u32) -> Scene {
    let scene = builtin_scene(name).unwrap();
    let camera = scene.camera().with_size(w, h).unwrap();
    scene.with_camera(camera)
}

fn quick(scene: &Scene) -> PmmSettings {
    let side = scene.mesh().bounds().extent().length() / 5.0;
    let mut s = PmmSettings::default();
    s.radiosity.patches = Subdivision { factor: 1, max_area: Some(side * side) };
    s.radiosity.hemicube.resolution = 48;
    s.prr_stop = PrrStop { unshot_fraction: 0.05, seconds: None };
    s.final_fraction = 1e-2;
    s.specular_rays = 32;
    s.delta_rays = 2048;
    s.photons = 5000;
    let trials = Adaptive { accuracy: 0.05, min_samples: 4, max_samples: 6 };
    s.high = trials;
    s.low = Some(trials);
    s
}

fn render(scene: &Scene, integrator: Integrator) -> Film {
    let options = RenderOptions { integrator, budget: Budget::Samples(1), seed: 3, filter: Filter::Box };
    let mut go = |_: &Progress, _: &Film| Flow::Continue;
    render_scene(scene, &options, Start::default(), &mut go).unwrap().film
}

/// The Cornell box has no surface under A_min: its simplified scene is
/// itself, and with r_close = 0 every indirect ray sees the radiosity
/// solution, as in the multi-pass method: the same film, bit for bit.
#[test]
fn without_complex_surfaces_and_r_close_zero_gsii_is_pmm() {
    let scene = sized("cornell-box", 24, 24);
    let pmm = quick(&scene);
    let simplified = simplify(&scene, &SimplifyOptions::default()).unwrap();
    assert!(simplified.classes.iter().all(|c| *c == SurfaceClass::Normal));
    assert_eq!(simplified.scene.mesh(), scene.mesh());
    let gsii = GsiiSettings { pmm, r_close: Some(0.0), ..GsiiSettings::default() };
    let a = render(&scene, Integrator::Pmm(pmm));
    let b = render(&scene, Integrator::Gsii(gsii));
    assert!(a == b, "gsii with r_close 0 differs from pmm");
    // The paper's floating radius changes the low-frequency pass only.
    let c = render(&scene, Integrator::Gsii(GsiiSettings { pmm, ..GsiiSettings::default() }));
    assert!(c != a);
    assert_eq!(c.layer("hf"), a.layer("hf"));
}

/// Simplifying twice gives the same scene, report and boxes.
#[test]
fn simplification_is_deterministic() {
    let scene = builtin_scene("pmm-room").unwrap();
    let options = SimplifyOptions { alpha: 0.5, rays: 256, ..SimplifyOptions::default() };
    let (a, b) = (simplify(&scene, &options).unwrap(), simplify(&scene, &options).unwrap());
    assert!(!a.clusters.is_empty() || !a.dropped.is_empty(), "{:?}", a.report(&scene));
    assert_eq!(a.scene, b.scene);
    assert_eq!(a.clusters, b.clusters);
    assert_eq!(a.report(&scene), b.report(&scene));
}
