#!/bin/sh
# The incremental update against solves from scratch on cornell-slide
# (docs/BENCHMARKS-animation.md): the same 25 frames, the two modes
# interleaved, twice each, with the default row cache and with none.
# Prints one JSON summary line per run (without the per-frame list) and
# the CPU seconds of each run.
# Usage: sh benchmarks/animation_speedup.sh [path/to/radiant]
set -e
radiant=${1:-target/release/radiant}
out=$(mktemp -d)
for rep in 1 2; do
  for cache in 512 0; do
    for mode in "" --from-scratch; do
      /usr/bin/time -f "cpu %U user %S sys %e wall" "$radiant" animate --builtin cornell-slide \
        --frames 0..24 --fps 12 --cache-mib $cache $mode -q --json -o "$out/%02d.png" \
        | python3 -c "import json,sys; d=json.load(sys.stdin); d.pop('per_frame'); print('cache', $cache, json.dumps(d))"
    done
  done
done 2>&1
rm -rf "$out"
