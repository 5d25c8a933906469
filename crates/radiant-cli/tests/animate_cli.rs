//! End-to-end runs of `radiant animate`: frames written, incremental
//! frames cheaper than frames from scratch, a resumed sequence giving the
//! same files, filters, a glTF file's node animation, and bad input (exit
//! code 2, nothing written).

#[path = "../../radiant/tests/support/animated_gltf.rs"]
mod animated_gltf;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn radiant(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_radiant")).args(args).current_dir(dir).output().unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("radiant-animate-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A small, quick cornell-slide: 4 frames a quarter second apart.
const SLIDE: &[&str] = &[
    "animate",
    "--builtin",
    "cornell-slide",
    "--threads",
    "2",
    "-r",
    "32",
    "--subdivide",
    "2",
    "--elements",
    "1",
    "--width",
    "32",
    "--height",
    "32",
    "--fps",
    "4",
];

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn frames_are_written_and_incremental_frames_cost_less_than_fresh_ones() {
    let dir = scratch("frames");
    std::fs::create_dir_all(dir.join("a")).unwrap();
    std::fs::create_dir_all(dir.join("b")).unwrap();
    let a = json(&radiant(&[SLIDE, &["--frames", "0..3", "-o", "a/%02d.png", "--json"]].concat(), &dir));
    let b = json(&radiant(
        &[SLIDE, &["--frames", "0..3", "-o", "b/%02d.png", "--json", "--from-scratch"]].concat(),
        &dir,
    ));
    for k in 0..4 {
        for d in ["a", "b"] {
            assert!(dir.join(format!("{d}/{k:02}.png")).metadata().unwrap().len() > 100);
        }
    }
    assert_eq!(a["frames_written"], 4);
    let frames = a["per_frame"].as_array().unwrap();
    assert!(frames[0]["reshot_patches"].is_null());
    assert!(frames[1]["reshot_patches"].as_u64().unwrap() > 0);
    let rows = |v: &serde_json::Value| -> u64 {
        v["per_frame"].as_array().unwrap()[1..].iter().map(|f| f["rows_rasterised"].as_u64().unwrap()).sum()
    };
    assert!(rows(&a) < rows(&b), "incremental {} rows, from scratch {}", rows(&a), rows(&b));
    for f in a["per_frame"].as_array().unwrap().iter().chain(b["per_frame"].as_array().unwrap()) {
        assert!(f["unshot_fraction"].as_f64().unwrap() <= 0.01, "{f}");
    }
    // Frame 0 is a solve from scratch either way: the same image.
    assert_eq!(std::fs::read(dir.join("a/00.png")).unwrap(), std::fs::read(dir.join("b/00.png")).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_resumed_sequence_writes_the_same_frames() {
    let dir = scratch("resume");
    for d in ["whole", "parts"] {
        std::fs::create_dir_all(dir.join(d)).unwrap();
    }
    let whole = radiant(&[SLIDE, &["--frames", "0..3", "-o", "whole/%d.exr", "-q"]].concat(), &dir);
    assert!(whole.status.success(), "{}", stderr(&whole));
    let first = radiant(&[SLIDE, &["--frames", "0..1", "-o", "parts/%d.exr", "-q"]].concat(), &dir);
    assert!(first.status.success(), "{}", stderr(&first));
    assert!(!dir.join("parts/2.exr").exists());
    let rest =
        radiant(&[SLIDE, &["--frames", "0..3", "-o", "parts/%d.exr", "-q", "--resume"]].concat(), &dir);
    assert!(rest.status.success(), "{}", stderr(&rest));
    for k in 0..4 {
        let (x, y) = (dir.join(format!("whole/{k}.exr")), dir.join(format!("parts/{k}.exr")));
        assert_eq!(std::fs::read(x).unwrap(), std::fs::read(y).unwrap(), "frame {k}");
    }
    // Other options (here R = 48) do not resume this checkpoint.
    let finer: Vec<&str> = SLIDE.iter().map(|a| if *a == "32" { "48" } else { a }).collect();
    let other =
        radiant(&[&finer[..], &["--frames", "0..5", "-o", "parts/%d.exr", "-q", "--resume"]].concat(), &dir);
    assert_eq!(other.status.code(), Some(2), "{}", stderr(&other));
    assert!(stderr(&other).contains("animate.ckpt"), "{}", stderr(&other));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn filters_write_every_frame() {
    let dir = scratch("filters");
    for (k, filter) in
        [["--filter", "box"], ["--filter", "gaussian"], ["--filter", "exponential"]].iter().enumerate()
    {
        for space in ["elements", "pixels"] {
            let out = format!("{k}{space}%d.png");
            let o = json(&radiant(
                &[SLIDE, &["--frames", "0..3", "-o", &out, "--json", "--filter-space", space], filter]
                    .concat(),
                &dir,
            ));
            assert_eq!(o["frames_written"], 4, "{filter:?} {space}");
            for f in 0..4 {
                assert!(dir.join(format!("{k}{space}{f}.png")).exists(), "{filter:?} {space} frame {f}");
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_gltf_animation_is_played_frame_by_frame() {
    let dir = scratch("gltf");
    std::fs::write(dir.join("scene.glb"), animated_gltf::animated_scene().glb()).unwrap();
    // The small settings of SLIDE (after its scene, before its --fps).
    let small = &SLIDE[3..SLIDE.len() - 2];
    let args =
        [&["animate", "scene.glb", "--frames", "0..2", "--fps", "1"], small, &["-o", "%d.png", "--json"]]
            .concat();
    let o = radiant(&args, &dir);
    let summary = json(&o);
    assert!(stderr(&o).contains("morph target weights"), "{}", stderr(&o));
    assert_eq!(summary["frames_written"], 3);
    let frames = summary["per_frame"].as_array().unwrap();
    // The card and the camera move every frame: the update re-shoots.
    assert!(frames[1]["reshot_patches"].as_u64().unwrap() > 0, "{summary}");
    let image = |k: u32| std::fs::read(dir.join(format!("{k}.png"))).unwrap();
    assert_ne!(image(0), image(1));
    assert_ne!(image(1), image(2));
    // The same scene as .gltf + .bin gives the same frames.
    animated_gltf::animated_scene().write_gltf(&dir, "text");
    let text_args: Vec<&str> = args
        .iter()
        .map(|a| {
            if *a == "scene.glb" {
                "text.gltf"
            } else if *a == "%d.png" {
                "t%d.png"
            } else {
                a
            }
        })
        .collect();
    json(&radiant(&text_args, &dir));
    for k in 0..3 {
        assert_eq!(image(k), std::fs::read(dir.join(format!("t{k}.png"))).unwrap());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn pmm_frames_render_each_frames_solution() {
    let dir = scratch("pmm");
    let pmm =
        ["--integrator", "pmm", "--photons", "2000", "--no-low-frequency", "--frames", "0..1", "--json"];
    let o = radiant(&[SLIDE, &pmm, &["-o", "p%d.png"]].concat(), &dir);
    let summary = json(&o);
    assert_eq!(summary["frames_written"], 2);
    assert!(summary["per_frame"][1]["reshot_patches"].as_u64().unwrap() > 0);
    let plain = json(&radiant(&[SLIDE, &["--frames", "0..1", "--json", "-o", "r%d.png"]].concat(), &dir));
    // The same solutions, drawn differently.
    assert_eq!(summary["shots"], plain["shots"]);
    for k in 0..2 {
        let (a, b) = (dir.join(format!("p{k}.png")), dir.join(format!("r{k}.png")));
        assert!(a.metadata().unwrap().len() > 100);
        assert_ne!(std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    }
    // A resumed pmm sequence renders the same frames.
    let pmm = &pmm[..pmm.len() - 3];
    let first = radiant(&[SLIDE, pmm, &["--frames", "0..0", "-o", "q%d.png"]].concat(), &dir);
    assert!(first.status.success(), "{}", stderr(&first));
    let resumed = radiant(&[SLIDE, pmm, &["--frames", "0..1", "-o", "q%d.png", "--resume"]].concat(), &dir);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    assert_eq!(std::fs::read(dir.join("p1.png")).unwrap(), std::fs::read(dir.join("q1.png")).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_is_refused_before_any_work() {
    let dir = scratch("bad");
    let scene = dir.join("s.toml");
    std::fs::write(
        &scene,
        "[camera]\neye = [0, 0, -3]\ntarget = [0, 0, 0]\nfov = 40\nwidth = 8\nheight = 8\n\n\
         [materials.m]\ntype = \"diffuse\"\nreflectance = [0.5, 0.5, 0.5]\n\n\
         [[shape]]\ntype = \"box\"\nname = \"b\"\nmin = [0, 0, 0]\nmax = [1, 1, 1]\nmaterial = \"m\"\n\n\
         [[animation]]\nsurfaces = [\"c\"]\ntimes = [0]\ntranslate = [[0, 0, 0]]\n",
    )
    .unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["animate", "s.toml", "-o", "f%d.png"], "s.toml:19:"),
        (&["animate", "--builtin", "nope", "-o", "f%d.png"], "valid names: cornell-slide"),
        (&["animate", "--builtin", "cornell-slide", "-o", "f.png"], "%d"),
        (&["animate", "--builtin", "cornell-slide", "-o", "f%d.jpg"], ".png or .exr"),
        (&["animate", "--builtin", "cornell-slide", "-o", "f%d.png", "--frames", "9..2"], "--frames"),
        (&["animate", "--builtin", "cornell-slide", "-o", "f%d.png", "--fps", "0"], "--fps"),
        (
            &[
                "animate",
                "--builtin",
                "cornell-slide",
                "-o",
                "f%d.png",
                "--filter",
                "gaussian",
                "--filter-width",
                "-1",
            ],
            "sigma",
        ),
        (
            &["animate", "--builtin", "cornell-slide", "-o", "f%d.png", "--filter", "box", "--resume"],
            "--resume",
        ),
        (&["animate", "--builtin", "cornell-slide", "-o", "no/dir/f%d.png"], "does not exist"),
        (
            &[
                "animate",
                "--builtin",
                "cornell-slide",
                "-o",
                "f%d.png",
                "--integrator",
                "pmm",
                "--filter",
                "box",
            ],
            "--filter-space pixels",
        ),
        (&["animate", "--builtin", "cornell-slide", "-o", "f%d.png", "--resume"], "animate.ckpt"),
    ];
    for (args, expected) in cases {
        let o = radiant(args, &dir);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
    }
    let written: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(written, vec![std::ffi::OsString::from("s.toml")]);
    std::fs::remove_dir_all(&dir).unwrap();
}
