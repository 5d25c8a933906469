#!/usr/bin/env python3
"""Mitsuba 3's documentation material-preview scenes rendered by Mitsuba 3
and by radiant, compared pixel by pixel (docs/BENCHMARKS-render.md,
"Material previews against Mitsuba 3").

The scenes (docs/scenes/bsdf_*.xml of the mitsuba-data repository, with
include/matpreview.xml: a `serialized` mesh, the `museum.exr` envmap, a
checkerboard-textured plane, one BSDF) are not in this repository: point
--data at a checkout of mitsuba-data.

Steps, for each BSDF scene named on the command line (default: the table's):
  1. flatten: Mitsuba 3 loads the scene; each shape's mesh is written as
     an OBJ in world space with its texture coordinates and shading
     normals (v flipped, as Mitsuba's OBJ reader flips it back), and one
     XML is written that both renderers read: the same sensor, film,
     envmap, BSDF and checkerboard, `obj` shapes instead of `serialized`
     (radiant's reader of `serialized` files is another branch's work);
  2. mitsuba: Mitsuba 3 (scalar_rgb) renders the flattened scene, and,
     with --check-original, the original scene too (the flattening must
     not change the image);
  3. radiant: `radiant render` renders the flattened scene;
  4. compare: both images are box-downsampled by --down (8), and per
     pixel the relative difference |r - m| / m of the mean of the three
     bands is taken; the table gives its median and 95th percentile;
  noise (optional step): Mitsuba renders the flattened scene again with
     another seed, and compare also gives Mitsuba against itself: the
     noise floor of the two statistics at this sample count.

Usage: mitsuba_matpreview.py --data MITSUBA_DATA --out DIR [--scale 2]
       [--spp 256] [--radiant target/release/radiant] [--steps flatten,mitsuba,noise,radiant,compare]
       [bsdf_diffuse_plain ...]
--scale S renders at (960 / S) x (720 / S) and downsamples by --down / S,
so the compared pixels are the same at every scale.
"""

import argparse
import json
import os
import subprocess
import sys
import time

SCENES = [
    ("diffuse", "bsdf_diffuse_plain"),
    ("conductor (Au)", "bsdf_conductor_gold"),
    ("roughconductor (Cu, isotropic)", "bsdf_roughconductor_copper"),
    ("roughconductor (Al, anisotropic)", "bsdf_roughconductor_anisotropic_aluminium"),
    ("dielectric (water)", "bsdf_dielectric_glass"),
    ("roughdielectric (bk7)", "bsdf_roughdielectric_glass"),
    ("thindielectric (water)", "bsdf_thindielectric_glass"),
    ("plastic", "bsdf_plastic_default"),
    ("roughplastic (ggx)", "bsdf_roughplastic_ggx"),
    ("roughplastic (beckmann)", "bsdf_roughplastic_beckmann"),
]


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scenes", nargs="*")
    p.add_argument("--data", required=True, help="a checkout of mitsuba-data")
    p.add_argument("--out", required=True)
    p.add_argument("--scale", type=int, default=2)
    p.add_argument("--down", type=int, default=8)
    p.add_argument("--spp", type=int, default=256)
    p.add_argument("--radiant", default="target/release/radiant")
    p.add_argument("--steps", default="flatten,mitsuba,radiant,compare")
    p.add_argument("--check-original", action="store_true")
    return p.parse_args()


def bsdf_xml(scene_file):
    """The <bsdf id="object_bsdf"> element of a preview scene, as text."""
    import xml.etree.ElementTree as ET

    root = ET.parse(scene_file).getroot()
    for b in root.findall("bsdf"):
        if b.get("id") == "object_bsdf":
            return ET.tostring(b, encoding="unicode")
    raise SystemExit(f"{scene_file}: no <bsdf id=object_bsdf>")


