//! End-to-end runs of `radiant radiosity` and `radiant heat`: outputs,
//! checkpoint and resume, and bad inputs (exit code 2, a message naming
//! the file, no partial outputs).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn radiant(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_radiant")).args(args).current_dir(dir).output().unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("radiant-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const BOX: &[&str] =
    &["radiosity", "--builtin", "cornell-box", "--threads", "2", "-r", "64", "--stop", "0.001"];

#[test]
fn radiosity_writes_every_output_and_resumes_to_the_same_numbers() {
    let dir = scratch("prr");
    let mut whole = BOX.to_vec();
    whole.extend(["--output", "w.vtu", "--output", "w.ply", "--output", "w.png", "--output", "w.exr"]);
    whole.extend(["--log", "w.csv", "--json", "--width", "64", "--height", "64"]);
    let o = radiant(&whole, &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["w.vtu", "w.ply", "w.png", "w.exr", "w.csv", "w.svg"] {
        assert!(dir.join(f).metadata().unwrap().len() > 100, "{f}");
    }
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(summary["unshot_fraction"].as_f64().unwrap() <= 0.001);
    let first = [BOX, &["--max-shots", "40", "--checkpoint", "k.ckpt", "--output", "r.vtu"]].concat();
    assert!(radiant(&first, &dir).status.success());
    let second = [BOX, &["--resume", "k.ckpt", "--output", "r.vtu"]].concat();
    assert!(radiant(&second, &dir).status.success());
    assert_eq!(std::fs::read(dir.join("r.vtu")).unwrap(), std::fs::read(dir.join("w.vtu")).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn adaptive_radiosity_refines_and_resumes_to_the_same_numbers() {
    let dir = scratch("adaptive");
    let adaptive =
        [BOX, &["--elements", "2", "--adaptive", "0.3", "--adaptive-depth", "2", "--json"]].concat();
    let whole = [&adaptive[..], &["--output", "w.vtu"]].concat();
    let o = radiant(&whole, &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(summary["elements"].as_u64().unwrap() > 4 * summary["patches"].as_u64().unwrap(), "{summary}");
    let first = [&adaptive[..], &["--max-shots", "30", "--checkpoint", "k.ckpt"]].concat();
    assert!(radiant(&first, &dir).status.success());
    let second = [&adaptive[..], &["--resume", "k.ckpt", "--output", "r.vtu"]].concat();
    let o = radiant(&second, &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(dir.join("r.vtu")).unwrap(), std::fs::read(dir.join("w.vtu")).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn radiosity_refuses_corrupt_and_foreign_checkpoints() {
    let dir = scratch("ckpt");
    let first = [BOX, &["--max-shots", "5", "--checkpoint", "k.ckpt"]].concat();
    assert!(radiant(&first, &dir).status.success());
    let mut bytes = std::fs::read(dir.join("k.ckpt")).unwrap();
    let n = bytes.len();
    bytes[n / 2] ^= 0x40;
    std::fs::write(dir.join("bad.ckpt"), &bytes).unwrap();
    let mut old = std::fs::read(dir.join("k.ckpt")).unwrap();
    old[..8].copy_from_slice(b"RADPRR01");
    std::fs::write(dir.join("old.ckpt"), &old).unwrap();
    for (file, extra, what) in [
        ("bad.ckpt", &[][..], "corrupt"),
        ("old.ckpt", &[][..], "format 01 is not supported"),
        ("k.ckpt", &["--subdivide", "2"][..], "different scene"),
        ("missing.ckpt", &[][..], "cannot read"),
        // Each solver option that changes the numbers.
        ("k.ckpt", &["--elements", "2"][..], "different solver options"),
        ("k.ckpt", &["--adaptive", "0.5", "--adaptive-depth", "2"][..], "different solver options"),
        ("k.ckpt", &["--receiver-side"][..], "different solver options"),
        ("k.ckpt", &["--adaptive", "0.5"][..], "different solver options"),
    ] {
        let args = [BOX, &["--resume", file, "--output", "x.vtu"], extra].concat();
        check_refused(&dir, &args, file, what);
    }
    // Another hemi-cube resolution.
    let args: Vec<&str> = BOX.iter().map(|&a| if a == "64" { "32" } else { a }).collect();
    check_refused(
        &dir,
        &[&args[..], &["--resume", "k.ckpt", "--output", "x.vtu"]].concat(),
        "k.ckpt",
        "R=32",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A resume that must fail with exit code 2, naming the file and saying
/// `what`, without writing outputs.
fn check_refused(dir: &Path, args: &[&str], file: &str, what: &str) {
    let o = radiant(args, dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains(file) && stderr(&o).contains(what), "{}", stderr(&o));
    assert!(!dir.join("x.vtu").exists());
}

#[test]
fn heat_solves_the_box_and_writes_csv_and_vtu() {
    let dir = scratch("heat");
    let case = fixture("box.toml");
    let case = case.to_str().unwrap();
    let o = radiant(&["heat", case, "--output", "h.csv", "--json"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(dir.join("h.csv")).unwrap();
    assert!(
        csv.starts_with("surface,area,emissivity,temperature,heat_flux,heat_rate,radiosity,irradiance\n")
    );
    // Parallel unit squares at unit distance, F12 = 0.19982 (Howell C-11),
    // re-radiating side walls: q = (Eb1 - Eb2) / (R1 + 1/(F12 + F1R/2) + R2)
    // = 21 770 W/m²; the default (exact) factors are good to ~1e-7 here.
    let hot: Vec<&str> = csv.lines().find(|l| l.starts_with("hot,")).unwrap().split(',').collect();
    let q: f64 = hot[4].parse().unwrap();
    let f12 = 0.199824;
    let eb = 5.670374419e-8 * (1000f64.powi(4) - 300f64.powi(4));
    let expected = eb / (0.25 + 1.0 / (f12 + (1.0 - f12) / 2.0) + 0.4 / 0.6);
    assert!((q / expected - 1.0).abs() < 1e-4, "{q} vs {expected}");
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(summary["energy_residual"].as_f64().unwrap().abs() < 1e-9);
    assert_eq!(summary["method"], "Direct", "3 nodes: solved directly");
    assert!(summary["solver_choice"].as_str().unwrap().contains("direct (3 nodes <= 4096"), "{summary}");
    // The side walls (given flux) are one node each: said, with the remedy.
    let note = summary["model_note"].as_str().unwrap();
    assert!(note.contains("wall (heat flux given)") && note.contains("--subdivide"), "{note}");
    let o = radiant(&["heat", case, "--subdivide", "3", "--output", "h.vtu", "--cache", "vc"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let again = radiant(&["heat", case, "--subdivide", "3", "--output", "h2.vtu", "--cache", "vc"], &dir);
    assert!(stderr(&again).contains("from the cache"), "{}", stderr(&again));
    assert_eq!(std::fs::read(dir.join("h.vtu")).unwrap(), std::fs::read(dir.join("h2.vtu")).unwrap());
    // Other options, another key: never the stale entry.
    let other = radiant(&["heat", case, "--subdivide", "3", "--ff-tolerance", "1e-4", "--cache", "vc"], &dir);
    assert!(stderr(&other).contains("computed and cached"), "{}", stderr(&other));
    read_back_with_vtk(&dir.join("h.vtu"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
#[ignore = "4374 nodes, about 15 CPU seconds; the choice itself is unit-tested in radiant::heat::choice"]
fn heat_above_the_direct_limit_sweeps_row_by_row_and_says_so() {
    let dir = scratch("heat-large");
    let case = fixture("box.toml");
    // 6 x 27² = 4374 patch nodes, above radiant::heat::DIRECT_MAX_NODES;
    // a loose tolerance (a sweep or two): the choice is tested, not the
    // accuracy.
    let args = ["heat", case.to_str().unwrap(), "--subdivide", "27", "--ff-method", "hemicube", "-r", "2"];
    let o = radiant(&[&args[..], &["--tolerance", "0.5", "--json"]].concat(), &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["method"], "GaussSeidel");
    assert_eq!(summary["nodes"], 4374);
    let choice = summary["solver_choice"].as_str().unwrap();
    assert!(choice.contains("Gauss-Seidel") && choice.contains("4374 nodes > 4096"), "{choice}");
    assert!(stderr(&o).contains(choice), "the summary on stderr states the choice");
    // An explicit --method is not a size choice.
    let o =
        radiant(&[&args[..], &["--tolerance", "0.5", "--json", "--method", "gauss-seidel"]].concat(), &dir);
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(summary["solver_choice"].is_null(), "{summary}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Reads the VTU with the `vtk` Python package: required when CI=true,
/// otherwise skipped with a notice when it is missing.
fn read_back_with_vtk(path: &Path) {
    let script = "import sys, vtk\nr = vtk.vtkXMLUnstructuredGridReader()\nr.SetFileName(sys.argv[1])\nr.Update()\n\
g = r.GetOutput()\nd = g.GetCellData()\nprint(g.GetNumberOfCells(), d.GetArray('heat_flux').GetNumberOfTuples(), d.GetArray('temperature').GetValue(0))\n";
    let probe = Command::new("python3").args(["-c", "import vtk"]).output();
    if !probe.as_ref().is_ok_and(|o| o.status.success()) {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI=true but the vtk Python package is missing"
        );
        eprintln!("notice: the vtk Python package is missing; skipping the VTU read-back");
        return;
    }
    let o = Command::new("python3").args(["-c", script, path.to_str().unwrap()]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    let fields: Vec<&str> = text.split_whitespace().collect();
    assert_eq!(&fields[..2], &["54", "54"], "{text}");
    assert_eq!(fields[2].parse::<f64>().unwrap(), 1000.0, "{text}");
}

fn write_case(dir: &Path, name: &str, text: &str) -> String {
    std::fs::copy(fixture("box.obj"), dir.join("box.obj")).unwrap();
    std::fs::copy(fixture("open_box.obj"), dir.join("open_box.obj")).unwrap();
    std::fs::write(dir.join(name), text).unwrap();
    name.to_string()
}

#[test]
fn heat_bad_inputs_exit_2_naming_file_and_line_without_output() {
    let dir = scratch("heatbad");
    let head = "mesh = \"box.obj\"\n[defaults]\nemissivity = 0.5\nheat_flux = 0.0\n";
    let cases = [
        ("unknown.toml", format!("{head}[[surface]]\nname = \"hott\"\ntemperature = 1.0\n"), ":6:", "not in the mesh"),
        ("emis.toml", format!("{head}[[surface]]\nname = \"hot\"\nemissivity = 1.5\ntemperature = 9.0\n"), ":7:", "(0, 1]"),
        ("neg.toml", format!("{head}[[surface]]\nname = \"hot\"\ntemperature = -5.0\n"), ":7:", "temperature"),
        ("spec.toml", format!("{head}specular_fraction = 1.5\n"), ":5:", "specular_fraction 1.5 is outside [0, 1]"),
        ("specnan.toml", format!("{head}[[surface]]\nname = \"hot\"\nspecular_fraction = nan\ntemperature = 9.0\n"), ":7:", "give a finite number"),
        ("neither.toml", "mesh = \"box.obj\"\n[defaults]\nemissivity = 0.5\n".to_string(), ":1:", "no temperature or heat_flux"),
        (
            "open.toml",
            "mesh = \"open_box.obj\"\nrequire_closed = true\n[defaults]\nemissivity = 0.5\ntemperature = 300.0\n".into(),
            ": the enclosure",
            "not closed",
        ),
    ];
    for (name, text, at, what) in &cases {
        let case = write_case(&dir, name, text);
        let o = radiant(&["heat", &case, "--output", "out.csv"], &dir);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(&format!("{name}{at}")) && err.contains(what), "{name}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!dir.join("out.csv").exists(), "{name}");
    }
    // The open box with the CLI option instead of the case key.
    let case = write_case(
        &dir,
        "open2.toml",
        "mesh = \"open_box.obj\"\n[defaults]\nemissivity = 0.5\ntemperature = 300.0\n",
    );
    let o = radiant(&["heat", &case, "--require-closed", "--output", "out.csv"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!dir.join("out.csv").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn heat_image_is_a_cutaway_of_the_field() {
    let dir = scratch("heatimage");
    let case = fixture("box.toml");
    let case = case.to_str().unwrap();
    let view = ["--eye", "2.5,-1.5,2", "--target", "0.5,0.5,0.5", "--up", "0,0,1"];
    let args = [
        &["heat", case, "--subdivide", "2", "--image", "T.png", "--width", "96", "--height", "64"][..],
        &view,
    ];
    let o = radiant(&[&args.concat()[..], &["--json", "-q"]].concat(), &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // The colour scale spans the case's fixed temperatures: the re-radiating
    // walls settle between them.
    assert_eq!(summary["image"]["low"], 300.0);
    assert_eq!(summary["image"]["high"], 1000.0);
    let png = std::fs::read(dir.join("T.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 96);
    assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), 64);

    for (bad, what) in [
        (vec!["heat", case, "--image", "T.jpg"], "--image T.jpg"),
        (vec!["heat", case, "--eye", "1,2,3"], "give one of them too"),
        (vec!["heat", case, "--image", "U.png", "--width", "0"], "--width 0"),
        (vec!["heat", case, "--image", "U.png", "--eye", "0.5,0.5,0.5", "--target", "0.5,0.5,0.5"], "camera"),
    ] {
        let o = radiant(&bad, &dir);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(what), "{bad:?}: {}", stderr(&o));
        assert!(!dir.join("U.png").exists() && !dir.join("T.jpg").exists());
    }
}

#[test]
fn heat_refuses_ill_posed_and_out_of_range_cases() {
    let dir = scratch("heatillposed");
    std::fs::copy(fixture("box.obj"), dir.join("box.obj")).unwrap();
    let cases = [
        (
            "allflux.toml",
            "mesh = \"box.obj\"\n[defaults]\nemissivity = 0.5\nheat_flux = 10.0\n",
            "undetermined",
        ),
        (
            "huge.toml",
            "mesh = \"box.obj\"\n[defaults]\nemissivity = 0.5\ntemperature = 300.0\n[[surface]]\nname = \"hot\"\ntemperature = 1e100\n",
            "give a finite temperature from 0 to 1e6 K",
        ),
    ];
    for (name, text, what) in cases {
        let case = write_case(&dir, name, text);
        let o = radiant(&["heat", &case, "--output", "out.csv"], &dir);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(name) && err.contains(what), "{name}: {err}");
        assert!(!dir.join("out.csv").exists(), "{name}");
    }
    // A flag the chosen engine does not use is refused, not ignored.
    let case = write_case(
        &dir,
        "ok.toml",
        "mesh = \"box.obj\"\n[defaults]\nemissivity = 0.5\ntemperature = 300.0\n",
    );
    let o = radiant(&["heat", &case, "--coherence", "sc"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--coherence") && stderr(&o).contains("exact"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn heat_with_mirror_walls_is_the_infinite_plates_and_zero_changes_nothing() {
    let dir = scratch("heatspec");
    let original = std::fs::read_to_string(fixture("box.toml")).unwrap();
    // specular_fraction = 0 everywhere: the diffuse solution, byte for byte.
    let zero = original.replace("heat_flux = 0.0\n", "heat_flux = 0.0\nspecular_fraction = 0.0\n");
    let zero = write_case(&dir, "zero.toml", &zero);
    let plain = write_case(&dir, "plain.toml", &original);
    for case in [&zero, &plain] {
        let o = radiant(&["heat", case, "--output", &format!("{case}.csv"), "--json"], &dir);
        assert!(o.status.success(), "{}", stderr(&o));
        let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert!(summary["specular"].is_null(), "{summary}");
    }
    let read = |name: &str| std::fs::read(dir.join(name)).unwrap();
    assert_eq!(read("zero.toml.csv"), read("plain.toml.csv"));
    // Near-perfect mirror side walls make the floor and ceiling infinite
    // parallel plates: q = σ(T1⁴ - T2⁴)/(1/ε1 + 1/ε2 - 1).
    let mirror = original.replace("emissivity = 0.5\n", "emissivity = 1e-6\nspecular_fraction = 1.0\n");
    let mirror = write_case(&dir, "mirror.toml", &mirror);
    let o = radiant(&["heat", &mirror, "--specular-rays", "100000", "--output", "m.csv", "--json"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("specular exchange factors:"), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(summary["specular"]["rays"].as_u64().unwrap() >= 300_000, "{summary}");
    assert!(summary["energy_residual"].as_f64().unwrap().abs() < 1e-9);
    let csv = std::fs::read_to_string(dir.join("m.csv")).unwrap();
    let hot: Vec<&str> = csv.lines().find(|l| l.starts_with("hot,")).unwrap().split(',').collect();
    let q: f64 = hot[4].parse().unwrap();
    let expected = 5.670374419e-8 * (1000f64.powi(4) - 300f64.powi(4)) / (1.0 / 0.8 + 1.0 / 0.6 - 1.0);
    let truncated = summary["specular"]["truncated"].as_f64().unwrap();
    assert!((q / expected - 1.0).abs() < 1e-4 + truncated, "{q} vs {expected} (truncated {truncated})");
    let o = radiant(&["heat", &mirror, "--specular-rays", "0"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).unwrap();
}
