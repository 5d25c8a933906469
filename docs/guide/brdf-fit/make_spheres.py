#!/usr/bin/env python3
"""Writes the scene of docs/guide/brdf-fit.md: four UV spheres in a row, one
per fitted material (materials read from the fit-brdf --material files given
on the command line), on a grey floor, lit by a point light and a dim area
light.

usage: make_spheres.py OUT_DIR WARD.toml SANDFORD.toml
Writes OUT_DIR/sphere.obj and OUT_DIR/spheres.toml."""
import math
import os
import sys

def sphere_obj(path, rings=96, segments=192):
    lines = ["# UV sphere, radius 1, written by make_spheres.py"]
    for i in range(rings + 1):
        t = math.pi * i / rings
        for j in range(segments):
            p = 2 * math.pi * j / segments
            lines.append(f"v {math.sin(t) * math.cos(p):.6f} {math.cos(t):.6f} {math.sin(t) * math.sin(p):.6f}")
    def v(i, j):
        return i * segments + (j % segments) + 1
    for i in range(rings):
        for j in range(segments):
            a, b, c, d = v(i, j), v(i, j + 1), v(i + 1, j + 1), v(i + 1, j)
            # counter-clockwise seen from outside
            if i > 0:
                lines.append(f"f {a} {b} {c}")
            if i < rings - 1:
                lines.append(f"f {a} {c} {d}")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")

def main():
    out, ward, sr = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(out, exist_ok=True)
    sphere_obj(os.path.join(out, "sphere.obj"))
    materials = ""
    for f, prefix in [(ward, "ward"), (sr, "sr")]:
        text = open(f).read().replace("[materials.fitted_", f"[materials.{prefix}_")
        materials += text + "\n"
    names = ["ward_rms", "ward_lobe", "sr_rms", "sr_lobe"]
    shapes = ""
    for k, name in enumerate(names):
        shapes += f"""
[[shape]]
name = "{name}"
type = "obj"
file = "sphere.obj"
material = "{name}"
translate = [{-3.3 + 2.2 * k}, 1, 0]
"""
    scene = f"""# Four spheres with the fits of docs/guide/brdf-fit.md, left to right:
# Ward rms, Ward lobe, Sandford-Robertson rms, Sandford-Robertson lobe.
[camera]
eye = [0, 2.2, 9]
target = [0, 1, 0]
fov = 30
width = 640
height = 200

[materials.floor]
type = "diffuse"
reflectance = [0.4, 0.4, 0.4]

{materials}
[[shape]]
name = "floor"
type = "rectangle"
material = "floor"
corner = [-20, 0, 20]
edge1 = [40, 0, 0]
edge2 = [0, 0, -40]
{shapes}
[[shape]]
name = "lamp"
type = "rectangle"
material = "floor"
corner = [-3, 8, -3]
edge1 = [0, 0, 6]
edge2 = [6, 0, 0]

[[emitter]]
type = "area"
surface = "lamp"
radiance = [0.25, 0.25, 0.25]

[[emitter]]
type = "point"
position = [-2, 6, 6]
intensity = [60, 60, 60]
"""
    with open(os.path.join(out, "spheres.toml"), "w") as f:
        f.write(scene)

main()
