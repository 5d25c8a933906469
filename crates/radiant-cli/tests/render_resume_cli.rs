//! `radiant render --checkpoint/--resume`: a render resumed from a
//! checkpoint writes the image of an uninterrupted render, Ctrl-C leaves
//! an image and a checkpoint and says how to resume, and damaged or
//! foreign checkpoints exit with code 2 leaving nothing behind.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("radiant-render-resume-{name}-{}", std::process::id()));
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

const SMALL: &[&str] = &["render", "--width", "24", "--height", "19", "--quiet"];

fn with(extra: &[&str]) -> Vec<String> {
    SMALL.iter().chain(extra).map(|s| s.to_string()).collect()
}

fn run(dir: &Path, extra: &[&str]) -> Output {
    let args = with(extra);
    let out = radiant(dir, &args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(out.status.success(), "{extra:?}: {}", stderr(&out));
    out
}

/// 7 spp are the first three waves (1 + 2 + 4), so going on to 16 adds the
/// waves an uninterrupted 16-spp render has next (8, then 1): the EXR is
/// byte-identical, here on another thread count.
#[test]
fn resumed_render_writes_the_uninterrupted_image() {
    let dir = scratch("same");
    run(&dir, &["--spp", "16", "--threads", "2", "--output", "whole.exr"]);
    run(&dir, &["--spp", "7", "--threads", "2", "--checkpoint", "a.ckpt", "--output", "part.exr"]);
    run(&dir, &["--spp", "16", "--threads", "1", "--resume", "a.ckpt", "--output", "resumed.exr"]);
    let read = |name: &str| std::fs::read(dir.join(name)).unwrap();
    assert_eq!(read("resumed.exr"), read("whole.exr"));
    assert_ne!(read("part.exr"), read("whole.exr"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Ctrl-C stops within a report interval, writes the image and
/// render.ckpt, exits 130 and names the resume flag; resuming with a
/// budget already met finishes the interrupted wave's bookkeeping and
/// takes no new samples.
#[test]
fn ctrl_c_writes_image_and_checkpoint_and_says_how_to_resume() {
    let dir = scratch("ctrlc");
    let args = with(&["--spp", "100000", "--json"]);
    let child = Command::new(env!("CARGO_BIN_EXE_radiant"))
        .args(&args)
        .current_dir(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("resume with the same command plus --resume render.ckpt"),
        "{}",
        stderr(&out)
    );
    assert!(dir.join("render.ckpt").is_file() && dir.join("radiant.exr").is_file());
    let summary = |o: &Output| serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap();
    let samples = summary(&out)["samples"].as_u64().unwrap();
    let resumed = run(&dir, &["--spp", "1", "--json", "--resume", "render.ckpt"]);
    assert_eq!(summary(&resumed)["samples"].as_u64(), Some(samples));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn damaged_or_foreign_checkpoints_exit_2_and_write_nothing() {
    let dir = scratch("bad");
    run(&dir, &["--spp", "2", "--checkpoint", "a.ckpt", "--output", "a.exr"]);
    let bytes = std::fs::read(dir.join("a.ckpt")).unwrap();
    std::fs::write(dir.join("cut.ckpt"), &bytes[..bytes.len() / 2]).unwrap();
    std::fs::write(dir.join("junk.ckpt"), b"not a checkpoint").unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--resume", "cut.ckpt"], "cut.ckpt: the checkpoint is truncated or corrupt"),
        (&["--resume", "junk.ckpt"], "junk.ckpt: not a radiant render checkpoint"),
        (&["--resume", "none.ckpt"], "none.ckpt: cannot read"),
        (
            &["--resume", "a.ckpt", "--seed", "9"],
            "a.ckpt: the checkpoint was made with different render options",
        ),
        (&["--resume", "a.ckpt", "--max-depth", "3"], "different render options"),
        (&["--resume", "a.ckpt", "--fov", "41"], "a.ckpt: the checkpoint belongs to a different scene"),
        (&["--resume", "a.ckpt", "--accuracy", "0.1"], "different render options"),
        (&["--resume", "a.ckpt", "--integrator", "radiosity"], "different render options"),
        (&["--checkpoint", "a.ckpt", "--checkpoint-every", "0"], "--checkpoint-every 0"),
    ];
    for (extra, message) in cases {
        let mut args = with(extra);
        args.extend(["--output".into(), "out.exr".into()]);
        let out = radiant(&dir, &args.iter().map(String::as_str).collect::<Vec<_>>());
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(message) && !err.contains("panicked"), "{extra:?}: {err}");
        assert!(!dir.join("out.exr").exists(), "{extra:?} wrote an image");
    }
    assert_eq!(std::fs::read(dir.join("a.ckpt")).unwrap(), bytes, "refusals leave the checkpoint alone");
    std::fs::remove_dir_all(&dir).unwrap();
}
