#!/usr/bin/env python3
"""The tables of Rushmeier, Patterson & Veerasamy (1993) for the office,
and the error of path, pmm and gsii against a converged reference, for
docs/BENCHMARKS-gsii.md.

  table1  PRR (radiant radiosity, hemi-cube 150, to 1 % unshot) on
          normal + simple (the simplified scene) and normal + complex
          (the detailed one), low (office) and high (office-bright)
          reflectance: patches, shots, CPU seconds, their ratio.
  passes  Tables 2-3: path (MCPT), pmm and gsii with the paper's trials
          (5 %, 10..30 per pixel): CPU seconds of each phase (radiosity,
          HIRES = sources + high-frequency trials, LORES = low-frequency
          trials; path's one pass) and its mean I_dev / I.
  error   masked RMSE of path (--spp N), pmm and gsii (N trials per pixel
          in both passes) against a reference EXR, CPU seconds and
          k = RMSE sqrt(CPU s); the CPU time each needs for path's error at
          the paper's rule (log-log interpolation); the local bias (the
          difference blurred over 9 x 9 px, relative) and its image.

Every command run is echoed (`$ ...`) to stderr. CPU seconds are the
child's user + system time (all threads); state `uptime` beside them.

Usage: gsii_tables.py RADIANT OUT_DIR table1 [--patch-area 0.139]
       gsii_tables.py RADIANT OUT_DIR passes [--size 160x120] [--builtins office,office-bright]
       gsii_tables.py RADIANT OUT_DIR error --reference REF.exr --reference-stddev SD.exr
                      [--size 160x120] [--path-spp 4,16,64,256] [--trials 4,16,64] [--pmm-trials 16]
                      [--strip PNG] [--reuse]
Needs numpy, Pillow and the mitsuba package (its Bitmap reads the EXRs).
"""

import argparse
import json
import math
import os
import subprocess
import sys

import numpy as np

from image_error import light_mask, luminance, read_exr, rmse, run_json

OFFICES = [("low (0.41)", "office"), ("high (0.56)", "office-bright")]
PAPER_RULE = ["--accuracy", "0.05", "--min-spp", "10", "--max-spp", "30"]


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("radiant")
    p.add_argument("out_dir")
    p.add_argument("what", choices=["table1", "passes", "error"])
    p.add_argument("--patch-area", default="0.139", help="table1: largest patch (m2), both scenes")
    p.add_argument("--size", default="160x120")
    p.add_argument("--builtins", default="office,office-bright")
    p.add_argument("--reference")
    p.add_argument("--reference-stddev")
    p.add_argument("--path-spp", default="4,16,64,256")
    p.add_argument("--trials", default="4,16,64", help="error: gsii's trials per pixel")
    p.add_argument("--pmm-trials", default="16", help="error: pmm's (each run repeats its long radiosity pass)")
    p.add_argument("--reuse", action="store_true", help="take a render's summary from OUT_DIR when it is there")
    p.add_argument("--strip", help="error: write the artifact strip PNG here")
    return p.parse_args()


def table1(args):
    print("| reflectance | representation | patches | shots | unshot | wall s | CPU s |")
    print("|---|---|---|---|---|---|---|")
    for label, builtin in OFFICES:
        detailed = os.path.join(args.out_dir, f"{builtin}.toml")
        simple = os.path.join(args.out_dir, f"{builtin}-simple.toml")
        run_quiet([args.radiant, "render", "--builtin", builtin, "--write-scene", detailed, "--quiet"])
        run_quiet([args.radiant, "simplify", "--builtin", builtin, "-o", simple])
        cpu = {}
        for rep, scene in [("normal + simple", simple), ("normal + complex", detailed)]:
            s, c = run_json([args.radiant, "radiosity", scene, "--stop", "0.01", "-r", "150", "--patch-area",
                             args.patch_area, "--json", "--quiet"], sys.stderr)
            cpu[rep] = c
            print(f"| {label} | {rep} | {s['patches']} | {s['shots']} | {s['unshot_fraction']:.4f} | "
                  f"{s['seconds']:.2f} | {c:.2f} |", flush=True)
        print(f"| {label} | ratio complex / simple | | | | | {cpu['normal + complex'] / cpu['normal + simple']:.1f} |",
              flush=True)


