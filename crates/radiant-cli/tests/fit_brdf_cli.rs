//! `radiant fit-brdf` end to end through the real binary: synthetic CSV and
//! MERL data from known parameters, the outputs (JSON, plots, material
//! blocks that load in a scene, reflectance hemispheres) and bad input.

use radiant::fit::{Layout, ModelParams, synthesize, write_merl_bytes};
use radiant::geom::Vec3;
use radiant::material::{Material, Rgb, WardNormalisation};
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn radiant(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_radiant")).args(args).current_dir(dir).output().expect("run radiant")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("radiant-cli-fit-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Writes samples of `m` as CSV (one band when `bands == 1`).
fn write_csv(path: &Path, m: &Material, bands: usize) {
    let layout = Layout { incidence_deg: vec![(0.0, 0.0), (30.0, 0.0), (60.0, 0.0)], ..Layout::default() };
    let data = synthesize(|wi, wo| m.eval(wo, wi).to_array(), bands, &layout, 0.0, 1);
    let angles = |w: Vec3| (w.z.clamp(-1.0, 1.0).acos(), w.y.atan2(w.x));
    let mut text = if bands == 1 {
        "theta_i,phi_i,theta_o,phi_o,value\n"
    } else {
        "theta_i,phi_i,theta_o,phi_o,r,g,b\n"
    }
    .to_string();
    for s in &data.samples {
        let ((ti, pi), (to, po)) = (angles(s.wi), angles(s.wo));
        let values: Vec<String> = s.value[..bands].iter().map(|v| v.to_string()).collect();
        let _ = writeln!(text, "{ti},{pi},{to},{po},{}", values.join(","));
    }
    std::fs::write(path, text).unwrap();
}

const SCENE: &str = "[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\nfov = 40\nwidth = 8\nheight = 8\n\n\
[[shape]]\ntype = \"rectangle\"\nmaterial = \"fitted_rms\"\ncorner = [-1, -1, 0]\nedge1 = [2, 0, 0]\nedge2 = [0, 2, 0]\n\n";

#[test]
fn fits_ward_samples_and_writes_every_output() {
    let dir = scratch("ward");
    let truth =
        ModelParams::Ward { rho_d: Rgb::splat(0.3), rho_s: Rgb::splat(0.1), alpha_x: 0.15, alpha_y: 0.15 };
    write_csv(&dir.join("d.csv"), &truth.material().unwrap(), 1);
    let out = radiant(
        &["fit-brdf", "d.csv", "--json", "--plot", "l.svg", "--material", "m.toml", "--hemisphere", "h.csv"],
        &dir,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("rms error (1/sr)") && stderr(&out).contains("lobe error"),
        "{}",
        stderr(&out)
    );
    let fits: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(fits.as_array().map(Vec::len), Some(2), "{fits}");
    for (f, criterion) in fits.as_array().unwrap().iter().zip(["rms", "lobe"]) {
        assert_eq!((f["model"].as_str(), f["criterion"].as_str()), (Some("ward"), Some(criterion)));
        for (name, want) in [("rho_d", 0.3), ("rho_s", 0.1), ("alpha", 0.15)] {
            let got = f["params"][name].as_f64().unwrap();
            assert!((got - want).abs() < 0.01 * want, "{criterion} {name}: {got}");
        }
        assert!(f["rms"].as_f64().unwrap() < 1e-4 && f["lobe_error"].as_f64().unwrap() < 1e-2, "{f}");
        assert!(f["max_albedo"].as_f64().unwrap() <= 1.0);
    }
    let svg = std::fs::read_to_string(dir.join("l.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("theta_i = 60 deg"));
    // The material block loads in a scene as Ward's published model with
    // exactly the fitted parameters.
    let block = std::fs::read_to_string(dir.join("m.toml")).unwrap();
    let scene = radiant::scene::parse_scene(&(SCENE.to_string() + &block), &dir.join("s.toml")).unwrap();
    let Material::Ward(w) = scene.material_of(0).material else { panic!("{block}") };
    assert_eq!(w.normalisation(), WardNormalisation::Ward1992);
    assert_eq!(w.alpha().0, fits[0]["params"]["alpha"].as_f64().unwrap());
    for suffix in ["rms", "lobe"] {
        let table = std::fs::read_to_string(dir.join(format!("h-{suffix}.csv"))).unwrap();
        let rows = table.lines().filter(|l| !l.starts_with('#')).count();
        assert_eq!(rows, 1 + 18 * 18 * 72, "header + 18 incidence angles x 18 x 72 cells");
    }
}

#[test]
fn reads_merl_tables() {
    let dir = scratch("merl");
    let truth = ModelParams::SandfordRobertson {
        rho_d: Rgb::new(0.2, 0.15, 0.1),
        epsilon: Rgb::new(0.2, 0.25, 0.3),
        b: 0.5,
        e: 0.2,
    };
    let m = truth.material().unwrap();
    std::fs::write(dir.join("t.binary"), write_merl_bytes(|wi, wo| m.eval(wo, wi).to_array())).unwrap();
    let args =
        ["fit-brdf", "t.binary", "--model", "sandford-robertson", "--criterion", "rms", "--merl-step", "6"];
    let out = radiant(&[&args[..], &["--json", "--quiet"]].concat(), &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let f: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for (name, want) in [("b", 0.5), ("e", 0.2)] {
        let got = f["params"][name].as_f64().unwrap();
        assert!((got - want).abs() < 0.01 * want, "{name}: {got}\n{f}");
    }
    let rho_d = f["params"]["rho_d"].as_array().unwrap();
    assert!((rho_d[2].as_f64().unwrap() - 0.1).abs() < 1e-3, "{f}");
    // A truncated table is refused.
    std::fs::write(dir.join("bad.binary"), &write_merl_bytes(|_, _| [0.1; 3])[..1000]).unwrap();
    let out = radiant(&["fit-brdf", "bad.binary"], &dir);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("bad.binary: 1000 bytes, a MERL table has"), "{}", stderr(&out));
}

#[test]
fn bad_input_exits_2_naming_file_and_line() {
    let dir = scratch("bad");
    let header = "theta_i,phi_i,theta_o,phi_o,value\n";
    let cases: [(&str, String, &str); 6] = [
        ("empty.csv", String::new(), "empty.csv:1: empty file"),
        ("header.csv", header.into(), "header.csv:1: no samples"),
        ("nan.csv", format!("{header}0.1,0,0.2,3,0.3\n0.1,0,0.3,3,nan\n"), "nan.csv:3: BRDF value is NaN"),
        ("negative.csv", format!("{header}0.1,0,0.2,3,-0.3\n"), "negative.csv:2: negative BRDF value"),
        (
            "columns.csv",
            "theta_i,phi_i,theta_o,value\n0.1,0,0.2,1\n".into(),
            "columns.csv:1: missing column \"phi_o\"",
        ),
        ("degrees.csv", format!("{header}30,0,20,180,0.3\n"), "degrees.csv:2: theta_i = 30 rad"),
    ];
    for (name, text, expected) in cases {
        std::fs::write(dir.join(name), text).unwrap();
        let out = radiant(&["fit-brdf", name, "--criterion", "rms"], &dir);
        assert_eq!(out.status.code(), Some(2), "{name}: {}", stderr(&out));
        assert!(stderr(&out).contains(expected), "{name}: {}", stderr(&out));
        assert!(!stderr(&out).contains("panicked"));
    }
    // No in-plane scans for the lobe criterion.
    std::fs::write(dir.join("scattered.csv"), format!("{header}0.1,0,0.2,1,0.3\n0.2,0,0.3,2,0.3\n")).unwrap();
    let out = radiant(&["fit-brdf", "scattered.csv", "--criterion", "lobe"], &dir);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("needs in-plane scans"), "{}", stderr(&out));
    let out = radiant(&["fit-brdf", "missing.csv"], &dir);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let out = radiant(&["fit-brdf", "scattered.csv", "--criterion", "rms", "--plot", "p.jpg"], &dir);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(!dir.join("p.jpg").exists());
}

#[test]
fn unreadable_data_and_unwritable_outputs_are_refused_before_the_fit() {
    let dir = scratch("preflight");
    let truth =
        ModelParams::Ward { rho_d: Rgb::splat(0.3), rho_s: Rgb::splat(0.1), alpha_x: 0.15, alpha_y: 0.15 };
    write_csv(&dir.join("d.csv"), &truth.material().unwrap(), 1);
    // An output in a directory that does not exist: exit 2 naming it, and
    // no other output written.
    let out = radiant(&["fit-brdf", "d.csv", "--plot", "l.svg", "--material", "no/m.toml"], &dir);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("the directory no does not exist"), "{}", stderr(&out));
    assert!(!stderr(&out).contains("rms error"), "the fit ran: {}", stderr(&out));
    assert!(!dir.join("l.svg").exists());
    // A directory given as the data, and bytes that are not UTF-8 text.
    let out = radiant(&["fit-brdf", "."], &dir);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("only regular files are read"), "{}", stderr(&out));
    std::fs::write(dir.join("latin1.csv"), b"theta_i,phi_i,theta_o,phi_o,value\n0,0,0.1,0,0.3 \xb0\n")
        .unwrap();
    let out = radiant(&["fit-brdf", "latin1.csv"], &dir);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("latin1.csv:2: not UTF-8 text"), "{}", stderr(&out));
}

