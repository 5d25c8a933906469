#!/usr/bin/env bash
# Joins the N parts written by shard.sbatch into what one machine would
# have written (bit for bit). Queued by submit.sh with
# --dependency=afterok:<array job>, so it runs once every shard succeeded.
#
# Environment: RADIANT_SHARDS, RADIANT_PARTS (as for shard.sbatch),
# RADIANT_OUTPUT (the merged file: F.npz / F.csv ..., a cache directory
# for heat, an image name for render), RADIANT (the binary).
#SBATCH --job-name=radiant-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=radiant-merge-%j.out
set -euo pipefail
: "${RADIANT_SHARDS:?set RADIANT_SHARDS to N}"
: "${RADIANT_OUTPUT:?set RADIANT_OUTPUT to the merged output}"
parts="${RADIANT_PARTS:-parts}"
files=()
for ((k = 0; k < RADIANT_SHARDS; k++)); do files+=("$parts/part-$k.rsh"); done
exec "${RADIANT:-radiant}" merge "${files[@]}" -o "$RADIANT_OUTPUT"
