"""Helpers the error-against-time benchmarks share (pmm_error_time.py,
gsii_tables.py): reading radiant's EXRs, the light mask, the masked RMSE,
the CPU seconds of a child process and a `radiant ... --json` run.
"""

import json
import resource
import subprocess

import numpy as np


def read_exr(mi, path):
    """The first part of an EXR (radiant's displayed image) as H x W x 3."""
    return np.array(mi.Bitmap(str(path)).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, False))[:, :, :3]


def luminance(img):
    return 0.2126 * img[:, :, 0] + 0.7152 * img[:, :, 1] + 0.0722 * img[:, :, 2]


def light_mask(ref, halo=3, threshold=1.0):
    """True where a pixel is more than `halo` px (Chebyshev) from every pixel
    whose reference luminance exceeds `threshold` (the lights seen directly)."""
    lit = luminance(ref) > threshold
    near = np.zeros_like(lit)
    h, w = lit.shape
    for dy in range(-halo, halo + 1):
        for dx in range(-halo, halo + 1):
            shifted = np.zeros_like(lit)
            ys, yd = slice(max(0, dy), h + min(0, dy)), slice(max(0, -dy), h + min(0, -dy))
            xs, xd = slice(max(0, dx), w + min(0, dx)), slice(max(0, -dx), w + min(0, -dx))
            shifted[yd, xd] = lit[ys, xs]
            near |= shifted
    return ~near


def rmse(img, ref, mask):
    """RMSE over the masked pixels and the three channels."""
    d = (img - ref)[mask]
    return float(np.sqrt(np.mean(d * d)))


def cpu_of_children():
    """User + system CPU seconds of the finished child processes so far."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_json(cmd, log=None):
    """Runs a radiant command with --json; its summary (the last stdout
    line) and the CPU seconds it took. Echoes the command to `log`."""
    if log is not None:
        print("$ " + " ".join(str(c) for c in cmd), file=log, flush=True)
    before = cpu_of_children()
    out = subprocess.run([str(c) for c in cmd], check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1]), cpu_of_children() - before
