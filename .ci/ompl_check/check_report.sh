#!/usr/bin/env bash
# OMPL's own reader against a report folder written by `rrt-control compare` (or `sweep`,
# `merge`): the folder's <problem>.*.log through ompl_benchmark_statistics, that database
# against the folder's <problem>.db, and both against its trials.csv row by row.
#
#   check_report.sh REPORT_DIR [PROBLEM_NAME]     (default name: the folder's .db file stem)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
dir="${1:?usage: check_report.sh REPORT_DIR [PROBLEM_NAME]}"
if [[ $# -ge 2 ]]; then
  name="$2"
else
  dbs=("$dir"/*.db)
  [[ ${#dbs[@]} -eq 1 && -f "${dbs[0]}" ]] ||
    { echo "error: $dir must hold exactly one .db file (or give the problem name)" >&2; exit 2; }
  name="$(basename "${dbs[0]}" .db)"
fi
logs=("$dir/$name".*.log)
[[ -f "${logs[0]}" ]] || { echo "error: no $dir/$name.*.log" >&2; exit 1; }
# trials.csv columns named differently from the runs columns; the rest match by name
# (plan_seconds is rounded to microseconds in the CSV, so `time` is not compared).
exec bash "$here/check.sh" "$dir/$name.db" "$dir/trials.csv" "${logs[@]}" -- \
  --experiment-prefix "$name." \
  --map success=solved --map tree_nodes=graph_states --map best_steps=steps
