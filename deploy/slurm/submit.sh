#!/usr/bin/env bash
# Submits a sharded radiant run to Slurm: a job array of N shards and a
# merge job that waits for all of them (afterok), then prints both job ids.
#
#   deploy/slurm/submit.sh N OUTPUT radiant-args...
#   deploy/slurm/submit.sh 16 F.npz viewfactors big.obj --surfaces faces --threshold 1e-6
#   deploy/slurm/submit.sh 8 .vfcache heat furnace.toml --subdivide 8
#   deploy/slurm/submit.sh 8 box render --spp 1024 --width 1920 --height 1080
#
# Environment: RADIANT (binary, default radiant on PATH), RADIANT_PARTS
# (parts directory, default parts-<timestamp>), SBATCH_FLAGS (extra flags
# for both jobs, e.g. "--partition=long --time=02:00:00").
set -euo pipefail
if [ $# -lt 3 ]; then
  sed -n '2,12p' "$0" >&2
  exit 2
fi
n="$1"; output="$2"; shift 2
here="$(cd "$(dirname "$0")" && pwd)"
parts="${RADIANT_PARTS:-parts-$(date +%Y%m%d-%H%M%S)}"
export RADIANT_ARGS="$*" RADIANT_SHARDS="$n" RADIANT_PARTS="$parts" RADIANT_OUTPUT="$output"
export RADIANT="${RADIANT:-radiant}"
# shellcheck disable=SC2086 # SBATCH_FLAGS is a word list on purpose
array=$(sbatch --parsable ${SBATCH_FLAGS:-} --array="0-$((n - 1))" --export=ALL "$here/shard.sbatch")
array="${array%%;*}"
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_FLAGS:-} --dependency="afterok:$array" --export=ALL "$here/merge.sbatch")
merge="${merge%%;*}"
echo "shards: job array $array (0-$((n - 1))), parts in $parts"
echo "merge: job $merge (after all shards succeed) -> $output"
