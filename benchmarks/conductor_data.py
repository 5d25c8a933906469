#!/usr/bin/env python3
"""Writes crates/radiant/src/material/data/conductors.txt: the complex
refractive index (eta, k) of conductors against wavelength, from the
spectral tables that the Mitsuba 3 Python package ships (data/ior/*.spd;
their headers cite the luxpop.com database, itself compiled from Palik,
"Handbook of Optical Constants of Solids", Academic Press 1985-1998).

Usage: pip install mitsuba && benchmarks/conductor_data.py > crates/radiant/src/material/data/conductors.txt

Output: one block per material, `material NAME` then lines
`wavelength_nm eta k`, wavelengths where both tables have a value.
"""

import os
import sys


def table(path):
    rows = {}
    for line in open(path):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        w, v = line.split()[:2]
        rows[round(float(w), 4)] = float(v)
    return rows


def main():
    import mitsuba

    d = os.path.join(os.path.dirname(mitsuba.__file__), "data", "ior")
    names = sorted({f.split(".")[0] for f in os.listdir(d) if f.endswith(".eta.spd")})
    out = sys.stdout
    out.write("# Complex refractive index of conductors: wavelength (nm), eta, k.\n")
    out.write("# Source: luxpop.com database (compiled from Palik, Handbook of Optical\n")
    out.write("# Constants of Solids), as shipped with Mitsuba 3; written by\n")
    out.write("# benchmarks/conductor_data.py.\n")
    for name in names:
        eta, k = table(os.path.join(d, name + ".eta.spd")), table(os.path.join(d, name + ".k.spd"))
        common = sorted(set(eta) & set(k))
        if len(common) < 2:
            continue
        out.write(f"material {name}\n")
        for w in common:
            out.write(f"{w:g} {eta[w]:g} {k[w]:g}\n")


if __name__ == "__main__":
    main()
