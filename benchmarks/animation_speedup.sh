#!/bin/sh
# The incremental update against solves from scratch on cornell-slide
# (docs/BENCHMARKS-animation.md): the same 25 frames, the two modes
# interleaved, three times each, with the default row cache and with none.
# Prints one summary line per run (shots, whole hemi-cubes rasterised, the
# still patches re-shot through windowed hemi-cubes and the elements those
# drew) and the CPU seconds of each run.
# Usage: sh benchmarks/animation_speedup.sh [path/to/radiant]
set -e
radiant=${1:-target/release/radiant}
out=$(mktemp -d)
for rep in 1 2 3; do
  for cache in 512 0; do
    for mode in "" --from-scratch; do
      /usr/bin/time -f "cpu %U user %S sys %e wall" "$radiant" animate --builtin cornell-slide \
        --frames 0..24 --fps 12 --cache-mib $cache $mode -q --json -o "$out/%02d.png" \
        | python3 -c "import json,sys; d=json.load(sys.stdin); f=d.pop('per_frame'); print('cache', $cache, d['start'], 'shots', d['shots'], 'hemicubes', d['rows_rasterised'], 'windowed', sum(x['windowed_patches'] or 0 for x in f), 'drawn', sum(x['windowed_elements'] or 0 for x in f))"
    done
  done
done 2>&1
rm -rf "$out"