def write_obj(path, mesh, mi):
    """The mesh in world space: v, vt (v flipped) and vn, faces v/vt/vn."""
    import numpy as np

    params = mi.traverse(mesh)
    p = np.array(params["vertex_positions"]).reshape(-1, 3)
    n = np.array(params["vertex_normals"]).reshape(-1, 3)
    uv = np.array(params["vertex_texcoords"]).reshape(-1, 2)
    f = np.array(params["faces"]).reshape(-1, 3) + 1
    with open(path, "w") as out:
        out.write("# written by benchmarks/mitsuba_matpreview.py from a Mitsuba 3 mesh\n")
        out.writelines(f"v {x:.9g} {y:.9g} {z:.9g}\n" for x, y, z in p)
        out.writelines(f"vt {u:.9g} {1.0 - v:.9g}\n" for u, v in uv)
        out.writelines(f"vn {x:.9g} {y:.9g} {z:.9g}\n" for x, y, z in n)
        out.writelines(f"f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}\n" for a, b, c in f)


FLAT = """<scene version="3.0.0">
  <integrator type="path"/>
  <sensor type="perspective">
    <string name="fov_axis" value="smaller"/>
    <float name="fov" value="28.8415"/>
    <transform name="to_world">
      <lookat target="3.04072, -2.85176, 2.80939" origin="3.69558, -3.46243, 3.25463" up="-0.317366, 0.312466, 0.895346"/>
    </transform>
    <sampler type="independent"><integer name="sample_count" value="{spp}"/></sampler>
    <film type="hdrfilm">
      <integer name="width" value="{width}"/>
      <integer name="height" value="{height}"/>
      <rfilter type="gaussian"/>
    </film>
  </sensor>
  <emitter type="envmap">
    <string name="filename" value="{envmap}"/>
    <transform name="to_world">
      <rotate y="1" angle="-180"/>
      <matrix value="-0.224951 -0.000001 -0.974370 0.000000 -0.974370 0.000000 0.224951 0.000000 0.000000 1.000000 -0.000001 8.870000 0.000000 0.000000 0.000000 1.000000 "/>
    </transform>
    <float name="scale" value="3"/>
  </emitter>
  {bsdf}
  <bsdf type="diffuse" id="diffmat"><rgb name="reflectance" value="0.18 0.18 0.18"/></bsdf>
  <bsdf type="diffuse" id="planemat">
    <texture type="checkerboard" name="reflectance">
      <rgb name="color0" value="0.2"/>
      <rgb name="color1" value="0.4"/>
      <transform name="to_uv"><scale x="8" y="8"/></transform>
    </texture>
  </bsdf>
  <shape type="obj" id="object"><string name="filename" value="object.obj"/><ref id="object_bsdf"/></shape>
  <shape type="obj" id="interior"><string name="filename" value="interior.obj"/><ref id="diffmat"/></shape>
  <shape type="obj" id="plane"><string name="filename" value="plane.obj"/><ref id="planemat"/></shape>
</scene>
"""


def flatten(args, name, mi):
    """Writes DIR/NAME/scene.xml and its three OBJ files."""
    scenes = os.path.join(args.data, "docs", "scenes")
    out = os.path.join(args.out, name)
    os.makedirs(out, exist_ok=True)
    scene = mi.load_file(os.path.join(scenes, name + ".xml"))
    by_index = {}
    for shape in scene.shapes():
        # Shapes in file order: object (index 2), interior (1), plane (0).
        count = shape.face_count()
        by_index[count] = shape
    names = {"object": max(by_index), "plane": min(by_index)}
    names["interior"] = sorted(by_index)[1]
    for label, count in names.items():
        write_obj(os.path.join(out, label + ".obj"), by_index[count], mi)
    width, height = 960 // args.scale, 720 // args.scale
    envmap = os.path.abspath(os.path.join(args.data, "common", "textures", "museum.exr"))
    text = FLAT.format(
        spp=args.spp, width=width, height=height, envmap=envmap, bsdf=bsdf_xml(os.path.join(scenes, name + ".xml"))
    )
    with open(os.path.join(out, "scene.xml"), "w") as f:
        f.write(text)


