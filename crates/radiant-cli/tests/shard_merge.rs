//! `--shard I/N` and `radiant merge`: the merged parts are, byte for byte,
//! what one run writes (view factors in every output format, dense and
//! streamed; the heat factor cache and the results solved from it; a
//! render's images), and merge refuses parts that are not one run's N
//! shards (exit code 2, naming the file).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn radiant(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_radiant")).args(args).current_dir(dir).output().unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("radiant-shard-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn fixture(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name).to_str().unwrap().to_string()
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn with<'a>(base: &[&'a str], more: &[&'a str]) -> Vec<&'a str> {
    base.iter().chain(more).copied().collect()
}

fn bytes(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Runs shards 0..n of `base` to `stem{k}.part` (threads differ by shard,
/// so the parts must not depend on them); returns the part names.
fn shards(dir: &Path, base: &[&str], stem: &str, n: u32) -> Vec<String> {
    (0..n)
        .map(|k| {
            let (shard, part) = (format!("{k}/{n}"), format!("{stem}{k}.part"));
            let threads = if k % 2 == 0 { "1" } else { "2" };
            ok(&radiant(&with(base, &["--shard", &shard, "-o", &part, "--threads", threads, "-q"]), dir));
            part
        })
        .collect()
}

fn merge(dir: &Path, parts: &[String], out: &str) -> Output {
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(String::as_str));
    args.extend(["-o", out, "-q"]);
    radiant(&args, dir)
}

/// A reciprocal engine (exact, upper rows) and a non-reciprocal one
/// (hemi-cube, full rows), each merged into every dense format: the
/// merge adds the rows in the single run's order, so every file matches.
#[test]
fn merged_view_factors_equal_the_single_run_in_every_format() {
    let dir = scratch("vf");
    for (label, method) in
        [("exact", &["--method", "exact"][..]), ("hemicube", &["--method", "hemicube", "-r", "32"])]
    {
        let base = with(
            &["viewfactors", "--builtin", "geometry2", "--subdivide", "3", "--threshold", "1e-4"],
            method,
        );
        let parts = shards(&dir, &base, label, 3);
        for ext in ["csv", "npy", "txt", "npz"] {
            let (single, merged) = (format!("{label}_single.{ext}"), format!("{label}_merged.{ext}"));
            ok(&radiant(&with(&base, &["-o", &single, "-q"]), &dir));
            ok(&merge(&dir, &parts, &merged));
            assert!(
                bytes(&dir, &single) == bytes(&dir, &merged),
                "{label} .{ext}: merged differs from single"
            );
            if ext == "npy" || ext == "npz" {
                let names = |f: &str| bytes(&dir, &format!("{label}_{f}.names.txt"));
                assert_eq!(names("single"), names("merged"));
            }
        }
        // The parts are a real split: shard 0 alone is not the whole matrix.
        assert!(bytes(&dir, &parts[0]).len() < bytes(&dir, &parts[1]).len() * 3);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Beyond --max-memory the matrix is streamed to a sparse .npz, sharded by
/// surface rows; merged, it is the streamed single run's file, and it
/// merges to nothing but .npz.
#[test]
fn streamed_sparse_view_factors_merge_to_the_single_npz() {
    let dir = scratch("vf-stream");
    let base = ["viewfactors", "--builtin", "geometry2", "--subdivide", "4", "--surfaces", "faces"];
    let base =
        with(&base, &["--method", "hemicube", "-r", "24", "--threshold", "1e-3", "--max-memory", "1e-9"]);
    let parts = shards(&dir, &base, "s", 4);
    ok(&radiant(&with(&base, &["-o", "single.npz", "-q"]), &dir));
    ok(&merge(&dir, &parts, "merged.npz"));
    assert!(bytes(&dir, "single.npz") == bytes(&dir, "merged.npz"));
    let o = merge(&dir, &parts, "merged.csv");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains(".npz"));
    assert!(!dir.join("merged.csv").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The merged heat factor cache is the file a single `--cache` run stores,
/// and the run that then finds it writes the single run's results.
#[test]
fn merged_heat_cache_equals_the_single_runs_and_gives_its_results() {
    let dir = scratch("heat");
    let case = fixture("box.toml");
    let base = ["heat", case.as_str(), "--subdivide", "3"];
    ok(&radiant(&with(&base, &["--cache", "single", "-o", "single.csv", "-q"]), &dir));
    let parts = shards(&dir, &base, "h", 3);
    ok(&merge(&dir, &parts, "merged"));
    let files = |d: &str| {
        let mut f: Vec<PathBuf> =
            std::fs::read_dir(dir.join(d)).unwrap().map(|e| e.unwrap().path()).collect();
        f.sort();
        f
    };
    let (single, merged) = (files("single"), files("merged"));
    assert_eq!(single.len(), 1);
    assert_eq!(single[0].file_name(), merged[0].file_name());
    assert!(std::fs::read(&single[0]).unwrap() == std::fs::read(&merged[0]).unwrap());
    let o = radiant(&with(&base, &["--cache", "merged", "-o", "merged.csv"]), &dir);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stderr).contains("from the cache"));
    assert_eq!(bytes(&dir, "single.csv"), bytes(&dir, "merged.csv"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Bands rendered with the whole render's seeds and merge order: the
/// merged EXR and PNG are the single render's, for the default Gaussian
/// filter (splats cross shard boundaries) and an odd height.
#[test]
fn merged_render_equals_the_single_render() {
    let dir = scratch("render");
    let base = ["render", "--width", "24", "--height", "19", "--spp", "9", "--max-depth", "4"];
    ok(&radiant(&with(&base, &["-o", "single", "-q"]), &dir));
    let parts = shards(&dir, &base, "r", 3);
    ok(&merge(&dir, &parts, "merged"));
    for ext in ["exr", "png"] {
        let (a, b) = (bytes(&dir, &format!("single.{ext}")), bytes(&dir, &format!("merged.{ext}")));
        assert!(a == b, ".{ext}: merged differs from single");
    }
    // One part alone is not the image: its film lacks the other rows.
    ok(&radiant(&with(&base, &["--shard", "0/1", "-o", "one.part", "-q"]), &dir));
    ok(&merge(&dir, &["one.part".into()], "one.exr"));
    assert!(bytes(&dir, "one.exr") == bytes(&dir, "single.exr"));
    let o = radiant(&with(&base, &["--shard", "0/2", "--time", "1", "-o", "t.part"][..]), &dir);
    assert_eq!(o.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

fn refused(dir: &Path, parts: &[String], names: &str, what: &str) {
    let o = merge(dir, parts, "out.csv");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(names) && err.contains(what), "expected {names:?} and {what:?} in: {err}");
    assert!(!dir.join("out.csv").exists());
}

/// Parts of other inputs or options, a missing or duplicate shard, a
/// damaged file and mismatched N are each refused, naming the file.
#[test]
fn merge_refuses_parts_that_are_not_one_runs_shards() {
    let dir = scratch("refuse");
    let base = ["viewfactors", "--builtin", "geometry1", "--method", "exact"];
    let parts = shards(&dir, &base, "a", 3);
    let other = shards(&dir, &with(&base, &["--subdivide", "2"]), "b", 3);
    let two = shards(&dir, &base, "c", 2);
    refused(&dir, &[parts[0].clone(), other[1].clone(), parts[2].clone()], "b1.part", "different runs");
    refused(&dir, &parts[..2], "missing shard(s) 2", "of 3");
    refused(&dir, &[parts[0].clone(), parts[1].clone(), parts[1].clone()], "a1.part", "duplicate shard");
    refused(
        &dir,
        &[parts[0].clone(), two[1].clone(), parts[2].clone()],
        "c1.part",
        "mismatched shard counts",
    );
    let mut damaged = bytes(&dir, &parts[1]);
    let k = damaged.len() - 30;
    damaged[k] ^= 0x10;
    std::fs::write(dir.join("bad.part"), &damaged).unwrap();
    refused(&dir, &[parts[0].clone(), "bad.part".into(), parts[2].clone()], "bad.part", "checksum");
    std::fs::write(dir.join("cut.part"), &damaged[..damaged.len() / 2]).unwrap();
    refused(&dir, &[parts[0].clone(), "cut.part".into(), parts[2].clone()], "cut.part", "truncated");
    std::fs::write(dir.join("junk.part"), b"not a part").unwrap();
    refused(
        &dir,
        &[parts[0].clone(), "junk.part".into(), parts[2].clone()],
        "junk.part",
        "not a radiant shard",
    );
    ok(&merge(&dir, &parts, "out.csv"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// --shard-resume skips a shard whose part verifies, and redoes one that
/// does not (a damaged file, or one of other options).
#[test]
fn shard_resume_skips_a_verified_part_and_redoes_a_bad_one() {
    let dir = scratch("resume");
    let base = ["viewfactors", "--builtin", "geometry1", "--method", "exact", "--shard", "1/2"];
    ok(&radiant(&with(&base, &["-o", "p1.part", "-q"]), &dir));
    let good = bytes(&dir, "p1.part");
    let o = radiant(&with(&base, &["-o", "p1.part", "--shard-resume"]), &dir);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stderr).contains("skipped"), "{}", String::from_utf8_lossy(&o.stderr));
    let mut damaged = good.clone();
    let k = damaged.len() - 30;
    damaged[k] ^= 1;
    std::fs::write(dir.join("p1.part"), &damaged).unwrap();
    let o = radiant(&with(&base, &["-o", "p1.part", "--shard-resume"]), &dir);
    ok(&o);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("skipped"));
    assert!(bytes(&dir, "p1.part") == good);
    let o = radiant(&with(&base, &["-o", "p1.part", "--shard-resume", "--subdivide", "2"]), &dir);
    ok(&o);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("skipped"));
    // Bad shard specifications are refused by the parser (exit 2).
    for bad in ["2/2", "1/0", "x"] {
        let o = radiant(&["viewfactors", "--builtin", "geometry1", "--shard", bad, "-o", "p.part"], &dir);
        assert_eq!(o.status.code(), Some(2), "{bad}");
    }
    let o = radiant(&["viewfactors", "--builtin", "geometry1", "--shard", "0/2"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--output"));
    std::fs::remove_dir_all(&dir).unwrap();
}
