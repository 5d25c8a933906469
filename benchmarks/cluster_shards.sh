#!/usr/bin/env bash
# The measurements of docs/BENCHMARKS-cluster.md (one shard of a large
# sparse case, 1 vs 2 local processes). Usage:
#   benchmarks/cluster_shards.sh target/release/radiant bunny.ply teapot.obj
# (meshes not in the repository: the Stanford bunny of mitsuba-data,
# common/meshes/bunny.ply, and the Utah teapot of common-3d-test-models).
set -euo pipefail
R="$1"; BUNNY="$2"; TEAPOT="$3"
mkdir -p /tmp/radiant-cluster-bench && cd /tmp/radiant-cluster-bench
t() { /usr/bin/time -f "%e s wall, %U s user, %S s sys, %M KiB max RSS" "$@"; }
echo "## uptime: $(uptime)"
for spec in "$TEAPOT 0/8" "$BUNNY 0/64"; do
  set -- $spec
  echo "## one shard: $1 --shard $2 (threads 1)"
  t "$R" viewfactors "$1" --surfaces faces --threshold 1e-6 --shard "$2" --threads 1 -o one.rsh --json 2>&1 | grep -v '^{' | tail -2
  "$R" viewfactors "$1" --surfaces faces --threshold 1e-6 --shard "$2" --threads 1 -o one.rsh --json --quiet --shard-resume || true
  head -2 one.rsh | tail -1 | cut -c1-400; ls -l one.rsh
done
echo "## speedup on the teapot, whole matrix, 1 process vs 2 processes (threads 1 each), best of 2"
for rep in 1 2; do
  s=$(date +%s.%N); "$R" viewfactors "$TEAPOT" --surfaces faces --threshold 1e-6 --shard 0/1 --threads 1 -o p1-0.rsh -q; e=$(date +%s.%N)
  one=$(echo "$e - $s" | bc)
  s=$(date +%s.%N)
  "$R" viewfactors "$TEAPOT" --surfaces faces --threshold 1e-6 --shard 0/2 --threads 1 -o p2-0.rsh -q &
  a=$!
  "$R" viewfactors "$TEAPOT" --surfaces faces --threshold 1e-6 --shard 1/2 --threads 1 -o p2-1.rsh -q &
  b=$!
  wait $a $b; e=$(date +%s.%N)
  two=$(echo "$e - $s" | bc)
  echo "rep $rep: 1 process $one s, 2 processes $two s, speedup $(echo "scale=3; $one / $two" | bc) (ideal 2); uptime $(uptime | sed 's/.*load/load/')"
done
s=$(date +%s.%N); "$R" merge p2-0.rsh p2-1.rsh -o merged.npz -q; e=$(date +%s.%N)
echo "merge of 2 parts: $(echo "$e - $s" | bc) s"
"$R" merge p1-0.rsh -o single1.npz -q
s=$(date +%s.%N); "$R" viewfactors "$TEAPOT" --surfaces faces --threshold 1e-6 -o single.npz -q --check-rows 0 --threads 1; e=$(date +%s.%N)
echo "plain single run (no shard, 1 thread, no check rows): $(echo "$e - $s" | bc) s"
cmp single.npz merged.npz && echo "teapot: merged (2 shards) == single run, byte for byte"
cmp single.npz single1.npz && echo "teapot: merged (1 shard) == single run, byte for byte"
echo "## uptime: $(uptime)"
