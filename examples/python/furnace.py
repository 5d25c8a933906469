"""Notebook-style walk through radiant's Python API on the small furnace of
examples/furnace: view factors of its mesh, the heat case solved, and the
temperatures plotted with matplotlib.

    pip install ./crates/radiant-py matplotlib
    python examples/python/furnace.py [--output furnace.png]

Each `# %%` cell can be run on its own in an editor that knows them.
"""

# %% Setup
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only; drop this line in a notebook
import matplotlib.pyplot as plt
import numpy as np
import radiant
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

HERE = pathlib.Path(__file__).resolve().parent
FURNACE = HERE.parent / "furnace"

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--output", default="furnace.png", help="the picture to write (PNG)")
args = parser.parse_args()

# %% The mesh: one surface per OBJ group
mesh = radiant.load_mesh(FURNACE / "furnace.obj")
print(mesh)
for name, area in zip(mesh.surface_names, mesh.areas):
    print(f"  {name:>8}: {area:.3f} m^2")

# %% View factors (the accurate default engine), with closure and reciprocity
F, names, report = radiant.view_factors(mesh)
stats = report["stats"]
print(f"\nF ({len(names)} x {len(names)}), {report['method']}, {report['seconds']:.3f} s")
print("  row sums", np.round(F.sum(axis=1), 6))
print(f"  reciprocity max |A_i F_ij - A_j F_ji| / max A_i F_ij = {stats['reciprocity']:.1e}")

# %% The heat case: burner and load at fixed temperatures, adiabatic walls
subdivide = 4
table, summary = radiant.heat(FURNACE / "furnace.toml", subdivide=subdivide, frame=False)
print(f"\n{summary['method']}: {summary['iterations']} iterations, energy residual {summary['energy_residual']:.1e}")
for row in zip(table["surface"], table["temperature"], table["heat_rate"]):
    print("  {:>8}: T = {:7.1f} K, Q = {:11.1f} W".format(*row))

# %% Plot: surface temperatures, and the mesh coloured by them
fig = plt.figure(figsize=(10, 4.2))
bars = fig.add_subplot(1, 2, 1)
bars.barh(table["surface"], table["temperature"], color="tab:red")
bars.set_xlabel("temperature (K)")
bars.set_title("surface temperatures")

view = fig.add_subplot(1, 2, 2, projection="3d")
temperature = dict(zip(table["surface"], table["temperature"]))
patch_t = np.array([temperature[mesh.surface_names[s]] for s in mesh.patch_surfaces])
norm = plt.Normalize(patch_t.min(), patch_t.max())
polygons = [mesh.vertices[f] for f in mesh.faces]
view.add_collection3d(Poly3DCollection(polygons, facecolors=plt.cm.inferno(norm(patch_t)), edgecolor="k", alpha=0.6))
lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
view.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(lo[2], hi[2]), title="furnace, coloured by T")
fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap="inferno"), ax=view, label="T (K)", shrink=0.7)
fig.tight_layout()
fig.savefig(args.output, dpi=90)
print(f"\nwrote {args.output}")
