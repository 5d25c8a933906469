//! Loading time against file size (ignored by default: it writes files of
//! up to 1M triangles and prints times, it asserts no timing):
//!
//!     cargo test --release -p radiant --test mesh_speed -- --ignored --nocapture
//!
//! For each size the same grid of triangles is written as binary PLY,
//! ASCII PLY, OBJ, and a TOML scene with that OBJ as an `obj` shape; the
//! best of three loads is printed, so linear loading shows as a constant
//! time per triangle. The loads are checked to give every triangle.

use radiant::scene::{self, LoadOptions, SurfaceMode};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A `(k + 1) x (k + 1)` vertex grid in the plane z = 0: `2 k^2` triangles.
fn grid(k: usize) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let vertices = (0..=k).flat_map(|j| (0..=k).map(move |i| [i as f32, j as f32, 0.0])).collect();
    let at = |i: usize, j: usize| (j * (k + 1) + i) as u32;
    let mut triangles = Vec::with_capacity(2 * k * k);
    for j in 0..k {
        for i in 0..k {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    (vertices, triangles)
}

fn write_files(dir: &Path, k: usize) -> Vec<(String, PathBuf)> {
    let (v, t) = grid(k);
    let header = |format: &str| {
        format!(
            "ply\nformat {format} 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
            v.len(),
            t.len()
        )
    };
    let mut binary = header("binary_little_endian").into_bytes();
    v.iter().flatten().for_each(|x| binary.extend(x.to_le_bytes()));
    for tri in &t {
        binary.push(3);
        tri.iter().for_each(|i| binary.extend((*i as i32).to_le_bytes()));
    }
    let (mut ascii, mut obj) = (header("ascii"), String::new());
    for p in &v {
        let _ = writeln!(ascii, "{} {} {}", p[0], p[1], p[2]);
        let _ = writeln!(obj, "v {} {} {}", p[0], p[1], p[2]);
    }
    for [a, b, c] in &t {
        let _ = writeln!(ascii, "3 {a} {b} {c}");
        let _ = writeln!(obj, "f {} {} {}", a + 1, b + 1, c + 1);
    }
    let toml = "[camera]\neye = [0, 0, 10]\ntarget = [0, 0, 0]\nfov = 40\nwidth = 8\nheight = 8\n\n[materials.w]\ntype = \"diffuse\"\nreflectance = [0.5, 0.5, 0.5]\n\n[[shape]]\ntype = \"obj\"\nfile = \"grid.obj\"\nmaterial = \"w\"\n";
    let files = [
        ("binary PLY", "grid.ply", binary),
        ("ASCII PLY", "grid_ascii.ply", ascii.into_bytes()),
        ("OBJ", "grid.obj", obj.into_bytes()),
        ("TOML + obj", "grid.toml", toml.as_bytes().to_vec()),
    ];
    files
        .into_iter()
        .map(|(what, name, bytes)| {
            std::fs::write(dir.join(name), bytes).unwrap();
            (what.to_owned(), dir.join(name))
        })
        .collect()
}

/// CPU seconds (user + system) this process has used (Linux
/// `/proc/self/stat`, clock ticks of 10 ms): less disturbed than wall time
/// on a loaded machine, and loading runs on one thread.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let fields: Vec<&str> = stat.rsplit(')').next().unwrap_or("").split_whitespace().collect();
    let ticks = |k: usize| fields.get(k).and_then(|f| f.parse::<f64>().ok()).unwrap_or(f64::NAN);
    // After the command name: state is field 0, utime 11, stime 12.
    (ticks(11) + ticks(12)) / 100.0
}

/// The best of three (wall, CPU) seconds of `load`, which must give
/// `triangles` patches.
fn best_of_three(triangles: usize, load: impl Fn() -> usize) -> (f64, f64) {
    let (mut wall, mut cpu) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        let (start, cpu0) = (Instant::now(), cpu_seconds());
        assert_eq!(load(), triangles);
        wall = wall.min(start.elapsed().as_secs_f64());
        cpu = cpu.min(cpu_seconds() - cpu0);
    }
    (wall, cpu)
}

#[test]
#[ignore = "writes files of up to 1M triangles and prints load times"]
fn loading_is_linear_in_file_size() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("mesh_speed");
    std::fs::create_dir_all(&dir).unwrap();
    let options = LoadOptions::default();
    println!(
        "render: scene::load (one surface); view factors: scene::load_mesh --surfaces groups (one surface per ungrouped face)"
    );
    println!(
        "| triangles | format | MB | render: wall s | render: CPU s | view factors: wall s | view factors: CPU s |"
    );
    println!("|---|---|---|---|---|---|---|");
    for k in [177, 354, 708] {
        let triangles = 2 * k * k;
        for (what, path) in write_files(&dir, k) {
            let mb = std::fs::metadata(&path).unwrap().len() as f64 / 1e6;
            let (w, c) = best_of_three(triangles, || {
                scene::load(&path, &options).unwrap().scene.mesh().patches().len()
            });
            let faces = match what.as_str() {
                "TOML + obj" => "- | -".to_owned(),
                _ => {
                    let load = || {
                        scene::load_mesh(&path, SurfaceMode::Groups, &options).unwrap().mesh.patches().len()
                    };
                    let (fw, fc) = best_of_three(triangles, load);
                    format!("{fw:.2} | {fc:.2}")
                }
            };
            println!("| {triangles} | {what} | {mb:.1} | {w:.2} | {c:.2} | {faces} |");
        }
    }
}
