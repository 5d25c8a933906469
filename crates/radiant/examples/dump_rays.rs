//! Writes the ray-casting benchmark scenes and rays to a folder, times
//! radiant's BVH on them (one thread), and records its answers, so that
//! `benchmarks/embree_rays.py` can trace the same rays with Embree.
//!
//! Usage: `cargo run --release -p radiant --example dump_rays -- [DIR [SCENE,...]]`
//! (default `target/embree_rays`, all scenes). Files, all little-endian:
//! `<scene>.tris.f32` (N x 3 x 3), `<scene>.<set>.rays.f32` (M x 8: origin,
//! direction, t_min, t_max), `<scene>.<set>.<query>.i32` (closest: the hit
//! triangle or -1; any: 1 or 0), and `manifest.json` with the rates
//! (rays per second of thread CPU time, best of 3 passes) of the one-ray
//! queries (`intersect`, `occluded`) and of the stream queries
//! (`intersect_many`, `occluded_many` over the whole set), which must give
//! the same answers.

#[path = "../benches/common/mod.rs"]
mod common;

use radiant::accel::{Bvh, Hit, Ray, RayCaster};
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// Timed passes over each ray set; the best one is reported.
const PASSES: usize = 3;
/// Least wall time of one timed pass (seconds).
const PASS_SECONDS: f64 = 0.25;

fn write_f32s(path: &Path, values: impl Iterator<Item = f32>) -> std::io::Result<()> {
    let bytes: Vec<u8> = values.flat_map(f32::to_le_bytes).collect();
    std::fs::File::create(path)?.write_all(&bytes)
}

fn write_i32s(path: &Path, values: &[i32]) -> std::io::Result<()> {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::File::create(path)?.write_all(&bytes)
}

/// Seconds this thread has run on a CPU (Linux schedstat), so that time
/// spent descheduled on a shared machine does not count; wall time where
/// it is unavailable. The Python side uses `time.thread_time` likewise.
fn thread_seconds(wall: Instant) -> f64 {
    let cpu = std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<u64>().ok());
    cpu.map_or_else(|| wall.elapsed().as_secs_f64(), |ns| ns as f64 * 1e-9)
}

/// Best-of-`PASSES` rays/s of `answer` (all the rays' answers at once)
/// over `rays`, and its answers. A pass repeats the rays for at least
/// `PASS_SECONDS` of wall time, since the scheduler's CPU time only
/// advances at its ticks (~4 ms).
fn time_query(rays: &[Ray], answer: impl Fn(&[Ray]) -> Vec<i32>) -> (f64, Vec<i32>) {
    let answers = answer(rays);
    let mut best = 0.0f64;
    for _ in 0..PASSES {
        let wall = Instant::now();
        let start = thread_seconds(wall);
        let (mut checksum, mut traced) = (0i64, 0usize);
        while traced == 0 || wall.elapsed().as_secs_f64() < PASS_SECONDS {
            checksum += answer(rays).iter().map(|&a| a as i64).sum::<i64>();
            traced += rays.len();
        }
        std::hint::black_box(checksum);
        best = best.max(traced as f64 / (thread_seconds(wall) - start).max(1e-9));
    }
    (best, answers)
}

/// The closest hit's triangle, or -1.
fn triangle(hit: Option<Hit>) -> i32 {
    hit.map_or(-1, |h| h.triangle as i32)
}

/// One-ray and stream rates of both queries over `rays`, with the answers;
/// panics if the stream answers differ from the one-ray answers.
fn time_queries(bvh: &Bvh, rays: &[Ray]) -> [(&'static str, f64, f64, Vec<i32>); 2] {
    let closest = time_query(rays, |rays| rays.iter().map(|r| triangle(bvh.intersect(r))).collect());
    let any = time_query(rays, |rays| rays.iter().map(|r| bvh.occluded(r) as i32).collect());
    let closest_stream = time_query(rays, |rays| {
        let mut hits = vec![None; rays.len()];
        bvh.intersect_many(rays, &mut hits);
        hits.into_iter().map(triangle).collect()
    });
    let any_stream = time_query(rays, |rays| {
        let mut occluded = vec![false; rays.len()];
        bvh.occluded_many(rays, &mut occluded);
        occluded.into_iter().map(i32::from).collect()
    });
    assert!(
        closest.1 == closest_stream.1 && any.1 == any_stream.1,
        "stream answers differ from one-ray answers"
    );
    [("closest", closest.0, closest_stream.0, closest.1), ("any", any.0, any_stream.0, any.1)]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args().nth(1).unwrap_or_else(|| "target/embree_rays".into());
    let only = std::env::args().nth(2);
    let wanted = |name: &str| only.as_ref().is_none_or(|list| list.split(',').any(|s| s == name));
    let dir = Path::new(&dir);
    std::fs::create_dir_all(dir)?;
    let mut manifest = Vec::new();
    for scene in common::scenes().into_iter().filter(|s| wanted(s.name)) {
        write_f32s(
            &dir.join(format!("{}.tris.f32", scene.name)),
            scene.triangles.iter().flatten().flat_map(|v| v.to_array()),
        )?;
        let start = Instant::now();
        let bvh = Bvh::new(&scene.triangles);
        let build_s = start.elapsed().as_secs_f64();
        let stats = bvh.stats();
        for (set, rays) in &scene.rays {
            let flat = rays.iter().flat_map(|r| {
                let (o, d) = (r.origin, r.direction);
                [o.x, o.y, o.z, d.x, d.y, d.z, r.t_min, r.t_max]
            });
            write_f32s(&dir.join(format!("{}.{set}.rays.f32", scene.name)), flat)?;
            for (query, rate, stream_rate, answers) in time_queries(&bvh, rays) {
                write_i32s(&dir.join(format!("{}.{set}.{query}.i32", scene.name)), &answers)?;
                println!(
                    "{:8} {:8} {:8} {:>10.3} Mrays/s one ray at a time, {:>10.3} as a stream",
                    scene.name,
                    set,
                    query,
                    rate * 1e-6,
                    stream_rate * 1e-6
                );
                manifest.push(serde_json::json!({
                    "scene": scene.name, "set": set, "query": query, "rays": rays.len(),
                    "triangles": scene.triangles.len(), "radiant_rays_per_s": rate,
                    "radiant_stream_rays_per_s": stream_rate,
                    "bvh_build_s": build_s, "bvh_nodes": stats.nodes, "bvh_depth": stats.max_depth,
                }));
            }
        }
    }
    std::fs::write(dir.join("manifest.json"), serde_json::to_string_pretty(&manifest)?)?;
    Ok(())
}