#[test]
fn every_output_is_the_same_bytes_on_1_and_2_threads() {
    let dir = scratch("threads");
    let truth = ModelParams::SandfordRobertson {
        rho_d: Rgb::new(0.2, 0.15, 0.1),
        epsilon: Rgb::new(0.2, 0.25, 0.3),
        b: 0.5,
        e: 0.2,
    };
    write_csv(&dir.join("d.csv"), &truth.material().unwrap(), 3);
    let files = ["l.svg", "m.toml", "h-rms.csv", "h-lobe.csv"];
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let args =
            ["fit-brdf", "d.csv", "--model", "sandford-robertson", "--json", "-q", "--threads", threads];
        let extra =
            ["--plot", "l.svg", "--material", "m.toml", "--hemisphere", "h.csv", "--hemisphere-step", "15"];
        let out = radiant(&[&args[..], &extra[..]].concat(), &dir);
        assert!(out.status.success(), "{}", stderr(&out));
        let mut bytes = vec![out.stdout];
        bytes.extend(files.map(|f| std::fs::read(dir.join(f)).unwrap()));
        outputs.push(bytes);
    }
    for (k, name) in ["stdout"].iter().chain(&files).enumerate() {
        assert!(outputs[0][k] == outputs[1][k], "{name} differs between 1 and 2 threads");
    }
}
