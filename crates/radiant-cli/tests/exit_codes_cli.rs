//! Every command held to the README's exit-code table: 0 done, 2 bad input
//! or an output that cannot be written (before any work), 130 interrupted,
//! and never a panic (101) or an abort (134). Code 1 (an internal failure)
//! has no input that provokes it.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("radiant-exit-codes-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for f in ["box.obj", "box.toml"] {
        let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(f);
        std::fs::copy(fixture, dir.join(f)).unwrap();
    }
    dir
}

/// The exit code of `radiant ARGS` and its stderr.
fn code(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_radiant")).current_dir(dir).args(args).output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// The exit code of `radiant ARGS` given Ctrl-C after `after`.
fn interrupted(dir: &Path, args: &[&str], after: Duration) -> Option<i32> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_radiant"))
        .current_dir(dir)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(after);
    assert!(child.try_wait().unwrap().is_none(), "{args:?} ended before the interrupt");
    let sent = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(sent.success());
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status.code();
        }
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("{args:?} did not stop");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// (arguments, expected code) for every command.
const CASES: &[(&[&str], i32)] = &[
    (&["viewfactors", "--builtin", "cube", "-q", "-o", "F.csv"], 0),
    (&["viewfactors", "--builtin", "nope", "-q"], 2),
    (&["viewfactors", "missing.obj", "-q"], 2),
    (&["viewfactors", "--builtin", "cube", "--subdivide", "0", "-q"], 2),
    (&["viewfactors", "--builtin", "cube", "-q", "-o", "no/dir/F.csv"], 2),
    (&["viewfactors", "--builtin", "cube", "-q", "--plot", "no/dir/F.png"], 2),
    (&["heat", "box.toml", "-q", "-o", "T.csv"], 0),
    (&["heat", "missing.toml", "-q"], 2),
    (&["heat", "box.toml", "--tolerance", "-1", "-q"], 2),
    (&["heat", "box.toml", "-q", "-o", "no/dir/T.csv"], 2),
    (&["heat", "box.toml", "-q", "--image", "no/dir/T.png"], 2),
    (&["radiosity", "--builtin", "cornell-box", "-q", "-o", "b.png"], 0),
    (&["radiosity", "--builtin", "nope", "-q"], 2),
    (&["radiosity", "--builtin", "cornell-box", "--stop", "2", "-q"], 2),
    (&["radiosity", "--builtin", "cornell-box", "-q", "-o", "no/dir/b.vtu"], 2),
    (&["render", "--width", "8", "--height", "8", "--spp", "1", "-q", "-o", "r"], 0),
    (&["render", "missing.toml", "-q"], 2),
    (&["render", "--spp", "0", "-q"], 2),
    (&["render", "--width", "8", "--height", "8", "--spp", "1", "-q", "-o", "no/dir/r.png"], 2),
    (&["render", "--write-scene", "no/dir/s.toml", "-q"], 2),
    (
        &[
            "animate",
            "--builtin",
            "cornell-slide",
            "-q",
            "--frames",
            "0..1",
            "--width",
            "16",
            "--height",
            "16",
            "-r",
            "16",
            "--subdivide",
            "1",
            "--elements",
            "1",
            "-o",
            "f%d.png",
        ],
        0,
    ),
    (&["animate", "--builtin", "nope", "-q", "-o", "f%d.png"], 2),
    (&["animate", "--builtin", "cornell-slide", "--stop", "2", "-q", "-o", "f%d.png"], 2),
    (&["animate", "--builtin", "cornell-slide", "-q", "-o", "no/dir/f%d.png"], 2),
    (&["bench", "accuracy", "--reference", "no/dir", "-q"], 2),
    (&["bench", "nope"], 2),
    (&["nope"], 2),
];

#[test]
fn every_command_follows_the_exit_code_table() {
    let dir = scratch("table");
    for (args, expected) in CASES {
        let (got, err) = code(&dir, args);
        assert_eq!(got, Some(*expected), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        if *expected == 2 {
            assert!(!dir.join("no").exists(), "{args:?} made a directory");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Ctrl-C during the long part of each command: 130.
#[test]
fn every_long_command_exits_130_on_ctrl_c() {
    let dir = scratch("ctrl-c");
    let long: &[&[&str]] = &[
        &["viewfactors", "--builtin", "geometry2", "--subdivide", "4", "-q"],
        &["heat", "box.toml", "--subdivide", "40", "--method", "gauss-seidel", "--ff-method", "exact", "-q"],
        &["radiosity", "--builtin", "cornell-box", "--subdivide", "8", "--stop", "0", "-q"],
        &["render", "--spp", "100000", "-q", "-o", "r"],
        &["animate", "--builtin", "cornell-slide", "--subdivide", "8", "--stop", "0", "-q", "-o", "f%d.png"],
    ];
    for args in long {
        assert_eq!(interrupted(&dir, args, Duration::from_millis(1500)), Some(130), "{args:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