def run_quiet(cmd):
    print("$ " + " ".join(str(c) for c in cmd), file=sys.stderr, flush=True)
    subprocess.run([str(c) for c in cmd], check=True, capture_output=True)


def size_args(args):
    w, h = args.size.split("x")
    return ["--width", w, "--height", h]


def render(args, builtin, integrator, tag, extra):
    """One render: its EXR and the summary with the CPU seconds."""
    exr = os.path.join(args.out_dir, f"{builtin}_{integrator}_{tag}.exr")
    if args.reuse and os.path.exists(exr[:-4] + ".json"):
        with open(exr[:-4] + ".json") as f:
            return json.load(f)
    cmd = [args.radiant, "render", "--builtin", builtin, "--integrator", integrator, "--output", exr,
           "--json", "--quiet"] + size_args(args) + extra
    summary, cpu = run_json(cmd, sys.stderr)
    summary["cpu_s"], summary["exr"] = cpu, exr
    with open(exr[:-4] + ".json", "w") as f:
        json.dump(summary, f)
    return summary


def phase_cpu(summary, *names):
    return sum(p["cpu_s"] for p in summary["phases"] if p["name"] in names)


def trial_error(summary, layer, key="mean_rel_error"):
    return next((t[key] for t in summary["trials"] if t["layer"] == layer), float("nan"))


def passes(args):
    rows = []
    for label, builtin in OFFICES:
        if builtin not in args.builtins.split(","):
            continue
        for integrator in ["path", "pmm", "gsii"]:
            s = render(args, builtin, integrator, "paper", PAPER_RULE)
            rows.append((label, integrator, s))
    print("\nTable 2 (HIRES pass) and Table 3 (LORES pass), CPU seconds, mean I_dev / I")
    print("| reflectance | method | radiosity CPU s | HIRES CPU s | HIRES I_dev/I | LORES CPU s | LORES I_dev/I "
          "| total CPU s | wall s | mean spp |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for label, integrator, s in rows:
        if integrator == "path":
            hires, hdev = "", ""
            lores, ldev = phase_cpu(s, "pass path tracing"), trial_error(s, "final", "mean_rel_error_display")
            prr = ""
        else:
            hires = f"{phase_cpu(s, 'sources', 'pass high frequency'):.1f}"
            hdev = f"{trial_error(s, 'hf'):.3f}"
            lores = phase_cpu(s, "pass low frequency")
            ldev = trial_error(s, "indirect", "mean_rel_error_display")
            prr = f"{phase_cpu(s, 'radiosity'):.1f}"
        print(f"| {label} | {integrator} | {prr} | {hires} | {hdev} | {lores:.1f} | {ldev:.3f} | {s['cpu_s']:.1f} | "
              f"{s['seconds']:.1f} | {s['spp']:.1f} |", flush=True)


def interpolate_time(points, error):
    """CPU seconds at which a method's RMSE reaches `error`, by log-log
    interpolation of its (cpu, rmse) points (None outside their range)."""
    pts = sorted(points)
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if (e0 - error) * (e1 - error) <= 0 and e0 != e1:
            f = math.log(e0 / error) / math.log(e0 / e1)
            return math.exp(math.log(t0) + f * math.log(t1 / t0))
    return None


def error(args):
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    ref = read_exr(mi, args.reference)
    mask = light_mask(ref)
    ref_se = read_exr(mi, args.reference_stddev) if args.reference_stddev else np.zeros_like(ref)
    own = float(np.sqrt(np.mean(ref_se[mask] ** 2)))
    builtin = args.builtins.split(",")[0]
    runs = []
    for n in [int(x) for x in args.path_spp.split(",")]:
        runs.append(("path", f"{n}spp", render(args, builtin, "path", f"{n}spp", ["--spp", str(n)])))
    for integrator, trials in [("pmm", args.pmm_trials), ("gsii", args.trials)]:
        for n in [int(x) for x in trials.split(",")]:
            fixed = ["--accuracy", "1e-9", "--min-spp", str(n), "--max-spp", str(n)]
            runs.append((integrator, f"{n} trials", render(args, builtin, integrator, f"{n}t", fixed)))
    for integrator in ["path", "pmm", "gsii"]:
        paper = os.path.join(args.out_dir, f"{builtin}_{integrator}_paper.json")
        if os.path.exists(paper):
            with open(paper) as f:
                runs.append((integrator, "paper rule", json.load(f)))
    print(f"\nmasked pixels: {int(mask.sum())} of {mask.size} (lights seen directly, luminance > 1, and a 3 px halo "
          f"left out); the reference's own RMSE (its standard error, masked): {own:.5f}")
    print("| method | budget | mean spp | CPU s | masked RMSE | RMSE without the reference's noise | k = RMSE sqrt(CPU s) "
          "| pixels with local bias > 5 % | largest local bias |")
    print("|---|---|---|---|---|---|---|---|---|")
    points = {"path": [], "pmm": [], "gsii": []}
    images, best = {}, {}
    for integrator, budget, s in runs:
        img = read_exr(mi, s["exr"])
        e = rmse(img, ref, mask)
        clean = math.sqrt(max(e * e - own * own, 0.0))
        points[integrator].append((s["cpu_s"], e))
        if e < best.get(integrator, math.inf):
            images[integrator], best[integrator] = img, e
        bias = local_bias(img, ref)
        print(f"| {integrator} | {budget} | {s['spp']:.1f} | {s['cpu_s']:.1f} | {e:.5f} | {clean:.5f} | "
              f"{e * math.sqrt(s['cpu_s']):.4f} | {np.mean(np.abs(bias) > 0.05):.3f} | {np.abs(bias).max():.3f} |",
              flush=True)
    print("\nCPU seconds each method needs for path's error at each path budget (log-log interpolation):")
    print("| path budget | path RMSE | path CPU s | pmm CPU s | gsii CPU s | gsii / path |")
    print("|---|---|---|---|---|---|")
    for integrator, budget, s in runs:
        if integrator != "path":
            continue
        target = rmse(read_exr(mi, s["exr"]), ref, mask)
        t = {k: interpolate_time(points[k], target) for k in ["pmm", "gsii"]}
        show = {k: f"{v:.1f}" if v else "not reached" for k, v in t.items()}
        ratio = f"{t['gsii'] / s['cpu_s']:.2f}" if t["gsii"] else ""
        print(f"| {budget} | {target:.5f} | {s['cpu_s']:.1f} | {show['pmm']} | {show['gsii']} | {ratio} |")
    if args.strip:
        write_strip(args.strip, ref, images)


def srgb(img, exposure=2.0):
    x = np.clip(img * 2.0**exposure, 0, 1)
    x = np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)
    return (x * 255 + 0.5).astype(np.uint8)


