//! Single-thread ray-casting throughput of the BVH (rays/s): closest hit
//! and any hit, one ray at a time and as a stream (`intersect_many`,
//! `occluded_many`), over the scenes of `common` (Cornell box,
//! 241k-triangle axis-aligned room, 1M-triangle displaced sphere) with
//! radiosity-like diffuse rays, shadow segments and camera rays.
//!
//! `cargo bench -p radiant --bench raycast [-- FILTER]`. For the Embree
//! comparison on the same rays see `benchmarks/embree_rays.py`.

mod common;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use radiant::accel::{Bvh, RayCaster};
use std::hint::black_box;
use std::time::Duration;

fn raycast(c: &mut Criterion) {
    for scene in common::scenes() {
        let bvh = Bvh::new(&scene.triangles);
        let mut group = c.benchmark_group(format!("raycast/{}", scene.name));
        group.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
        for (set, rays) in &scene.rays {
            group.throughput(Throughput::Elements(rays.len() as u64));
            group.bench_function(format!("closest/{set}"), |b| {
                b.iter(|| rays.iter().filter(|r| bvh.intersect(black_box(r)).is_some()).count())
            });
            group.bench_function(format!("any/{set}"), |b| {
                b.iter(|| rays.iter().filter(|r| bvh.occluded(black_box(r))).count())
            });
            let mut hits = vec![None; rays.len()];
            group.bench_function(format!("closest_stream/{set}"), |b| {
                b.iter(|| bvh.intersect_many(black_box(rays), &mut hits))
            });
            let mut occluded = vec![false; rays.len()];
            group.bench_function(format!("any_stream/{set}"), |b| {
                b.iter(|| bvh.occluded_many(black_box(rays), &mut occluded))
            });
        }
        group.finish();
    }
}

criterion_group!(benches, raycast);
criterion_main!(benches);
