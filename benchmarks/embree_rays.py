#!/usr/bin/env python3
"""Trace radiant's ray-casting benchmark rays with Embree 4 (embreex) and
compare single-thread rays/s against radiant's BVH measured in the same run.

    pip install embreex numpy
    python3 benchmarks/embree_rays.py [--dir target/embree_rays] [--no-build]

Runs `cargo run --release -p radiant --example dump_rays -- DIR` (one rayon
thread), which writes the scenes, the rays, radiant's answers and rates;
then times embreex's `EmbreeScene.run` (a loop of rtcIntersect1 /
rtcOccluded1 on the calling thread) over the same rays, best of 3 passes,
checks that both agree, and prints the ratio radiant / Embree, for
radiant's one-ray queries (`intersect` / `occluded`, like rtcIntersect1) and
its stream queries (`intersect_many` / `occluded_many` over the whole ray
set, which walk eight rays at a time to overlap their cache misses; Embree
4 has no stream call, and embreex loops rtcIntersect1 likewise). Both sides
time thread CPU time (not wall time), so a loaded machine skews them less;
`--rounds R` repeats the whole comparison and keeps each side's best.

`agree` is the fraction of rays with the same answer (hit triangle, or
occluded or not). Closest-hit answers may differ only at exact ties: in the
room the desk bottoms lie on the floor, and a ray grazing there meets both
faces at the same t; either triangle is correct.
"""
import argparse
import json
import os
import subprocess
import time

import numpy as np
from embreex import rtcore_scene
from embreex.mesh_construction import TriangleMesh

PASSES = 3
PASS_SECONDS = 0.25  # least wall time of one timed pass, as in dump_rays


def load(path, dtype, cols):
    return np.fromfile(path, dtype=dtype).reshape(-1, *cols)


def embree_pass(scene, rays, query):
    origins = np.ascontiguousarray(rays[:, 0:3])
    directions = np.ascontiguousarray(rays[:, 3:6])
    dists = np.ascontiguousarray(rays[:, 7])
    if np.any(rays[:, 6] != 0.0):
        raise SystemExit("embreex.run starts every ray at t = 0; the dumped rays must have t_min = 0")
    kind = "INTERSECT" if query == "closest" else "OCCLUDED"
    best, answers = 0.0, None
    for _ in range(PASSES):
        wall, start, traced = time.perf_counter(), time.thread_time(), 0
        while traced == 0 or time.perf_counter() - wall < PASS_SECONDS:
            answers = scene.run(origins, directions, dists=dists.copy(), query=kind)
            traced += len(rays)
        best = max(best, traced / max(time.thread_time() - start, 1e-9))
    answers = np.asarray(answers)
    if query == "any":
        # embreex reports -1 for unoccluded (tfar kept) and 0 otherwise? normalise to 1/0.
        answers = (answers != -1).astype(np.int32)
    return best, answers


def run_radiant(directory, scenes):
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    subprocess.run(["cargo", "run", "--quiet", "--release", "-p", "radiant", "--example", "dump_rays",
                    "--", directory] + ([scenes] if scenes else []), check=True, env=env, stdout=subprocess.DEVNULL)
    with open(os.path.join(directory, "manifest.json")) as f:
        return json.load(f)


def run_embree(directory, manifest, scenes):
    """Embree's rate and agreement with radiant for every manifest entry."""
    results = []
    for entry in manifest:
        name = entry["scene"]
        if name not in scenes:
            tris = load(os.path.join(directory, f"{name}.tris.f32"), np.float32, (3, 3))
            scene = rtcore_scene.EmbreeScene()
            TriangleMesh(scene, tris)
            scenes[name] = scene
        rays = load(os.path.join(directory, f"{name}.{entry['set']}.rays.f32"), np.float32, (8,))
        ours = np.fromfile(os.path.join(directory, f"{name}.{entry['set']}.{entry['query']}.i32"), dtype=np.int32)
        rate, answers = embree_pass(scenes[name], rays, entry["query"])
        results.append((rate, float(np.mean(answers == ours))))
    return results


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dir", default="target/embree_rays")
    parser.add_argument("--scenes", help="comma-separated subset of cornell,room,sphere")
    parser.add_argument("--rounds", type=int, default=1, help="repeat both sides, keep each one's best")
    parser.add_argument("--no-build", action="store_true", help="reuse the files already in --dir (one round)")
    args = parser.parse_args()
    scenes = {}
    best = None
    for _ in range(1 if args.no_build else args.rounds):
        if args.no_build:
            with open(os.path.join(args.dir, "manifest.json")) as f:
                manifest = json.load(f)
        else:
            manifest = run_radiant(args.dir, args.scenes)
        embree = run_embree(args.dir, manifest, scenes)
        if best is None:
            best = manifest
            for entry, (rate, agree) in zip(best, embree):
                entry.update(embree_rays_per_s=rate, agreement=agree)
        else:
            for entry, new, (rate, _) in zip(best, manifest, embree):
                for key in ("radiant_rays_per_s", "radiant_stream_rays_per_s"):
                    entry[key] = max(entry[key], new[key])
                entry["embree_rays_per_s"] = max(entry["embree_rays_per_s"], rate)
    print(f"{'scene':8} {'set':8} {'query':8} {'tris':>8} {'radiant Mr/s':>12} {'stream Mr/s':>12} "
          f"{'Embree Mr/s':>12} {'ratio':>6} {'stream':>6} {'agree':>7}")
    for entry in best:
        entry["ratio"] = entry["radiant_rays_per_s"] / entry["embree_rays_per_s"]
        entry["stream_ratio"] = entry["radiant_stream_rays_per_s"] / entry["embree_rays_per_s"]
        print(f"{entry['scene']:8} {entry['set']:8} {entry['query']:8} {entry['triangles']:8d} "
              f"{entry['radiant_rays_per_s'] * 1e-6:12.3f} {entry['radiant_stream_rays_per_s'] * 1e-6:12.3f} "
              f"{entry['embree_rays_per_s'] * 1e-6:12.3f} {entry['ratio']:6.2f} {entry['stream_ratio']:6.2f} "
              f"{entry['agreement']:7.4f}")
    with open(os.path.join(args.dir, "comparison.json"), "w") as f:
        json.dump(best, f, indent=2)


if __name__ == "__main__":
    main()
