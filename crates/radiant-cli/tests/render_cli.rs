//! `radiant render` end to end: the default run writes both images, an
//! exported built-in renders to the same image, and bad input exits with
//! code 2 leaving no image behind.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("radiant-render-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn radiant(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_radiant")).current_dir(dir).args(args).output().unwrap()
}

fn files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

const TINY: &[&str] = &["--width", "16", "--height", "16", "--spp", "2", "--quiet"];

#[test]
fn default_run_writes_exr_and_png() {
    let dir = scratch("default");
    let mut args = TINY.to_vec();
    args.push("--json");
    let out = radiant(&dir, &["render"].iter().chain(&args).copied().collect::<Vec<_>>());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(files(&dir), ["radiant.exr", "radiant.png"]);
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!((summary["width"].as_u64(), summary["spp"].as_f64()), (Some(16), Some(2.0)));
    let image = radiant::io::read_exr(&dir.join("radiant.exr")).unwrap();
    assert_eq!((image.width, image.height), (16, 16));
    let mean = summary["mean_rgb"][0].as_f64().unwrap();
    assert!((image.mean().r - mean).abs() < 1e-6 * mean.max(1e-3), "EXR mean vs summary {mean}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The exported TOML is the same scene, so the same seed gives the same
/// pixels (up to the EXR's f32 storage, which is exact for both).
#[test]
fn exported_builtin_renders_the_same_image() {
    let dir = scratch("export");
    let out = radiant(&dir, &["render", "--builtin", "cornell-box", "--write-scene", "box.toml", "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(files(&dir), ["box.toml"], "--write-scene exports without rendering");
    let render = |scene: Option<&str>, output: &str| {
        let mut args = vec!["render"];
        args.extend(scene);
        args.extend(TINY);
        args.extend(["--seed", "9", "--output", output]);
        let out = radiant(&dir, &args);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        radiant::io::read_exr(&dir.join(output)).unwrap()
    };
    let builtin = render(None, "a.exr");
    let exported = render(Some("box.toml"), "b.exr");
    assert_eq!(builtin, exported);
    assert_ne!(builtin.mean(), radiant::material::Rgb::BLACK);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--integrator radiosity` solves, then renders through the camera; an
/// OBJ + MTL file renders from a camera given by flags.
#[test]
fn radiosity_integrator_and_obj_scenes_render() {
    let dir = scratch("radiosity");
    let mut args =
        vec!["render", "--integrator", "radiosity", "--patch-size", "0.25", "--elements", "1", "--json"];
    args.extend(TINY);
    let out = radiant(&dir, &args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["integrator"].as_str(), Some("radiosity"));
    assert!(summary["mean_rgb"][0].as_f64().unwrap() > 0.0);
    let obj = Path::new(env!("CARGO_MANIFEST_DIR")).join("../radiant/tests/fixtures/obj_mtl/room.obj");
    let mut args =
        vec!["render", obj.to_str().unwrap(), "--eye", "1,1,4", "--target", "1,0.8,0", "--fov", "60"];
    args.extend(TINY);
    args.extend(["--output", "room.exr"]);
    let out = radiant(&dir, &args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let image = radiant::io::read_exr(&dir.join("room.exr")).unwrap();
    assert!(image.mean().luminance() > 0.0, "the lit floor is in view");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let dir = scratch("bad");
    std::fs::write(
        dir.join("bad_camera.toml"),
        "[camera]\neye = [0, 0, 0]\ntarget = [0, 1, 0]\nup = [0, 1, 0]\nfov = 40\nwidth = 8\nheight = 8\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("missing_mesh.toml"),
        "[camera]\neye = [0, 0, -3]\ntarget = [0, 0, 0]\nfov = 40\nwidth = 8\nheight = 8\n\n[materials.w]\ntype = \"diffuse\"\nreflectance = [0.5, 0.5, 0.5]\n\n[[shape]]\ntype = \"obj\"\nfile = \"nowhere.obj\"\nmaterial = \"w\"\n",
    )
    .unwrap();
    std::fs::write(dir.join("plugin.xml"), "<scene>\n  <shape type=\"hair\"/>\n</scene>\n").unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--builtin", "nope"], "nope"),
        (&["--width", "0"], "empty"),
        (&["bad_camera.toml"], "bad_camera.toml:1:"),
        (&["missing_mesh.toml"], "missing_mesh.toml:12:"),
        (&["plugin.xml", "--strict"], "plugin.xml:2: shape plugin \"hair\""),
        (&["plugin.xml"], "no <sensor> and no geometry"),
        (&["absent.toml"], "absent.toml"),
        (&["--spp", "0"], "--spp 0"),
        (&["--output", "x.jpg"], ".jpg"),
        (&["--output", "no/such/dir/x.exr"], "does not exist"),
        (&["--eye", "1,x,4"], "--eye \"1,x,4\""),
        (&["--up", "0,0,1"], "camera flags"),
        (&["--integrator", "radiosity", "--stop", "2"], "--stop 2"),
        (&["--integrator", "radiosity", "--elements", "0"], "--elements 0"),
    ];
    for (args, message) in cases {
        let mut all = vec!["render", "--quiet"];
        all.extend(*args);
        if !args.contains(&"--spp") {
            all.extend(["--spp", "1"]);
        }
        if !args.contains(&"--width") {
            all.extend(["--width", "8", "--height", "8"]);
        }
        let out = radiant(&dir, &all);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(message) && !stderr.contains("panicked"), "{args:?}: {stderr}");
    }
    assert_eq!(files(&dir), ["bad_camera.toml", "missing_mesh.toml", "plugin.xml"], "no image left behind");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--integrator pmm` renders the mirror-caustic room: the EXR's first
/// part is the displayed image (its mean the summary's), the caustic the
/// method found is there (the path tracer finds nothing but the mirror's
/// reflection of black), and bad method flags exit 2 with no image.
#[test]
fn pmm_renders_the_caustic_a_path_tracer_cannot_find() {
    let dir = scratch("pmm");
    let quick = [
        "render",
        "--builtin",
        "pmm-mirror-caustic",
        "--width",
        "32",
        "--height",
        "24",
        "--prr-stop",
        "0.3",
        "--prr-final",
        "0.2",
        "--patch-size",
        "0.25",
        "--accuracy",
        "0.3",
        "--min-spp",
        "2",
        "--max-spp",
        "4",
        "--photons",
        "20000",
        "--json",
        "--quiet",
    ];
    let mut args = quick.to_vec();
    args.extend(["--integrator", "pmm", "--output", "pmm.exr"]);
    let out = radiant(&dir, &args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let image = radiant::io::read_exr(&dir.join("pmm.exr")).unwrap();
    let mean = summary["mean_rgb"][1].as_f64().unwrap();
    assert!(
        mean > 0.0 && (image.mean().g - mean).abs() < 1e-5 * mean,
        "EXR {:?} vs summary {mean}",
        image.mean()
    );
    let mut args = quick.to_vec();
    args.extend(["--integrator", "path", "--output", "path.exr"]);
    assert!(radiant(&dir, &args).status.success());
    let path = radiant::io::read_exr(&dir.join("path.exr")).unwrap();
    assert!(path.mean().g < 0.01 * image.mean().g, "path {:?} pmm {:?}", path.mean(), image.mean());
    for bad in [["--prr-stop", "2"], ["--prr-stop", "-1s"], ["--source-threshold", "0"]] {
        let mut args = quick.to_vec();
        args.extend(["--integrator", "pmm", "--output", "bad.exr"]);
        args.extend(bad);
        let out = radiant(&dir, &args);
        assert_eq!(out.status.code(), Some(2), "{bad:?}: {}", String::from_utf8_lossy(&out.stderr));
        assert!(!dir.join("bad.exr").exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn npy_output_holds_the_exr_values() {
    let dir = scratch("npy");
    let args: Vec<&str> =
        ["render", "--output", "i.npy", "--output", "i.exr"].iter().chain(TINY).copied().collect();
    let out = radiant(&dir, &args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let bytes = std::fs::read(dir.join("i.npy")).unwrap();
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
    let start = 10 + u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = String::from_utf8_lossy(&bytes[10..start]);
    assert!(header.contains("'descr': '<f4'") && header.contains("'shape': (16, 16, 3)"), "{header}");
    let values: Vec<f64> =
        bytes[start..].chunks(4).map(|c| f64::from(f32::from_le_bytes([c[0], c[1], c[2], c[3]]))).collect();
    let exr = radiant::io::read_exr(&dir.join("i.exr")).unwrap();
    let expected: Vec<f64> = exr.pixels.iter().flat_map(|p| [p.r, p.g, p.b]).collect();
    assert_eq!(values, expected);
    assert!(values.iter().any(|&v| v > 0.0));
}
