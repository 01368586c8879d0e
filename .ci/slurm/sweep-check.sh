#!/usr/bin/env bash
# CI's Slurm step: a one-node cluster on this machine (start-cluster.sh), the shipped sweep
# as a 4-task job array with the merge as a dependent job (`rrt-control sweep --slurm 4
# --submit --wait`: sbatch submits the array, then the merge with --dependency=afterok and
# --wait), and the merged report checked against the unsharded run's (same_report.py) and
# by OMPL's own reader (../ompl_check/check_report.sh).
#
#   sweep-check.sh BINARY WORK_DIR
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
bin="${1:?usage: sweep-check.sh BINARY WORK_DIR}"
work="${2:?usage: sweep-check.sh BINARY WORK_DIR}"
grid=problems/grids/sst_oscillator_u2.toml
cd "$root"
mkdir -p "$work"

t0=$SECONDS
bash "$here/start-cluster.sh"
trap 'bash "$here/start-cluster.sh" --stop >/dev/null 2>&1 || true' EXIT
t1=$SECONDS

echo "-- the sweep, unsharded"
"$bin" sweep oscillator_u2 --grid "$grid" --out "$work/whole" --quiet | tail -1
t2=$SECONDS

echo "-- the sweep as a Slurm job array of 4 shards and a dependent merge"
# The error when no cluster is reachable must be clear (checked before the real submission).
if ! out="$(PATH=/nonexistent "$bin" sweep oscillator_u2 --grid "$grid" --out "$work/nosbatch" --slurm 4 --submit 2>&1)"; then
  grep -q "sbatch is not installed or not on PATH" <<<"$out" || { echo "unexpected error: $out" >&2; exit 1; }
else
  echo "error: --submit without sbatch succeeded" >&2
  exit 1
fi
"$bin" sweep oscillator_u2 --grid "$grid" --out "$work/slurm" --slurm 4 --submit --wait
t3=$SECONDS
for f in "$work/slurm.slurm/logs"/shard-*.out; do
  grep -h "^shard " "$f"
done
tail -1 "$work/slurm.slurm/logs/merge.out"

echo "-- the merged report against the unsharded one, and against OMPL's reader"
python3 "$here/same_report.py" "$work/whole" "$work/slurm"
bash "$root/.ci/ompl_check/check_report.sh" "$work/slurm" oscillator_u2 | tail -1
echo "slurm step: cluster $((t1 - t0)) s, unsharded sweep $((t2 - t1)) s, job array + merge $((t3 - t2)) s, total $((SECONDS - t0)) s"
