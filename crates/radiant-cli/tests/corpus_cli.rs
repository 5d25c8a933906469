//! `radiant render` on every scene of the corpus (`tests/corpus/`): each
//! renders to a plausible image (finite, lit, no brighter than its
//! light, not negative but for a filter's ringing), and the room renders the same from each mesh format.

use std::path::{Path, PathBuf};
use std::process::Command;

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/corpus")
}

/// Renders `scene` at its own size (32 x 24 when `small`), 8 spp; the mean
/// linear RGB and the image.
fn render(scene: &str, dir: &Path) -> ([f64; 3], radiant::render::Image) {
    let out = dir.join(scene.replace(['/', '.'], "_") + ".exr");
    let mut args = vec!["render", scene, "--spp", "8", "--quiet", "--json", "--output"];
    let out_arg = out.to_string_lossy().into_owned();
    args.push(&out_arg);
    if !scene.contains("thinlens") {
        args.extend(["--width", "32", "--height", "24"]);
    }
    let run = Command::new(env!("CARGO_BIN_EXE_radiant")).current_dir(corpus()).args(&args).output().unwrap();
    assert!(run.status.success(), "{scene}: {}", String::from_utf8_lossy(&run.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let mean: Vec<f64> =
        summary["mean_rgb"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    (mean.try_into().unwrap(), radiant::io::read_exr(&out).unwrap())
}

/// The light's radiance is 12 W/(m^2 sr) at most, the walls' albedo 0.75:
/// a lit room's mean lies well inside (1e-3, 12) per band, every pixel is
/// finite and not negative.
#[test]
fn every_corpus_scene_renders_a_plausible_image() {
    let dir = std::env::temp_dir().join(format!("radiant-corpus-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scenes = [
        "room.obj",
        "room_ascii_ply.toml",
        "room_le_ply.toml",
        "room_be_ply.toml",
        "room_ascii_stl.toml",
        "room_binary_stl.toml",
        "mitsuba/scene.xml",
        "mitsuba/thinlens_crop.xml",
        "mitsuba/legacy.xml",
        "mitsuba/unsupported.xml",
    ];
    let mut means = Vec::new();
    for scene in scenes {
        let (mean, image) = render(scene, &dir);
        assert!(mean.iter().all(|m| *m > 1e-3 && *m < 12.0), "{scene}: mean {mean:?}");
        assert!(image.pixels.iter().all(|p| p.is_finite()), "{scene}");
        // Mitchell's filter (thinlens_crop.xml) has negative lobes: it
        // rings below zero beside bright edges, by a few per cent of the
        // peak at most; every other filter's pixels are not negative.
        let max = image.pixels.iter().map(|p| p.max_component()).fold(0.0, f64::max);
        let floor = if scene.contains("thinlens") { -0.05 * max } else { 0.0 };
        assert!(image.pixels.iter().all(|p| p.min_component() >= floor), "{scene}: below {floor}");
        means.push(mean);
    }
    // The five TOML scenes hold the same room from five files: the same
    // image up to float rounding of the binary formats.
    for m in &means[2..6] {
        assert!(m.iter().zip(&means[1]).all(|(a, b)| (a - b).abs() < 1e-3 * b), "{m:?} vs {:?}", means[1]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
