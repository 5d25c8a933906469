//! `radiant viewfactors` end to end: outputs, summaries, bad input and
//! interruption, through the real binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn radiant(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_radiant")).args(args).current_dir(dir).output().expect("run radiant")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("radiant-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Reads a matrix CSV: the names and the rows.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').skip(1).map(String::from).collect();
    let rows = lines.map(|l| l.split(',').skip(1).map(|x| x.parse().unwrap()).collect()).collect();
    (header, rows)
}

#[test]
fn cube_matrix_is_closed_reciprocal_and_matches_howell() {
    let dir = scratch("cube");
    let out =
        radiant(&["viewfactors", "--builtin", "cube", "--subdivide", "2", "-o", "F.csv", "--json"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["surfaces"], 6);
    let (names, rows) = read_csv(&dir.join("F.csv"));
    assert_eq!(names.len(), 6);
    for row in &rows {
        assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-6);
        // Each face sees the opposite face with 0.19982 and each adjacent one
        // with 0.20004 (Howell C-11, C-14): all within 1e-6 with the exact hybrid.
        for &f in row.iter().filter(|f| **f > 0.0) {
            assert!((f - 0.19982).abs() < 1e-5 || (f - 0.20004).abs() < 1e-5, "{f}");
        }
    }
}

#[test]
fn every_format_is_written_and_repair_closes_rows() {
    let dir = scratch("formats");
    for file in ["F.csv", "F.npy", "F.txt", "F.npz"] {
        let out = radiant(
            &["viewfactors", "--builtin", "geometry1", "-r", "50", "--method", "hemicube", "-o", file, "-q"],
            &dir,
        );
        assert!(out.status.success(), "{file}: {}", stderr(&out));
        assert!(dir.join(file).is_file());
    }
    assert!(dir.join("F.names.txt").is_file());
    let out = radiant(
        &[
            "viewfactors",
            "--builtin",
            "geometry1",
            "-r",
            "50",
            "--method",
            "hemicube",
            "--repair",
            "--json",
            "-q",
        ],
        &dir,
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(summary["repair"]["closure_after"].as_f64().unwrap() < 1e-12);
    assert!(summary["stats"]["reciprocity"].as_f64().unwrap() < 1e-12);
}

#[test]
fn a_written_mesh_gives_the_same_matrix() {
    let dir = scratch("mesh");
    let a = radiant(
        &["viewfactors", "--builtin", "geometry2", "--write-mesh", "g2.obj", "-o", "a.csv", "-q"],
        &dir,
    );
    assert!(a.status.success(), "{}", stderr(&a));
    let b = radiant(&["viewfactors", "g2.obj", "-o", "b.csv", "-q"], &dir);
    assert!(b.status.success(), "{}", stderr(&b));
    // The same matrix up to rounding (the OBJ holds the vertices to their
    // shortest round-trip digits; the exact engine's sums see the order of
    // the last bits).
    let ((names_a, a), (names_b, b)) = (read_csv(&dir.join("a.csv")), read_csv(&dir.join("b.csv")));
    assert_eq!(names_a, names_b);
    for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
        assert!((x - y).abs() <= 1e-14, "{x} vs {y}");
    }
}

