#!/usr/bin/env bash
# A real Slurm test of the sharded runs: installs Slurm and munge from
# Debian's packages when missing, starts a one-node cluster on this
# machine (munged, slurmctld, slurmd; no cgroups, no accounting), submits
# deploy/slurm/submit.sh's job array and dependent merge for a view-factor
# matrix, a heat factor cache and a render, waits for the queue to drain
# (bounded), and compares each merged output with a single run (cmp).
# The daemons are stopped on exit, whatever happens.
#
#   .ci/slurm_test.sh [path/to/radiant]     (default target/release/radiant)
set -euo pipefail
cd "$(dirname "$0")/.."
radiant="$(realpath "${1:-target/release/radiant}")"
[ -x "$radiant" ] || { echo "no radiant binary at $radiant (cargo build --release)" >&2; exit 1; }
timeout_s="${SLURM_TEST_TIMEOUT:-240}"

sudo=""; [ "$(id -u)" -ne 0 ] && sudo=sudo
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  echo "== installing slurm-wlm and munge"
  $sudo apt-get update -qq
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi

work="$(mktemp -d /tmp/radiant-slurm.XXXXXX)"
chmod 755 "$work"
host="$(hostname -s)"
pids=()
stop() {
  local rc=$?
  for pidfile in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munged.pid"; do
    if [ -s "$pidfile" ]; then
      $sudo kill "$(cat "$pidfile")" 2>/dev/null || true
    fi
  done
  sleep 1
  if [ $rc -ne 0 ]; then
    echo "== slurm test failed (exit $rc); logs:" >&2
    tail -n 20 "$work"/*.log "$work"/jobs/*.out 2>/dev/null >&2 || true
  fi
  rm -rf "$work"
  exit $rc
}
trap stop EXIT

echo "== one-node cluster in $work (node $host, 2 CPUs)"
mkdir -p "$work/state" "$work/spool" "$work/munge" "$work/jobs"
# munge: a private key and socket, so nothing of the machine's is touched.
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 700 "$work/munge"; chmod 400 "$work/munge/munge.key"
socket="$work/munge/munge.socket"
$sudo munged --force --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munge/seed"
conf="$work/slurm.conf"
cat >"$conf" <<CONF
ClusterName=radiantci
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$conf"
$sudo env SLURM_CONF="$conf" slurmctld -f "$conf"
$sudo env SLURM_CONF="$conf" slurmd -f "$conf"
for _ in $(seq 60); do
  sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)' && break
  sleep 1
done
sinfo -h -o '%T' | grep -qE '^(idle|mixed|allocated)' || { echo "the node did not come up: $(sinfo 2>&1)" >&2; exit 1; }
echo "node up: $(sinfo -h -o '%P %D %T %c')"

cd "$work/jobs"
export RADIANT="$radiant"
case_file="$OLDPWD/crates/radiant-cli/tests/fixtures/box.toml"
vf=(viewfactors --builtin geometry2 --subdivide 3 --method exact)
heat=(heat "$case_file" --subdivide 3)
render=(render --width 32 --height 24 --spp 8 --max-depth 4)

echo "== submitting: view factors (3 shards), heat cache (2), render (3)"
RADIANT_PARTS=vf-parts "$OLDPWD/deploy/slurm/submit.sh" 3 vf-merged.npy "${vf[@]}"
RADIANT_PARTS=heat-parts "$OLDPWD/deploy/slurm/submit.sh" 2 heat-cache "${heat[@]}"
RADIANT_PARTS=render-parts "$OLDPWD/deploy/slurm/submit.sh" 3 render-merged "${render[@]}"

echo "== single runs for comparison (outside Slurm)"
"$radiant" "${vf[@]}" -o vf-single.npy --quiet
"$radiant" "${heat[@]}" --cache heat-single-cache -o heat-single.csv --quiet
"$radiant" "${render[@]}" -o render-single --quiet

echo "== waiting for the queue to drain (at most ${timeout_s} s)"
waited=0
while [ -n "$(squeue -h -o %i)" ]; do
  if [ $waited -ge "$timeout_s" ]; then
    echo "timed out after ${timeout_s} s; queue:" >&2
    squeue >&2
    exit 1
  fi
  sleep 2; waited=$((waited + 2))
done
echo "queue empty after ${waited} s"
failed=$(scontrol show job 2>/dev/null | grep -o 'JobState=[A-Z_]*' | grep -vc 'JobState=COMPLETED' || true)
if [ "$failed" != "0" ]; then
  echo "$failed jobs did not complete:" >&2
  scontrol show job | grep -E 'JobId|JobState' >&2
  exit 1
fi

echo "== merged (through Slurm) against single runs"
cmp vf-single.npy vf-merged.npy
cmp vf-single.names.txt vf-merged.names.txt
single_cache=(heat-single-cache/*.bin)
cmp "${single_cache[0]}" "heat-cache/$(basename "${single_cache[0]}")"
"$radiant" "${heat[@]}" --cache heat-cache -o heat-merged.csv --quiet
cmp heat-single.csv heat-merged.csv
cmp render-single.exr render-merged.exr
cmp render-single.png render-merged.png
echo "slurm test: merged == single, byte for byte, for the view factors, the heat cache (and its results) and the render"
