//! `radiant radiosity --shooter gpu`: a short run on the GPU hemi-cube
//! shooter, reported as such. Device handling is radiant-gpu's test
//! convention (RADIANT_SKIP_GPU_TESTS=1 skips; no adapter fails).

#[path = "../../radiant-gpu/tests/common/mod.rs"]
mod gpu_common;

use std::process::Command;

#[test]
fn radiosity_runs_with_the_gpu_shooter() {
    if gpu_common::context().is_none() {
        return;
    }
    let out = Command::new(env!("CARGO_BIN_EXE_radiant"))
        .args(["radiosity", "--builtin", "cornell-box", "--shooter", "gpu", "--max-shots", "20", "-r", "32"])
        .args(["--json", "--quiet"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["shots"], 20);
    assert_eq!(summary["stop_reason"], "ShotBudget");
    assert_eq!(summary["shooter"], "gpu");
    assert_eq!(summary["options"], "gpu hemicube R=32, batched, elements 1x1");
    // 20 shots of an open box: power absorbed, some still unshot, the rest
    // left through the open front; none created.
    let energy = &summary["energy"];
    let (emitted, absorbed, unshot) = (
        energy["emitted"].as_f64().unwrap(),
        energy["absorbed_by_reflectors"].as_f64().unwrap(),
        energy["unshot"].as_f64().unwrap(),
    );
    assert!(emitted > 0.0 && absorbed > 0.0 && unshot > 0.0);
    assert!(absorbed + unshot < emitted, "{absorbed} + {unshot} >= {emitted}");
}

#[test]
fn the_gpu_shooter_refuses_adaptive_subdivision() {
    let out = Command::new(env!("CARGO_BIN_EXE_radiant"))
        .args(["radiosity", "--builtin", "cornell-box", "--shooter", "gpu", "--adaptive", "0.3"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--adaptive"));
}