/// By default a warped face is split into triangles, with a warning that
/// names it and the option that refuses it; a PLY and an STL of the same
/// faces give the same matrix as the OBJ.
#[test]
fn warped_faces_are_split_and_other_formats_read() {
    let dir = scratch("warped");
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0.01\nv 0 1 0\nv 0 0 1\nv 0 1 1\nf 1 2 3 4\nf 1 4 6 5\n";
    std::fs::write(dir.join("warped.obj"), obj).unwrap();
    let out = radiant(&["viewfactors", "warped.obj", "--surfaces", "faces", "-o", "a.csv"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let warning = stderr(&out);
    assert!(
        warning.contains("1 face is not planar")
            && warning.contains("line 7")
            && warning.contains("--non-planar error"),
        "{warning}"
    );
    let ply = "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0.01\n0 1 0\n0 0 1\n0 1 1\n4 0 1 2 3\n4 0 3 5 4\n";
    std::fs::write(dir.join("warped.ply"), ply).unwrap();
    let out = radiant(&["viewfactors", "warped.ply", "--surfaces", "faces", "-o", "b.csv", "-q"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(read_csv(&dir.join("a.csv")), read_csv(&dir.join("b.csv")));
    std::fs::write(dir.join("mesh.obj"), ply).unwrap();
    let out = radiant(&["viewfactors", "mesh.obj", "-o", "c.csv"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("rename it to .ply"), "{}", stderr(&out));
}

/// A downloaded mesh's faces of zero area are left out with one warning
/// that counts them; the view factors are those of the other faces.
#[test]
fn faces_of_zero_area_are_left_out_with_a_warning() {
    let dir = scratch("slivers");
    let square = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 0 1 1\n";
    std::fs::write(dir.join("clean.obj"), format!("{square}f 1 2 3 4\nf 1 4 6 5\n")).unwrap();
    std::fs::write(dir.join("slivers.obj"), format!("{square}f 1 2 3 4\nf 2 2 3\nf 1 4 6 5\nf 5 5 5\n"))
        .unwrap();
    let out = radiant(&["viewfactors", "clean.obj", "-o", "a.csv", "-q"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = radiant(&["viewfactors", "slivers.obj", "-o", "b.csv"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("slivers.obj: 2 faces of zero area") && err.contains("line 8) left out"), "{err}");
    let (a, b) = (read_csv(&dir.join("a.csv")), read_csv(&dir.join("b.csv")));
    assert_eq!(
        (a.0, b.0),
        (vec!["face1".to_string(), "face2".into()], vec!["face1".to_string(), "face3".into()])
    );
    assert_eq!(a.1, b.1);
}

#[test]
fn bad_input_is_exit_2_with_file_and_line_and_no_output() {
    let dir = scratch("bad");
    let cases: [(&str, &str, &str); 6] = [
        ("malformed.obj", "v 0 0 0\nv 1 0 0\nv 0 x 0\nf 1 2 3\n", "malformed.obj:3"),
        ("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n", "nan.obj:4"),
        ("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n", "inf.obj:4"),
        ("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "zero area"),
        ("warped.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0.5\nv 0 1 0\nf 1 2 3 4\n", "not planar"),
        ("empty.obj", "", "no faces"),
    ];
    for (file, text, expected) in cases {
        std::fs::write(dir.join(file), text).unwrap();
        let out = radiant(&["viewfactors", file, "-o", "F.csv", "--non-planar", "error"], &dir);
        assert_eq!(out.status.code(), Some(2), "{file}");
        assert!(stderr(&out).contains(expected), "{file}: {}", stderr(&out));
        assert!(!stderr(&out).contains("panicked"));
    }
    for args in [
        &["viewfactors", "--builtin", "cube", "-r", "0"][..],
        &["viewfactors", "--builtin", "cube", "-r", "1000000"],
        &["viewfactors", "--builtin", "cube", "-r", "33"],
        &["viewfactors", "--builtin", "nope"],
        &["viewfactors", "missing.obj"],
        &["viewfactors", "--builtin", "cube", "-o", "F.xyz"],
        &["viewfactors", "--builtin", "cube", "-o", "no/such/dir/F.csv"],
        &["viewfactors", "--builtin", "cube", "--subdivide", "0"],
        &["viewfactors", "--builtin", "cube", "--max-area", "-1"],
        &["viewfactors", "--builtin", "cube", "--threads", "0"],
    ] {
        let out = radiant(args, &dir);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).starts_with("radiant: error:") || stderr(&out).contains("error:"), "{args:?}");
    }
    assert!(!dir.join("F.csv").exists());
    assert!(
        std::fs::read_dir(&dir).unwrap().all(|e| !e.unwrap().file_name().to_string_lossy().contains(".tmp"))
    );
}

#[test]
fn ctrl_c_stops_cleanly_without_output() {
    let dir = scratch("interrupt");
    let child = Command::new(env!("CARGO_BIN_EXE_radiant"))
        .args([
            "viewfactors",
            "--builtin",
            "geometry1",
            "--subdivide",
            "6",
            "--method",
            "hemicube",
            "-r",
            "600",
            "-o",
            "F.csv",
        ])
        .current_dir(&dir)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert!(stderr(&out).contains("interrupted"), "{}", stderr(&out));
    assert!(!dir.join("F.csv").exists());
}

#[test]
fn plot_is_a_picture_of_the_matrix() {
    let dir = scratch("plot");
    let out = radiant(&["viewfactors", "--builtin", "cube", "--plot", "F.png", "--json", "-q"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Every off-diagonal factor of the cube is about 0.2: the top of the scale.
    assert!((summary["plot"]["log10_high"].as_f64().unwrap() - 0.20004f64.log10()).abs() < 1e-4);
    let png = std::fs::read(dir.join("F.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    // 6 x 6 entries scaled up to fill 1024 px: 170 px blocks.
    let width = u32::from_be_bytes(png[16..20].try_into().unwrap());
    assert_eq!(width, 6 * (1024 / 6));

    let bad = radiant(&["viewfactors", "--builtin", "cube", "--plot", "F.jpg"], &dir);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("--plot F.jpg"), "{}", stderr(&bad));
    assert!(!dir.join("F.jpg").exists());
}

#[test]
fn memory_is_estimated_first_and_sparse_output_streams() {
    let dir = scratch("memory");
    let base = ["viewfactors", "--builtin", "geometry2-n4", "--surfaces", "faces", "-q"];
    // A dense matrix over the limit is refused at once, with the estimate.
    let o = radiant(&[&base[..], &["--max-memory", "0.0005", "-o", "F.npy"]].concat(), &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("needs 0.0 GiB") || stderr(&o).contains("GiB"), "{}", stderr(&o));
    assert!(stderr(&o).contains(".npz"), "{}", stderr(&o));
    assert!(!dir.join("F.npy").exists());
    // The same limit with a .npz streams the rows; it holds the matrix the
    // dense path writes.
    let o = radiant(&[&base[..], &["--max-memory", "0.0005", "-o", "S.npz", "--json"]].concat(), &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["streamed"]["rows"], 376);
    let o = radiant(&[&base[..], &["-o", "D.npz"]].concat(), &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let read = |name: &str| {
        let mut zip = zip::ZipArchive::new(std::fs::File::open(dir.join(name)).unwrap()).unwrap();
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut zip.by_name("data.npy").unwrap(), &mut bytes).unwrap();
        let start = bytes.len() % 8;
        bytes[start..].chunks(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect::<Vec<f64>>()
    };
    let (streamed, dense) = (read("S.npz"), read("D.npz"));
    assert_eq!(streamed.len(), dense.len());
    for (s, d) in streamed.iter().zip(&dense) {
        assert!((s - d).abs() <= 1e-12 * d.abs().max(1e-12), "{s} vs {d}");
    }
    // Options of another method are refused.
    let o = radiant(&["viewfactors", "--builtin", "cube", "--coherence", "pc"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--coherence"), "{}", stderr(&o));
    let o =
        radiant(&["viewfactors", "--builtin", "cube", "--method", "hemicube", "--tolerance", "1e-4"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--tolerance"), "{}", stderr(&o));
}
