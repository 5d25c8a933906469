//! `radiant render scene.glb` / `scene.gltf` end to end: the trimesh +
//! pygltflib fixture of the library's tests renders through its own camera
//! (resized to 32 x 32), the skipped directional light is reported, and a
//! truncated file exits with code 2 naming the file, leaving no image
//! behind.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../radiant/tests/fixtures/gltf").join(name)
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("radiant-gltf-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn radiant(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_radiant")).current_dir(dir).args(args).output().unwrap()
}

fn render(dir: &Path, scene: &Path, output: &str) -> Output {
    let args = ["render", scene.to_str().unwrap(), "--width", "32", "--height", "32", "--spp", "4", "--json"];
    radiant(dir, &[&args[..], &["--output", output]].concat())
}

#[test]
fn glb_and_gltf_render_lit_images_with_the_same_pixels() {
    let dir = scratch("render");
    let mut means = Vec::new();
    for (scene, output) in [("scene.glb", "glb"), ("scene.gltf", "gltf")] {
        let out = render(&dir, &fixture(scene), output);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{scene}: {stderr}");
        // glTF directional lights are lights at infinity now, not skipped.
        assert!(!stderr.contains("directional lights are not supported"), "{scene}: {stderr}");
        let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!((summary["width"].as_u64(), summary["height"].as_u64()), (Some(32), Some(32)));
        let image = radiant::io::read_exr(&dir.join(format!("{output}.exr"))).unwrap();
        let mean = image.mean();
        assert!(mean.is_finite() && mean.luminance() > 0.0, "{scene}: the lamp and lights light the room");
        assert!(dir.join(format!("{output}.png")).exists());
        means.push(mean);
    }
    assert_eq!(means[0], means[1], "the same scene and seed give the same image");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn truncated_glb_exits_2_naming_the_file() {
    let dir = scratch("truncated");
    let bytes = std::fs::read(fixture("scene.glb")).unwrap();
    let broken = dir.join("broken.glb");
    std::fs::write(&broken, &bytes[..bytes.len() / 2]).unwrap();
    let out = render(&dir, &broken, "out");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("broken.glb"), "{stderr}");
    assert!(!dir.join("out.exr").exists() && !dir.join("out.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
