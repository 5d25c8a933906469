//! The reference Cornell box XML, imported, renders with the same image
//! mean as the built-in `cornell-box-mitsuba` (Mitsuba's own triangles)
//! and as Mitsuba 3's 4608 spp reference.

use radiant::accel::Bvh;
use radiant::material::Rgb;
use radiant::render::{Adaptive, Budget, Film, Flow, RenderOptions, RenderScene, render};
use radiant::scene::{Scene, cornell_box_mitsuba, load_mitsuba};
use std::path::Path;

/// `mean_rgb` of data/reference/cornell-box-mitsuba/ref_meta.json (its
/// own error, ~1.8e-3 per pixel over 65,536 pixels, is negligible here).
const MITSUBA_MEAN: [f64; 3] = [0.24443970798582468, 0.14145052211844655, 0.06001417041100255];

/// The displayed image's mean and, per band, the standard error of the
/// image mean from the per-pixel sample variances (independent pixels; the
/// scrambled Sobol points make the sample variance an overestimate, so
/// the bound is conservative).
fn render_mean(scene: &Scene, seed: u64, budget: Budget) -> (Rgb, Rgb) {
    let rs = RenderScene::new(scene);
    let bvh = Bvh::new(rs.triangles());
    let options = RenderOptions { budget, seed, ..RenderOptions::default() };
    let film: Film = render(&rs, &bvh, &options, &mut |_, _| Flow::Continue).unwrap().film;
    let pixels = film.layer("final").unwrap().pixels();
    let n = pixels.len() as f64;
    let var = pixels.iter().fold(Rgb::BLACK, |a, p| a + p.variance() / p.count() as f64) / (n * n);
    (film.display_image().mean(), var.map(f64::sqrt))
}

#[test]
fn imported_cornell_box_renders_like_the_builtin_and_mitsuba() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/reference/cornell-box-mitsuba/cornell_box_mitsuba.xml");
    let imported = load_mitsuba(&path).unwrap();
    let (a, ea) = render_mean(&imported.scene, 11, Budget::Samples(4));
    let (b, eb) = render_mean(&cornell_box_mitsuba(), 12, Budget::Samples(4));
    for (band, reference) in MITSUBA_MEAN.into_iter().enumerate() {
        let (a, b, ea, eb) =
            (a.to_array()[band], b.to_array()[band], ea.to_array()[band], eb.to_array()[band]);
        // 4 standard errors (two-sided p ~ 6e-5 each).
        assert!(
            (a - b).abs() < 4.0 * (ea * ea + eb * eb).sqrt(),
            "band {band}: XML {a} +- {ea} vs builtin {b} +- {eb}"
        );
        assert!((a - reference).abs() < 4.0 * ea, "band {band}: XML {a} +- {ea} vs Mitsuba {reference}");
        assert!(ea < 0.01 * a, "precise enough to mean something: {ea}");
    }
}

/// Regression: splatting under adaptive sampling weighted the image toward
/// the pixels that took more samples and darkened the mean by 7 % at
/// 64 x 64. The stopping rule's own bias is about +0.5 % here and the
/// statistical error of the mean about 0.3 %, so 2 % separates the two.
#[test]
fn adaptive_sampling_keeps_the_image_mean() {
    let scene = cornell_box_mitsuba();
    let scene = scene.clone().with_camera(scene.camera().with_size(64, 64).unwrap());
    let budget = Budget::Adaptive(Adaptive { accuracy: 0.05, min_samples: 10, max_samples: 30 });
    let (mean, _) = render_mean(&scene, 3, budget);
    for (m, reference) in mean.to_array().into_iter().zip(MITSUBA_MEAN) {
        assert!((m / reference - 1.0).abs() < 0.02, "{mean:?} vs Mitsuba {MITSUBA_MEAN:?}");
    }
}
