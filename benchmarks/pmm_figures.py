#!/usr/bin/env python3
"""The Fig. 3/4/5/7 sequence of Chen et al. (1991) from one `radiant render
--integrator pmm` EXR, for docs/guide/render.md.

The pmm EXR is multi-part: `display` (I_disp) first, then every film layer
(radiosity, hf, emission, direct, caustic, direct_prr, indirect_prr,
indirect). This writes PNGs (sRGB, radiance x 2^exposure, clamped):

  pass1_radiosity.png   after the radiosity pass (the `radiosity` layer, Fig. 3a)
  pass2_high.png        after the high-frequency pass: emission + direct + caustic + indirect_prr (Fig. 4)
  pass3_low.png         after the low-frequency pass: the displayed image (Fig. 7)
  diff_high.png         pass2 - pass1, diff_low.png: pass3 - pass2 (red: positive, blue: negative,
                        x2^(exposure + diff_gain))
  comp_a_direct_prr.png ... comp_e_indirect.png   the component images of Fig. 5 a-e
  no_high.png           the noisy image without the high-frequency pass (a `path` EXR at equal time)

and prints the mean radiance of each (the check that the parts add up).

Usage: pmm_figures.py PMM.exr OUT_DIR [--path PATH.exr] [--exposure 0] [--diff-gain 2]
Needs numpy, Pillow and OpenEXR (PyPI).
"""

import argparse
import os

import numpy as np
import OpenEXR
from PIL import Image


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("pmm")
    p.add_argument("out_dir")
    p.add_argument("--path")
    p.add_argument("--exposure", type=float, default=0.0)
    p.add_argument("--diff-gain", type=float, default=2.0)
    return p.parse_args()


def read_parts(path):
    """{part name: H x W x 3 float array}."""
    f = OpenEXR.File(path)
    return {part.name(): np.asarray(part.channels["RGB"].pixels, dtype=np.float64) for part in f.parts}


def srgb(linear):
    c = np.clip(linear, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)


def save(img, path, exposure):
    Image.fromarray((srgb(img * 2.0**exposure) * 255 + 0.5).astype(np.uint8)).save(path, optimize=True)


def save_diff(d, path, exposure):
    lum = 0.2126 * d[:, :, 0] + 0.7152 * d[:, :, 1] + 0.0722 * d[:, :, 2]
    rgb = np.zeros_like(d)
    rgb[:, :, 0] = np.maximum(lum, 0.0)
    rgb[:, :, 2] = np.maximum(-lum, 0.0)
    save(rgb, path, exposure)


def main():
    args = parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    parts = read_parts(args.pmm)
    high = parts["emission"] + parts["direct"] + parts["caustic"] + parts["indirect_prr"]
    images = {
        "pass1_radiosity": parts["radiosity"],
        "pass2_high": high,
        "pass3_low": parts["display"],
        "comp_a_direct_prr": parts["direct_prr"],
        "comp_b_indirect_prr": parts["indirect_prr"],
        "comp_c_direct": parts["direct"],
        "comp_d_caustic": parts["caustic"],
        "comp_e_indirect": parts["indirect"],
    }
    if args.path:
        images["no_high"] = next(iter(read_parts(args.path).values()))
    for name, img in images.items():
        save(img, os.path.join(args.out_dir, f"{name}.png"), args.exposure)
        print(f"{name}: mean RGB {img.reshape(-1, 3).mean(axis=0).round(5).tolist()}")
    gain = args.exposure + args.diff_gain
    for name, d in [("diff_high", high - parts["radiosity"]), ("diff_low", parts["display"] - high)]:
        save_diff(d, os.path.join(args.out_dir, f"{name}.png"), gain)
        print(f"{name}: mean RGB {d.reshape(-1, 3).mean(axis=0).round(5).tolist()}")
    rebuilt = parts["emission"] + parts["direct"] + parts["caustic"] + parts["indirect"]
    print(f"display - (emission + direct + caustic + indirect): max |.| {np.abs(parts['display'] - rebuilt).max():.3g}")


if __name__ == "__main__":
    main()
