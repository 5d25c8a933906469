#!/usr/bin/env python3
"""Extract every present blob (a fetched mirror may lack some) of a mirrored repo's HEAD into /tmp/real/src/<name>/ (repos fetched to /work/.mirror first)."""
import subprocess, sys, os
for name in sys.argv[1:]:
    git = f"/work/.mirror/{name}/repo"
    out = f"/tmp/real/src/{name}"
    ls = subprocess.run(["git", "-C", git, "ls-tree", "-r", "-l", "HEAD"], capture_output=True, text=True).stdout
    ok = bad = 0
    for line in ls.splitlines():
        meta, path = line.split("\t", 1)
        mode, kind, sha, size = meta.split()
        if kind != "blob" or size in ("-", "BAD") or int(size) > 200_000_000:
            bad += 1; continue
        r = subprocess.run(["git", "-C", git, "cat-file", "blob", sha], capture_output=True)
        if r.returncode != 0:
            bad += 1; continue
        p = os.path.join(out, path); os.makedirs(os.path.dirname(p), exist_ok=True)
        open(p, "wb").write(r.stdout); ok += 1
    print(name, ok, "files,", bad, "missing")
