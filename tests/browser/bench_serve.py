#!/usr/bin/env python3
"""Overhead of `--serve`: the same render with and without the preview, in
one run, alternating (plain, served, plain, served, ...) so a drifting
machine load falls on both alike.

The served runs have a watcher that behaves as the page does: it follows
the event stream and fetches every new frame as a PNG. Prints, per
variant, the median render time (the `seconds` of `--json`: the camera
pass) and wall time, and the overhead of the medians.

Usage: tests/browser/bench_serve.py [--pairs 3] [--radiant PATH] [-- RENDER ARGS...]
(default render arguments: none, i.e. `radiant render`'s defaults).
"""

import argparse
import json
import statistics
import subprocess
import tempfile
import threading
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def watch(url, counts):
    """Follows /events and fetches each new frame, as the page does."""
    try:
        with urllib.request.urlopen(url + "events", timeout=120) as events:
            shown = 0
            for raw in events:
                line = raw.decode()
                if not line.startswith("data: "):
                    continue
                status = json.loads(line[6:])
                if status["frame"] > shown:
                    shown = status["frame"]
                    with urllib.request.urlopen(f"{url}frame/{shown}.png") as png:
                        counts["bytes"] += len(png.read())
                    counts["frames"] += 1
                if status["pass"] == "done":
                    return
    except OSError:
        return


def run(binary, args, serve, workdir):
    """One render; returns (render seconds, wall seconds, frames fetched)."""
    command = [str(binary), "render", "--json", "--quiet", "-o", "bench", *args]
    if serve:
        command += ["--serve", "127.0.0.1:0"]
    start = time.monotonic()
    proc = subprocess.Popen(command, cwd=workdir, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    counts = {"frames": 0, "bytes": 0}
    watcher = None
    if serve:
        for line in proc.stderr:
            if "preview at " in line:
                url = line.split("preview at ", 1)[1].strip()
                watcher = threading.Thread(target=watch, args=(url, counts), daemon=True)
                watcher.start()
                break
    out, _ = proc.communicate()
    wall = time.monotonic() - start
    if proc.returncode != 0:
        raise SystemExit(f"render failed with {proc.returncode}")
    if watcher:
        watcher.join(timeout=5)
    return json.loads(out)["seconds"], wall, counts["frames"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=3)
    parser.add_argument("--radiant", default=str(ROOT / "target" / "release" / "radiant"))
    parser.add_argument("render_args", nargs="*")
    args = parser.parse_args()
    times = {False: [], True: []}
    frames = []
    with tempfile.TemporaryDirectory(prefix="radiant-bench-serve-") as workdir:
        for pair in range(args.pairs):
            for serve in (pair % 2 == 1, pair % 2 == 0):
                seconds, wall, n = run(args.radiant, args.render_args, serve, workdir)
                times[serve].append((seconds, wall))
                if serve:
                    frames.append(n)
                print(f"pair {pair + 1}: {'served' if serve else 'plain '} render {seconds:.3f} s, wall {wall:.3f} s"
                      + (f", {n} frames fetched" if serve else ""))
    med = {k: [statistics.median(t[i] for t in v) for i in (0, 1)] for k, v in times.items()}
    for what, i in (("render", 0), ("wall", 1)):
        plain, served = med[False][i], med[True][i]
        print(f"median {what}: plain {plain:.3f} s, served {served:.3f} s, overhead {100 * (served / plain - 1):+.1f} %")
    print(f"frames fetched per served run: {frames}")


if __name__ == "__main__":
    main()
