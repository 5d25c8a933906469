#!/usr/bin/env python3
"""A converged Mitsuba 3 reference of a scene file: CHUNKS renders of SPP
samples per pixel with different seeds, averaged (so memory stays that of
one SPP render), written as EXR; one JSON line with the total spp, wall and
CPU seconds.

Usage: mitsuba_reference.py SCENE.xml OUT.exr CHUNKS SPP [VARIANT]
(VARIANT default llvm_ad_rgb; needs numpy and mitsuba from PyPI).
"""

import json
import sys
import time

import mitsuba as mi
import numpy as np


def main():
    scene_path, out, chunks, spp = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    mi.set_variant(sys.argv[5] if len(sys.argv) > 5 else "llvm_ad_rgb")
    scene = mi.load_file(scene_path)
    start, cpu = time.perf_counter(), time.process_time()
    total = None
    for k in range(chunks):
        image = np.array(mi.render(scene, spp=spp, seed=1000 + k))
        total = image if total is None else total + image
    mi.Bitmap((total / chunks).astype(np.float32)).write(out)
    print(json.dumps({"spp": chunks * spp, "wall_s": time.perf_counter() - start,
                      "cpu_s": time.process_time() - cpu, "exr": out}))


if __name__ == "__main__":
    main()