def box_blur(x, r=4):
    """Mean over the (2r+1)² pixels around each pixel (edges repeated)."""
    k = 2 * r + 1
    c = np.pad(np.pad(x, r, mode="edge").cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    return (c[k:, k:] - c[:-k, k:] - c[k:, :-k] + c[:-k, :-k]) / (k * k)


def local_bias(img, ref):
    """The luminance difference blurred over 9 x 9 px over the blurred
    reference: the local relative bias, with the noise averaged away."""
    return box_blur(luminance(img) - luminance(ref)) / np.maximum(box_blur(luminance(ref)), 1e-9)


def signed(rel, full=0.1):
    """Red where too bright, blue where too dark, full at +-`full`."""
    x = np.clip(rel / full, -1, 1)
    out = np.zeros(rel.shape + (3,), np.uint8)
    out[..., 0], out[..., 2] = (255 * np.clip(x, 0, 1)).astype(np.uint8), (255 * np.clip(-x, 0, 1)).astype(np.uint8)
    return out


def write_strip(path, ref, images):
    """Top: reference | pmm | gsii; bottom: the local relative bias of
    path | pmm | gsii (red +, blue -, full scale 10 %)."""
    from PIL import Image
    top = np.concatenate([srgb(ref), srgb(images["pmm"]), srgb(images["gsii"])], axis=1)
    bottom = np.concatenate([signed(local_bias(images[k], ref)) for k in ["path", "pmm", "gsii"]], axis=1)
    Image.fromarray(np.concatenate([top, bottom], axis=0)).save(path, optimize=True)
    print(f"wrote {path}")


def main():
    args = parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    {"table1": table1, "passes": passes, "error": error}[args.what](args)


if __name__ == "__main__":
    main()
