"""Notebook-style render of the built-in Cornell box from Python: the path
tracer's image and the multi-pass method's components side by side, shown
with matplotlib (an sRGB-encoded copy of the linear radiance).

    pip install ./crates/radiant-py matplotlib
    python examples/python/cornell_box.py [--spp 16] [--output cornell_box.png]

Each `# %%` cell can be run on its own in an editor that knows them.
"""

# %% Setup
import argparse

import matplotlib

matplotlib.use("Agg")  # files only; drop this line in a notebook
import matplotlib.pyplot as plt
import numpy as np
import radiant

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--spp", type=int, default=16, help="samples per pixel of the path tracer")
parser.add_argument("--output", default="cornell_box.png", help="the picture to write (PNG)")
args = parser.parse_args()


def srgb(linear):
    """IEC 61966-2-1 encoding of linear values clipped to [0, 1]."""
    x = np.clip(linear, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)


# %% The path tracer (the image `radiant render --spp N` writes), with progress
def progress(done, total):
    print(f"\r  {done / total:6.1%}", end="", flush=True)


image, _, summary = radiant.render(builtin="cornell-box", spp=args.spp, width=128, height=128, progress=progress)
print(f"\npath: {summary['spp']:.0f} spp in {summary['seconds']:.2f} s, mean RGB {np.round(summary['mean_rgb'], 4)}")

# %% The progressive multi-pass method (Chen et al. 1991): its film keeps each pass's component
pmm, layers, summary = radiant.render(builtin="cornell-box", integrator="pmm", width=128, height=128)
print(f"pmm: {summary['seconds']:.2f} s, layers {sorted(layers)}")

# %% Side by side
panels = {"path tracer": image, "pmm": pmm, **layers}
fig, axes = plt.subplots(1, len(panels), figsize=(2.6 * len(panels), 2.8))
for ax, (name, picture) in zip(np.atleast_1d(axes), panels.items()):
    ax.imshow(srgb(picture))
    ax.set_title(name, fontsize=9)
    ax.axis("off")
fig.tight_layout()
fig.savefig(args.output, dpi=100)
print(f"wrote {args.output}")
