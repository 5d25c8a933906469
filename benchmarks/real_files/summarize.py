#!/usr/bin/env python3
"""Counts of run.sh results (load and render non-black), by format.

usage: summarize.py TAG [TAG...]   (reads /tmp/real/result_TAG.tsv; later
tags replace earlier rows of the same file). Include fragments (files under
a `fragments/` folder, not scenes on their own) and Git LFS pointer files
are left out of the counts.
"""
import collections
import sys

rows = {}
for tag in sys.argv[1:]:
    for line in open(f"/tmp/real/result_{tag}.tsv"):
        if line.strip():
            status, name = line.split("\t")[:2]
            rows[name] = status.split("_rc")[0]


def lfs(name):
    try:
        return open("/tmp/real/src/" + name[2:], "rb").read(40).startswith(b"version https://git-lfs")
    except OSError:
        return False


files = [f for f in rows if "/fragments/" not in f and not lfs(f)]
by = collections.defaultdict(collections.Counter)
for f in files:
    by[f.rsplit(".", 1)[1].lower()][rows[f]] += 1
    by["all"][rows[f]] += 1
print("| format | files | load | render non-black | black | error |\n|---|---|---|---|---|---|")
for ext in sorted(by, key=lambda e: (e == "all", e)):
    c = by[ext]
    n = sum(c.values())
    print(f"| {ext} | {n} | {n - c['error']} | {c['nonblack']} | {c['black']} | {c['error']} |")
