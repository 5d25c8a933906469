#!/usr/bin/env bash
# One shard of a sharded radiant run, as a Slurm job array: task I of the
# array computes shard I/N (SLURM_ARRAY_TASK_ID counts from 0, as --shard
# does). Submit it with submit.sh, which sets --array=0-(N-1) and queues
# the merge after it; or by hand:
#
#   sbatch --array=0-7 --export=ALL,RADIANT_SHARDS=8,RADIANT_PARTS=parts,RADIANT_ARGS="viewfactors mesh.obj" deploy/slurm/shard.sbatch
#
# Environment (passed with --export):
#   RADIANT_ARGS    the radiant command and its flags, without --shard/-o
#   RADIANT_SHARDS  N, the number of shards (the array's size)
#   RADIANT_PARTS   directory of the partial files (shared by all nodes)
#   RADIANT         the radiant binary (default: radiant on PATH)
# A task that is re-run (sbatch --array=3, or a requeue) skips its shard
# when its part is already there and verifies (--shard-resume).
#SBATCH --job-name=radiant-shard
#SBATCH --cpus-per-task=1
#SBATCH --output=radiant-shard-%A_%a.out
set -euo pipefail
: "${RADIANT_ARGS:?set RADIANT_ARGS to the radiant command, e.g. \"viewfactors mesh.obj\"}"
: "${RADIANT_SHARDS:?set RADIANT_SHARDS to N}"
: "${SLURM_ARRAY_TASK_ID:?submit this script as a job array (sbatch --array=0-N)}"
parts="${RADIANT_PARTS:-parts}"
mkdir -p "$parts"
# shellcheck disable=SC2086 # RADIANT_ARGS is a word list on purpose
exec "${RADIANT:-radiant}" $RADIANT_ARGS \
  --shard "$SLURM_ARRAY_TASK_ID/$RADIANT_SHARDS" --shard-resume \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet \
  -o "$parts/part-$SLURM_ARRAY_TASK_ID.rsh"
