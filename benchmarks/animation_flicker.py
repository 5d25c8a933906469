#!/usr/bin/env python3
"""Flicker, error and cost of `radiant animate` sequences of cornell-slide
(docs/BENCHMARKS-animation.md).

Runs the release binary on coarse meshes with and without temporal filters
and on a fine mesh solved from scratch to a tight tolerance every frame (the
reference), reads the EXR frames and reports, over a static region (the back
wall above the tall block, which the slider never hides):

- temporal deviation: the standard deviation of each pixel's luminance over
  the frames, averaged over the region, relative to the region's mean (it
  includes the region's true, smooth change as the box moves);
- jitter (flicker): the same for the second differences
  x_{k+1} - 2 x_k + x_{k-1} over sqrt(6), which a smooth change hardly has
  and which equal the deviation for noise independent from frame to frame;
- error: the RMS over frames and region of (frame - reference) / mean;
- cost per frame: CPU seconds (user + system of the run, over the frames)
  and hemi-cubes rasterised.

Usage: python3 benchmarks/animation_flicker.py [--binary target/release/radiant]
Needs numpy and OpenEXR (Debian: python3-numpy, python3-openexr).
"""

import argparse
import json
import os
import resource
import subprocess
import tempfile

import numpy as np
import OpenEXR

FRAMES = "0..12"
FPS = "6"
SIZE = ["--width", "128", "--height", "128"]
# Back wall above the tall block, in the 128 x 128 image (rows, columns).
REGION = (slice(26, 48), slice(34, 96))

CONFIGS = [
    ("reference: fine, from scratch, stop 0.001", ["--subdivide", "8", "--elements", "2", "--stop", "0.001", "--from-scratch"]),
    ("coarse, from scratch", ["--subdivide", "2", "--elements", "2", "--from-scratch"]),
    ("coarse, incremental", ["--subdivide", "2", "--elements", "2"]),
    ("coarse, incremental, box r=1 (elements)", ["--subdivide", "2", "--elements", "2", "--filter", "box"]),
    ("coarse, incremental, gaussian 1 (elements)", ["--subdivide", "2", "--elements", "2", "--filter", "gaussian"]),
    ("coarse, incremental, gaussian 1 (pixels)", ["--subdivide", "2", "--elements", "2", "--filter", "gaussian", "--filter-space", "pixels"]),
    ("coarse, incremental, exponential 0.5", ["--subdivide", "2", "--elements", "2", "--filter", "exponential"]),
    ("default mesh, from scratch", ["--from-scratch"]),
    ("default mesh, incremental", []),
    ("default mesh, incremental, gaussian 1 (elements)", ["--filter", "gaussian"]),
    ("default mesh, from scratch, stop 0.1", ["--stop", "0.1", "--from-scratch"]),
    ("default mesh, incremental, stop 0.1", ["--stop", "0.1"]),
    ("default mesh, incremental, stop 0.1, gaussian 1 (elements)", ["--stop", "0.1", "--filter", "gaussian"]),
    ("default mesh, incremental, stop 0.1, box r=2 (elements)", ["--stop", "0.1", "--filter", "box", "--filter-width", "2"]),
]


def luminance(path):
    f = OpenEXR.InputFile(path)
    window = f.header()["dataWindow"]
    w, h = window.max.x - window.min.x + 1, window.max.y - window.min.y + 1
    channels = [np.frombuffer(f.channel(c), dtype=np.float32).reshape(h, w) for c in "RGB"]
    r, g, b = channels
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def run(binary, extra, out):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    cmd = [binary, "animate", "--builtin", "cornell-slide", "--frames", FRAMES, "--fps", FPS, *SIZE,
           "-q", "--json", "-o", os.path.join(out, "%02d.exr"), *extra]
    summary = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    frames = [luminance(os.path.join(out, f"{k:02}.exr"))[REGION] for k in range(summary["frames_written"])]
    return summary, cpu, np.stack(frames)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--binary", default="target/release/radiant")
    args = parser.parse_args()
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for k, (name, extra) in enumerate(CONFIGS):
            out = os.path.join(tmp, str(k))
            os.makedirs(out)
            results.append((name, extra) + run(args.binary, extra, out))
    reference = results[0][4]
    mean = reference.mean()
    print("| sequence | flags | patches / elements | CPU s per frame | hemi-cubes per frame | temporal deviation | jitter | error against the reference |")
    print("|---|---|---|---|---|---|---|---|")
    for name, extra, summary, cpu, frames in results:
        n = summary["frames_written"]
        deviation = frames.std(axis=0).mean() / frames.mean()
        second = frames[2:] - 2 * frames[1:-1] + frames[:-2]
        jitter = np.sqrt((second ** 2).mean(axis=0) / 6).mean() / frames.mean()
        error = np.sqrt(((frames - reference) ** 2).mean()) / mean
        print(f"| {name} | `{' '.join(extra)}` | {summary['patches']} / {summary['elements']} | "
              f"{cpu / n:.3f} | {summary['rows_rasterised'] / n:.0f} | {100 * deviation:.2f} % | "
              f"{100 * jitter:.3f} % | {100 * error:.2f} % |")


if __name__ == "__main__":
    main()
