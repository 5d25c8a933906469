#!/usr/bin/env python3
"""Error against time of radiant's pmm and path integrators (and Mitsuba 3's
path tracer) on one scene, for docs/BENCHMARKS-render.md.

For each time budget T this renders the scene with `radiant render
--integrator pmm --time T` and `--integrator path --time T` (and, given a
Mitsuba XML file, Mitsuba 3 at equal time through mitsuba_equal_time.py),
measures the CPU seconds of each render (the child process's user + system
time) and the RMSE over the masked pixels and the three channels against a
converged reference, and reports k = RMSE x sqrt(CPU s) (the constant of
Monte Carlo's 1/sqrt(t) convergence; smaller is better). The mask leaves out
the lights (reference luminance > 1) with a 3 px halo, and the pixels inside
the image of any --mask-quad (four world points), e.g. a mirror.

Usage: pmm_error_time.py RADIANT OUT_DIR --builtin NAME --reference REF.exr
       [--mitsuba XML --mitsuba-reference REF.exr] [--budgets 2,8,30]
       [--mask-quad x,y,z;x,y,z;x,y,z;x,y,z] [--pmm-args "..."] [--mitsuba-variant scalar_rgb]
Needs numpy and the mitsuba package (its Bitmap reads the EXRs).
"""

import argparse
import json
import math
import os
import subprocess
import sys

import numpy as np

from image_error import light_mask, read_exr, rmse, run_json


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("radiant")
    p.add_argument("out_dir")
    p.add_argument("--builtin", required=True)
    p.add_argument("--reference", required=True)
    p.add_argument("--mitsuba")
    p.add_argument("--mitsuba-reference")
    p.add_argument("--mitsuba-variant", default="llvm_ad_rgb")
    p.add_argument("--budgets", default="2,8,30")
    p.add_argument("--mask-quad", action="append", default=[])
    p.add_argument("--pmm-args", default="")
    p.add_argument("--camera", help="eye;target;fov_x_deg;width;height for --mask-quad")
    return p.parse_args()


def project(camera, p):
    """Pinhole projection as radiant's Camera (fov along x, up +y)."""
    eye, target, fov, w, h = camera
    f = (target - eye) / np.linalg.norm(target - eye)
    r = np.cross(f, [0.0, 1.0, 0.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    d = p - eye
    z = d @ f
    half_w = math.tan(math.radians(fov) / 2)
    half_h = half_w * h / w
    return ((d @ r / z / half_w + 1) * 0.5 * w, (1 - d @ u / z / half_h) * 0.5 * h)


def quad_mask(shape, camera, quads, margin=2.0):
    h, w = shape
    keep = np.ones(shape, bool)
    ys, xs = np.mgrid[0:h, 0:w] + 0.5
    for q in quads:
        pts = [project(camera, np.array([float(c) for c in v.split(",")])) for v in q.split(";")]
        xmin, xmax = min(p[0] for p in pts) - margin, max(p[0] for p in pts) + margin
        ymin, ymax = min(p[1] for p in pts) - margin, max(p[1] for p in pts) + margin
        keep &= ~((xs >= xmin) & (xs <= xmax) & (ys >= ymin) & (ys <= ymax))
    return keep


def radiant_run(args, integrator, budget, extra):
    exr = os.path.join(args.out_dir, f"{integrator}_{budget:g}s.exr")
    cmd = [args.radiant, "render", "--builtin", args.builtin, "--integrator", integrator, "--time", str(budget),
           "--output", exr, "--json", "--quiet"] + extra
    summary, cpu = run_json(cmd)
    return exr, cpu, summary


def main():
    args = parse_args()
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    os.makedirs(args.out_dir, exist_ok=True)
    ref = read_exr(mi, args.reference)
    mask = light_mask(ref)
    if args.mask_quad:
        e, t, fov, w, h = args.camera.split(";")
        camera = (np.array([float(c) for c in e.split(",")]), np.array([float(c) for c in t.split(",")]),
                  float(fov), int(w), int(h))
        mask &= quad_mask(mask.shape, camera, args.mask_quad)
    budgets = [float(b) for b in args.budgets.split(",")]
    rows = []
    for budget in budgets:
        for integrator, extra in [("pmm", args.pmm_args.split()), ("path", [])]:
            exr, cpu, summary = radiant_run(args, integrator, budget, extra)
            e = rmse(read_exr(mi, exr), ref, mask)
            rows.append({"tool": f"radiant {integrator}", "budget_s": budget, "wall_s": summary["seconds"],
                         "cpu_s": cpu, "spp": summary["spp"], "rmse": e, "k": e * math.sqrt(cpu)})
            print(json.dumps(rows[-1]), flush=True)
    if args.mitsuba:
        mref = read_exr(mi, args.mitsuba_reference or args.reference)
        helper = os.path.join(os.path.dirname(__file__), "mitsuba_equal_time.py")
        out = subprocess.run([sys.executable, helper, args.mitsuba, args.out_dir, "--budgets", args.budgets,
                              "--variant", args.mitsuba_variant],
                             check=True, capture_output=True, text=True)
        for line in out.stdout.strip().splitlines():
            m = json.loads(line)
            e = rmse(read_exr(mi, m["exr"]), mref, mask)
            rows.append({"tool": f"mitsuba {m['variant']}", "budget_s": m["budget_s"], "wall_s": m["wall_s"],
                         "cpu_s": m["cpu_s"], "spp": m["spp"], "rmse": e, "k": e * math.sqrt(m["cpu_s"])})
            print(json.dumps(rows[-1]), flush=True)
    print(f"\nmasked pixels: {int(mask.sum())} of {mask.size}")
    print("| tool | budget s | wall s | CPU s | spp | masked RMSE | k = RMSE sqrt(CPU s) |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['tool']} | {r['budget_s']:g} | {r['wall_s']:.1f} | {r['cpu_s']:.1f} | {r['spp']:.1f} | "
              f"{r['rmse']:.4f} | {r['k']:.4f} |")


if __name__ == "__main__":
    main()