def render_mitsuba(args, name, mi):
    out = os.path.join(args.out, name)
    start = time.time()
    scene = mi.load_file(os.path.join(out, "scene.xml"))
    image = mi.render(scene, spp=args.spp, seed=1)
    mi.Bitmap(image).write(os.path.join(out, "mitsuba.exr"))
    log(name, "mitsuba", time.time() - start)
    if args.check_original:
        original = mi.load_file(
            os.path.join(args.data, "docs", "scenes", name + ".xml"),
            spp=args.spp,
        )
        sensor = original.sensors()[0]
        params = mi.traverse(sensor)
        params["film.size"] = [960 // args.scale, 720 // args.scale]
        params.update()
        image = mi.render(original, spp=args.spp, seed=2)
        mi.Bitmap(image).write(os.path.join(out, "mitsuba_original.exr"))


def render_noise(args, name, mi):
    out = os.path.join(args.out, name)
    scene = mi.load_file(os.path.join(out, "scene.xml"))
    image = mi.render(scene, spp=args.spp, seed=2)
    mi.Bitmap(image).write(os.path.join(out, "mitsuba_seed2.exr"))


def render_radiant(args, name):
    out = os.path.join(args.out, name)
    start = time.time()
    cmd = [args.radiant, "render", os.path.join(out, "scene.xml"), "--output", os.path.join(out, "radiant.exr"), "--quiet"]
    subprocess.run(cmd, check=True)
    log(name, "radiant", time.time() - start)


def log(name, what, seconds):
    print(json.dumps({"scene": name, "renderer": what, "seconds": round(seconds, 1)}), file=sys.stderr)


def read_exr(path, mi):
    import numpy as np

    return np.array(mi.Bitmap(path).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, False))


def downsample(image, k):
    h, w = image.shape[0] // k * k, image.shape[1] // k * k
    return image[:h, :w].reshape(h // k, k, w // k, k, -1).mean(axis=(1, 3))


def compare(args, name, mi, reference="mitsuba.exr", candidate="radiant.exr"):
    import numpy as np

    out = os.path.join(args.out, name)
    k = args.down // args.scale
    m = downsample(read_exr(os.path.join(out, reference), mi), k).mean(axis=2)
    r = downsample(read_exr(os.path.join(out, candidate), mi), k).mean(axis=2)
    rel = np.abs(r - m) / np.maximum(m, 1e-6)
    return {
        "median": float(np.median(rel)),
        "p95": float(np.percentile(rel, 95)),
        "mean_ratio": float(r.mean() / m.mean()),
        "pixels": int(rel.size),
    }


def main():
    args = parse_args()
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    steps = args.steps.split(",")
    names = args.scenes or [n for _, n in SCENES]
    rows = []
    for name in names:
        if "flatten" in steps:
            flatten(args, name, mi)
        if "mitsuba" in steps:
            render_mitsuba(args, name, mi)
        if "noise" in steps:
            render_noise(args, name, mi)
        if "radiant" in steps:
            render_radiant(args, name)
        if "compare" in steps:
            row = {"scene": name, **compare(args, name, mi)}
            if args.check_original:
                row["flattening"] = compare(args, name, mi, "mitsuba_original.exr")
            if os.path.exists(os.path.join(args.out, name, "mitsuba_seed2.exr")):
                row["noise"] = compare(args, name, mi, candidate="mitsuba_seed2.exr")
            rows.append(row)
            print(json.dumps(row), flush=True)
    if rows:
        label = dict((n, l) for l, n in SCENES)
        print("\n| BSDF | scene | median | 95th percentile | mean ratio radiant / Mitsuba | Mitsuba vs Mitsuba (median / p95) | pass |")
        print("|---|---|---|---|---|---|---|")
        for r in rows:
            ok = r["median"] < 0.02 and r["p95"] < 0.08
            noise = r.get("noise")
            floor = f"{100 * noise['median']:.2f} % / {100 * noise['p95']:.2f} %" if noise else "-"
            print(
                f"| {label.get(r['scene'], r['scene'])} | {r['scene']} | {100 * r['median']:.2f} % | "
                f"{100 * r['p95']:.2f} % | {r['mean_ratio']:.4f} | {floor} | {'yes' if ok else 'no'} |"
            )


if __name__ == "__main__":
    main()
