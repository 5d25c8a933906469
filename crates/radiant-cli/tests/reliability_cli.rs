//! Issue 13's hostile inputs, one regression test per row of its table
//! (named `regression_rowNN_...`; docs/RELIABILITY.md lists them all):
//! each runs the real `radiant` binary and holds it to one clear message,
//! the exit code of the README's table and no half-written output.
//! Rows tested in the library: 8 (stale temporary files, `io::atomic`),
//! 11 (EXR tile order, `io::image`), 20 (non-finite checkpoints,
//! `radiosity::checkpoint`, `render::checkpoint`).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("radiant-reliability-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn radiant(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_radiant")).current_dir(dir).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `args` and checks the exit code and that stderr holds `message`
/// and no panic; returns stderr.
fn fails(dir: &Path, args: &[&str], code: i32, message: &str) -> String {
    let out = radiant(dir, args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
    assert!(err.contains(message), "{args:?}: expected {message:?} in: {err}");
    assert!(!err.contains("panicked") && !err.contains("RUST_BACKTRACE"), "{args:?}: {err}");
    assert!(err.lines().count() <= 3, "{args:?}: one clear message, not {err}");
    err
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

/// Copies the unit-cube heat fixture (box.obj, box.toml) into `dir`.
fn heat_box(dir: &Path) {
    for f in ["box.obj", "box.toml"] {
        std::fs::copy(fixture(f), dir.join(f)).unwrap();
    }
}

/// A glTF file with one triangle whose buffer is `buffer_uri` and whose
/// POSITION is accessor `position` of type `kind`.
fn gltf(position: usize, kind: &str, buffer_uri: &str) -> String {
    let (count, bytes) = if kind == "VEC3" { (3, 36) } else { (3, 192) };
    serde_json::json!({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": position}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": count, "type": kind,
                       "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]}],
        "bufferViews": [{"buffer": 0, "byteLength": bytes}],
        "buffers": [{"byteLength": bytes, "uri": buffer_uri}]
    })
    .to_string()
}

/// A binary file of `n` f32 triangle coordinates (one triangle, padded).
fn triangle_bin(path: &Path, bytes: usize) {
    let mut data: Vec<u8> =
        [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0].iter().flat_map(|x| x.to_le_bytes()).collect();
    data.resize(bytes, 0);
    std::fs::write(path, data).unwrap();
}

const TINY: &[&str] = &["--width", "8", "--height", "8", "--spp", "1", "--quiet"];

fn with<'a>(head: &[&'a str], tail: &[&'a str]) -> Vec<&'a str> {
    head.iter().chain(tail).copied().collect()
}

/// A radiant TOML scene: one lit rectangle, camera `width` x `height`,
/// with `extra` appended.
fn toml_scene(width: &str, height: &str, extra: &str) -> String {
    format!(
        "[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\nfov = 40\nwidth = {width}\nheight = {height}\n\
         [materials.w]\ntype = \"diffuse\"\nreflectance = [0.5, 0.5, 0.5]\n\
         [[shape]]\ntype = \"rectangle\"\ncorner = [-1, -1, 0]\nedge1 = [2, 0, 0]\nedge2 = [0, 2, 0]\nmaterial = \"w\"\n\
         [[emitter]]\ntype = \"point\"\nposition = [0, 0, 3]\nintensity = [1, 1, 1]\n{extra}"
    )
}

#[test]
fn regression_row01_huge_image_refused() {
    let dir = scratch("row01");
    let huge = ["render", "--spp", "1", "--width", "1000000000", "--height", "1000000000", "-q"];
    fails(&dir, &huge, 2, "1000000000 x 1000000000");
    std::fs::write(dir.join("big.toml"), toml_scene("1000000000", "1000000000", "")).unwrap();
    fails(&dir, &["render", "big.toml", "--spp", "1", "-q"], 2, "big.toml:");
    let xml = "<scene version=\"3.0.0\">\n<sensor type=\"perspective\"><float name=\"fov\" value=\"40\"/>\
               <film type=\"hdrfilm\"><integer name=\"width\" value=\"1000000000\"/>\
               <integer name=\"height\" value=\"1000000000\"/></film></sensor>\n</scene>";
    std::fs::write(dir.join("big.xml"), xml).unwrap();
    fails(&dir, &["render", "big.xml", "--spp", "1", "-q"], 2, "big.xml:");
    assert!(!dir.join("radiant.exr").exists() && !dir.join("radiant.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The gltf crate's own validation indexed the accessors of POSITION
/// without a bounds check and panicked.
#[test]
fn regression_row02_gltf_accessor_out_of_range() {
    let dir = scratch("row02");
    triangle_bin(&dir.join("m.bin"), 36);
    std::fs::write(dir.join("pos7.gltf"), gltf(7, "VEC3", "m.bin")).unwrap();
    let message =
        "pos7.gltf: mesh 0 primitive 0: POSITION refers to accessor 7, but the file has 1 accessors";
    fails(&dir, &with(&["render", "pos7.gltf"], TINY), 2, message);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Each of these aborted with "memory allocation of ... failed"; the
/// sizes are now estimated first (here against a 1 GiB budget, so the
/// test does not depend on the machine) and refused with exit code 2.
#[test]
fn regression_row03_sizes_estimated_before_allocating() {
    let dir = scratch("row03");
    let cases: &[&[&str]] = &[
        &["render", "--width", "30000", "--height", "30000", "--spp", "1", "-q"],
        &["viewfactors", "--builtin", "cube", "--max-area", "1e-12", "-q"],
        &["radiosity", "--builtin", "cornell-box", "--patch-area", "1e-9", "-q"],
        &["render", "--integrator", "radiosity", "--patch-size", "1e-7", "-q"],
        &["radiosity", "--builtin", "cornell-box", "--subdivide", "1000", "--elements", "1000", "-q"],
    ];
    for args in cases {
        let out = Command::new(env!("CARGO_BIN_EXE_radiant"))
            .current_dir(&dir)
            .env("RADIANT_MEMORY_LIMIT", "1G")
            .args(*args)
            .output()
            .unwrap();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("more than"), "{args:?}: {err}");
    }
    // Without the override the budget is the machine's memory: 30000 x
    // 30000 needs about 100 GiB, which is refused on any ordinary machine
    // and at worst rendered, never an abort.
    std::fs::remove_dir_all(&dir).unwrap();
}

fn dev_full() -> Stdio {
    Stdio::from(std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap())
}

#[test]
fn regression_row04_full_stdout_or_stderr_is_no_panic() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let dir = scratch("row04");
    let args = ["viewfactors", "--builtin", "cube", "-q", "--json"];
    let run = |stdout: Stdio, stderr: Stdio| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_radiant"));
        c.current_dir(&dir).args(args).stdout(stdout).stderr(stderr).status().unwrap().code()
    };
    let out = Command::new(env!("CARGO_BIN_EXE_radiant"))
        .current_dir(&dir)
        .args(args)
        .stdout(dev_full())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("cannot write to standard output") && !stderr(&out).contains("panicked"));
    assert_eq!(run(Stdio::null(), dev_full()), Some(0), "a full stderr loses the messages only");
    let noisy = Command::new(env!("CARGO_BIN_EXE_radiant"))
        .current_dir(&dir)
        .args(["viewfactors", "--builtin", "nope"])
        .stderr(dev_full())
        .status()
        .unwrap();
    assert_eq!(noisy.code(), Some(2), "an error with nowhere to report it still exits 2");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Waits at most `limit` for `child`; kills it and fails if it is still
/// running. Returns its exit code and how long it took.
fn wait_within(child: &mut Child, limit: Duration) -> (Option<i32>, Duration) {
    let start = Instant::now();
    while start.elapsed() < limit {
        if let Some(status) = child.try_wait().unwrap() {
            return (status.code(), start.elapsed());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    panic!("still running after {limit:?}");
}

#[test]
fn regression_row05_fifo_mesh_refused_without_blocking() {
    let dir = scratch("row05");
    let made = Command::new("mkfifo").arg(dir.join("mesh.obj")).status();
    if !made.is_ok_and(|s| s.success()) {
        return; // no mkfifo on this system
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_radiant"))
        .current_dir(&dir)
        .args(["viewfactors", "mesh.obj", "-q"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (code, _) = wait_within(&mut child, Duration::from_secs(20));
    let err = std::io::read_to_string(child.stderr.take().unwrap()).unwrap();
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("mesh.obj") && err.contains("FIFO"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn regression_row06_devices_are_not_read() {
    if !Path::new("/dev/zero").exists() {
        return;
    }
    let dir = scratch("row06");
    std::fs::write(
        dir.join("zero.toml"),
        toml_scene("8", "8", "[[shape]]\ntype = \"obj\"\nfile = \"/dev/zero\"\nmaterial = \"w\"\n"),
    )
    .unwrap();
    std::fs::write(dir.join("zero.gltf"), gltf(0, "VEC3", "/dev/zero")).unwrap();
    let only_regular = "only regular files are read";
    fails(&dir, &["viewfactors", "/dev/zero", "-q"], 2, only_regular);
    fails(&dir, &with(&["render", "zero.toml"], TINY), 2, only_regular);
    fails(&dir, &with(&["render", "zero.gltf"], TINY), 2, only_regular);
    fails(&dir, &with(&["render", "--resume", "/dev/zero"], TINY), 2, only_regular);
    fails(&dir, &["radiosity", "--builtin", "cornell-box", "--resume", "/dev/zero", "-q"], 2, only_regular);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Sends SIGINT to `child` and returns how long it took to exit and its
/// code.
fn interrupt(child: &mut Child) -> (Option<i32>, Duration) {
    let killed = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    wait_within(child, Duration::from_secs(60))
}

/// The exact engine's rows here take about a second each and the first
/// stop check came after a block of 16 of them: 10.8 s (up to 19 s on a
/// loaded machine) from Ctrl-C to exit. The check is now before every
/// row, and a computation that does not see the stop within its grace is
/// ended. The bound is loose (about 10x the 0.5 s goal) so a loaded
/// machine does not fail it; the time is printed.
#[test]
fn regression_row07_ctrl_c_is_prompt() {
    let dir = scratch("row07");
    let args = ["viewfactors", "--builtin", "geometry2", "--subdivide", "4", "--threads", "1", "-q"];
    let mut child = Command::new(env!("CARGO_BIN_EXE_radiant"))
        .current_dir(&dir)
        .args(args)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_secs(1));
    let (code, took) = interrupt(&mut child);
    eprintln!("viewfactors stopped {took:?} after Ctrl-C");
    assert_eq!(code, Some(130));
    assert!(took < Duration::from_secs(5), "{took:?} from Ctrl-C to exit");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Waits until `path` exists (at most 60 s).
fn wait_for(path: &Path) {
    let start = Instant::now();
    while !path.exists() {
        assert!(start.elapsed() < Duration::from_secs(60), "{} never appeared", path.display());
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A checkpoint that cannot be written (its directory is gone: the same
/// error path as a full disk) stopped the render with no image; now the
/// run warns and goes on, and writes its image (render and radiosity).
#[test]
fn regression_row09_checkpoint_failure_keeps_the_run() {
    let dir = scratch("row09");
    let runs: [&[&str]; 2] = [
        &["render", "--width", "16", "--height", "16", "--time", "3", "--output", "out.exr"],
        &[
            "radiosity",
            "--builtin",
            "cornell-box",
            "--subdivide",
            "6",
            "--stop",
            "0",
            "--time",
            "3",
            "-o",
            "out.png",
        ],
    ];
    for args in runs {
        std::fs::create_dir_all(dir.join("ck")).unwrap();
        let mut args = args.to_vec();
        args.extend(["--checkpoint", "ck/run.ckpt", "--checkpoint-every", "0.05", "--quiet"]);
        let child = Command::new(env!("CARGO_BIN_EXE_radiant"))
            .current_dir(&dir)
            .args(&args)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        wait_for(&dir.join("ck/run.ckpt"));
        // Moved away in one step (a removal can race the writer's next
        // temporary file), so every later checkpoint write fails.
        std::fs::rename(dir.join("ck"), dir.join("ck.gone")).unwrap();
        std::fs::remove_dir_all(dir.join("ck.gone")).ok();
        let out = child.wait_with_output().unwrap();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
        assert!(err.contains("warning") && err.contains("the run goes on"), "{args:?}: {err}");
        let image = dir.join(args[args.iter().position(|a| *a == "--output" || *a == "-o").unwrap() + 1]);
        assert!(image.is_file(), "{args:?}: no image");
        std::fs::remove_file(image).unwrap();
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Heat shooting took one shooter per thread at a time, so 1 and 2
/// threads shot in different orders (results 1.5e-11 apart); the block is
/// now fixed and the CSVs are identical.
#[test]
fn regression_row10_heat_shooting_same_bytes_on_any_thread_count() {
    let dir = scratch("row10");
    heat_box(&dir);
    let run = |threads: &str, out: &str| {
        let args = ["heat", "box.toml", "--method", "shooting", "--ff-method", "exact", "--subdivide", "3"];
        let out = radiant(&dir, &with(&args, &["--threads", threads, "-q", "-o", out]));
        assert!(out.status.success(), "{}", stderr(&out));
    };
    run("1", "one.csv");
    run("2", "two.csv");
    let read = |f: &str| std::fs::read(dir.join(f)).unwrap();
    assert_eq!(read("one.csv"), read("two.csv"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `radiosity -o x.exr` four times gave three different files (the tiles
/// in the order threads finished them).
#[test]
fn regression_row11_radiosity_exr_same_bytes_every_run() {
    let dir = scratch("row11");
    let run = |k: usize| {
        let name = format!("x{k}.exr");
        let args = ["radiosity", "--builtin", "cornell-box", "--width", "200", "--height", "200", "-q", "-o"];
        let out = radiant(&dir, &with(&args, &[name.as_str()]));
        assert!(out.status.success(), "{}", stderr(&out));
        std::fs::read(dir.join(name)).unwrap()
    };
    let first = run(0);
    for k in 1..4 {
        assert!(run(k) == first, "run {k} wrote other bytes");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Files a scene refers to outside `--sandbox DIR` are refused; without
/// the flag they are read (the command line's default), and a served run
/// has the sandbox on by default (the scene's directory).
#[test]
fn regression_row15_references_outside_the_sandbox_refused() {
    let dir = scratch("row15");
    std::fs::create_dir_all(dir.join("scene")).unwrap();
    triangle_bin(&dir.join("secret.bin"), 36);
    let secret = dir.join("secret.bin").display().to_string();
    std::fs::write(dir.join("scene/up.gltf"), gltf(0, "VEC3", "../secret.bin")).unwrap();
    std::fs::write(dir.join("scene/abs.gltf"), gltf(0, "VEC3", &format!("file://{secret}"))).unwrap();
    std::fs::write(dir.join("secret.mtl"), "newmtl m\nKd 0.5 0.5 0.5\n").unwrap();
    let obj = "mtllib ../secret.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n";
    std::fs::write(dir.join("scene/up.obj"), obj).unwrap();
    for scene in ["scene/up.gltf", "scene/abs.gltf", "scene/up.obj"] {
        fails(&dir, &with(&["render", scene, "--sandbox", "scene"], TINY), 2, "outside the sandbox");
        let open = radiant(&dir, &with(&["render", scene], TINY));
        assert!(open.status.success(), "{scene} without --sandbox: {}", stderr(&open));
    }
    let served = ["render", "scene/up.gltf", "--serve", "127.0.0.1:0", "--spp", "1", "-q"];
    fails(&dir, &served, 2, "outside the sandbox");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn regression_row16_heat_extremes_refused() {
    let dir = scratch("row16");
    heat_box(&dir);
    let text = std::fs::read_to_string(dir.join("box.toml")).unwrap();
    std::fs::write(dir.join("hot.toml"), text.replace("temperature = 1000.0", "temperature = 1e100"))
        .unwrap();
    fails(&dir, &["heat", "hot.toml", "-q", "-o", "hot.csv"], 2, "hot.toml:9: temperature 1e100 K");
    let fluxes = "mesh = \"box.obj\"\n[defaults]\nemissivity = 0.5\nheat_flux = 0.0\n\
                  [[surface]]\nname = \"hot\"\nheat_flux = 1000.0\n[[surface]]\nname = \"cold\"\nheat_flux = -1000.0\n";
    std::fs::write(dir.join("flux.toml"), fluxes).unwrap();
    fails(&dir, &["heat", "flux.toml", "-q", "-o", "flux.csv"], 2, "undetermined");
    assert!(!dir.join("hot.csv").exists() && !dir.join("flux.csv").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn regression_row17_wrong_types_refused() {
    let dir = scratch("row17");
    triangle_bin(&dir.join("m.bin"), 192);
    std::fs::write(dir.join("mat4.gltf"), gltf(0, "MAT4", "m.bin")).unwrap();
    fails(&dir, &with(&["render", "mat4.gltf"], TINY), 2, "POSITION accessor 0 is Mat4");
    std::fs::write(dir.join("banana.xml"), "<scene version=\"banana\">\n</scene>").unwrap();
    fails(&dir, &with(&["render", "banana.xml"], TINY), 2, "banana.xml:1: version \"banana\"");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Output paths are checked before the work, and every unwritable output
/// exits with code 2 (it was 1 for render, heat and radiosity).
#[test]
fn regression_row18_unwritable_outputs_exit_2_before_the_work() {
    let dir = scratch("row18");
    heat_box(&dir);
    let cases: &[&[&str]] = &[
        &["viewfactors", "--builtin", "cube", "-o", "no/such.csv"],
        &["render", "--width", "8", "--height", "8", "--spp", "1", "-o", "no/such.png"],
        &["render", "--width", "8", "--height", "8", "--spp", "1", "--checkpoint", "no/such.ckpt"],
        &["heat", "box.toml", "-o", "no/such.vtu"],
        &["radiosity", "--builtin", "cornell-box", "-o", "a.png", "--log", "no/such.csv"],
        &["radiosity", "--builtin", "cornell-box", "-o", "a.png", "--checkpoint", "no/such.ckpt"],
    ];
    for args in cases {
        let start = Instant::now();
        let err = fails(&dir, &with(args, &["-q"]), 2, "no/such");
        // Refused before solving: no summary, and no other output written.
        assert!(!err.contains("wrote") && !dir.join("a.png").exists(), "{args:?}: {err}");
        eprintln!("{args:?}: refused in {:?}", start.elapsed());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn regression_row19_messages_are_short_and_name_the_value() {
    let dir = scratch("row19");
    let long = format!("v 0 0 0\nv {}\n", "x".repeat(10_000_000));
    std::fs::write(dir.join("long.obj"), long).unwrap();
    let err = fails(&dir, &["viewfactors", "long.obj", "-q"], 2, "long.obj:2: malformed vertex");
    assert!(err.len() < 400, "the 10 MB line was echoed: {} bytes", err.len());
    heat_box(&dir);
    let text = std::fs::read_to_string(dir.join("box.toml")).unwrap();
    std::fs::write(dir.join("high.toml"), text.replace("emissivity = 0.8", "emissivity = \"high\"")).unwrap();
    let err = fails(&dir, &["heat", "high.toml", "-q"], 2, "high.toml:8:");
    assert!(err.contains("a number in (0, 1]") && !err.contains("untagged"), "{err}");
    let scene = toml_scene("8", "8", "").replace("corner = [-1, -1, 0]", "corner = [inf, -1, 0]");
    std::fs::write(dir.join("inf.toml"), scene).unwrap();
    fails(&dir, &with(&["render", "inf.toml"], TINY), 2, "inf.toml:12: shape.corner = inf");
    fails(&dir, &["render", "--time", "-1", "-q"], 2, "--time -1: give a positive number");
    fails(&dir, &["radiosity", "--builtin", "cornell-box", "--stop", "-0.5", "-q"], 2, "--stop -0.5");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Identical inputs give identical bytes whatever the thread count, in
/// every output format of every command (the convergence log, which
/// records seconds, is the one exception).
#[test]
fn every_output_format_same_bytes_on_1_and_2_threads() {
    let dir = scratch("formats");
    heat_box(&dir);
    let runs: &[(&[&str], &[&str])] = &[
        (
            &[
                "viewfactors",
                "--builtin",
                "geometry1",
                "--method",
                "hemicube",
                "-r",
                "30",
                "-o",
                "F.csv",
                "--plot",
                "F.png",
            ],
            &["F.csv", "F.png"],
        ),
        (
            &["viewfactors", "--builtin", "geometry1", "--method", "hemicube", "-r", "30", "-o", "F.npy"],
            &["F.npy", "F.names.txt"],
        ),
        (
            &["viewfactors", "--builtin", "geometry1", "--method", "hemicube", "-r", "30", "-o", "F.txt"],
            &["F.txt"],
        ),
        (
            &["viewfactors", "--builtin", "geometry1", "--method", "hemicube", "-r", "30", "-o", "F.npz"],
            &["F.npz"],
        ),
        (&["heat", "box.toml", "--subdivide", "3", "-o", "T.vtu", "--image", "T.png"], &["T.vtu", "T.png"]),
        (&["heat", "box.toml", "--subdivide", "3", "-o", "T.csv"], &["T.csv"]),
        (
            &[
                "radiosity",
                "--builtin",
                "cornell-box",
                "--subdivide",
                "2",
                "-o",
                "r.vtu",
                "-o",
                "r.ply",
                "-o",
                "r.exr",
                "-o",
                "r.png",
            ],
            &["r.vtu", "r.ply", "r.exr", "r.png"],
        ),
        (
            &["render", "--width", "40", "--height", "30", "--spp", "4", "-o", "i", "--stddev", "sd.exr"],
            &["i.exr", "i.png", "sd.exr"],
        ),
        (
            &[
                "render",
                "--integrator",
                "radiosity",
                "--width",
                "40",
                "--height",
                "30",
                "--spp",
                "2",
                "-o",
                "ri.exr",
            ],
            &["ri.exr"],
        ),
    ];
    for (args, files) in runs {
        let mut bytes = Vec::new();
        for threads in ["1", "2"] {
            let out = radiant(&dir, &with(args, &["--threads", threads, "-q"]));
            assert!(out.status.success(), "{args:?}: {}", stderr(&out));
            bytes.push(files.iter().map(|f| std::fs::read(dir.join(f)).unwrap()).collect::<Vec<_>>());
        }
        for (k, f) in files.iter().enumerate() {
            assert!(bytes[0][k] == bytes[1][k], "{f} of {args:?} differs between 1 and 2 threads");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
