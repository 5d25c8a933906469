//! Multi-core scaling of ray casting: the BVH's stream queries over the
//! benchmark scenes and rays (`benches/common`) with 1, 2, ... rayon
//! threads, best of 3 passes of at least 0.25 s each: rays per second of
//! wall time, and rays per CPU second of the whole process (all threads,
//! from Linux's per-thread schedstat). On a machine shared with other work
//! the wall-time rate says little; the CPU-time rate per thread count
//! shows what running in parallel costs each core (contention for the
//! memory system, false sharing, the work stealing itself): equal rates
//! mean linear scaling.
//!
//! Usage: `cargo run --release -p radiant --example ray_threads -- [THREADS,...]`
//! (default `1,2`; speedup and efficiency compare the last with the first). The rays are split into chunks of 1024 that the threads
//! take in turn (rayon's work stealing); each chunk's answers go to its own
//! slice of the output, so nothing is shared on the hot path but the tree.

#[path = "../benches/common/mod.rs"]
mod common;

use radiant::accel::{Bvh, Ray, RayCaster};
use rayon::prelude::*;
use std::time::Instant;

/// Timed passes; the best one is reported.
const PASSES: usize = 3;
/// Least wall time of one timed pass (seconds).
const PASS_SECONDS: f64 = 0.25;
/// Rays per task.
const CHUNK: usize = 1024;

/// CPU seconds used so far by all threads of this process (0 where Linux's
/// `/proc/self/task/*/schedstat` is unavailable).
fn cpu_seconds() -> f64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else { return 0.0 };
    let nanoseconds: u64 = tasks
        .filter_map(|task| std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok())
        .filter_map(|stat| stat.split_whitespace().next()?.parse::<u64>().ok())
        .sum();
    nanoseconds as f64 * 1e-9
}

/// Best-of-`PASSES` rays per second of wall time and per CPU second of
/// `trace` over `rays`.
fn rates(rays: &[Ray], trace: impl Fn(&[Ray])) -> (f64, f64) {
    let (mut wall_best, mut cpu_best) = (0.0f64, 0.0f64);
    for _ in 0..PASSES {
        let (wall, cpu) = (Instant::now(), cpu_seconds());
        let mut traced = 0usize;
        while traced == 0 || wall.elapsed().as_secs_f64() < PASS_SECONDS {
            trace(rays);
            traced += rays.len();
        }
        wall_best = wall_best.max(traced as f64 / wall.elapsed().as_secs_f64());
        cpu_best = cpu_best.max(traced as f64 / (cpu_seconds() - cpu).max(1e-9));
    }
    (wall_best, cpu_best)
}

fn closest(bvh: &Bvh, rays: &[Ray]) {
    let mut hits = vec![None; rays.len()];
    rays.par_chunks(CHUNK).zip(hits.par_chunks_mut(CHUNK)).for_each(|(r, h)| bvh.intersect_many(r, h));
    std::hint::black_box(hits);
}

fn any(bvh: &Bvh, rays: &[Ray]) {
    let mut occluded = vec![false; rays.len()];
    rays.par_chunks(CHUNK).zip(occluded.par_chunks_mut(CHUNK)).for_each(|(r, o)| bvh.occluded_many(r, o));
    std::hint::black_box(occluded);
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let threads: Vec<usize> = match std::env::args().nth(1) {
        Some(list) => list.split(',').map(str::parse).collect::<Result<_, _>>()?,
        None => vec![1, 2],
    };
    if threads.is_empty() || threads.contains(&0) {
        return Err("thread counts must be at least 1".into());
    }
    let pools: Vec<rayon::ThreadPool> = threads
        .iter()
        .map(|&n| rayon::ThreadPoolBuilder::new().num_threads(n).build())
        .collect::<Result<_, _>>()?;
    print!("{:8} {:8} {:8}", "scene", "set", "query");
    for n in &threads {
        print!(" {:>10} {:>10}", format!("{n}T wall"), format!("{n}T cpu"));
    }
    println!(" {:>8} {:>8}", "speedup", "cpu-eff");
    for scene in common::scenes() {
        let bvh = Bvh::new(&scene.triangles);
        for (set, rays) in &scene.rays {
            for (query, trace) in [("closest", closest as fn(&Bvh, &[Ray])), ("any", any)] {
                let measured: Vec<(f64, f64)> =
                    pools.iter().map(|pool| pool.install(|| rates(rays, |r| trace(&bvh, r)))).collect();
                print!("{:8} {:8} {:8}", scene.name, set, query);
                for (wall, cpu) in &measured {
                    print!(" {:10.3} {:10.3}", wall * 1e-6, cpu * 1e-6);
                }
                let (first, last) = (measured[0], measured[measured.len() - 1]);
                println!(" {:8.2} {:8.2}", last.0 / first.0, last.1 / first.1);
            }
        }
    }
    Ok(())
}
