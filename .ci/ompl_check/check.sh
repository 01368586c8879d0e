#!/usr/bin/env bash
# The real-client check of the OMPL export: OMPL's own reader (`ompl_benchmark_statistics`
# from the `ompl` package on PyPI, a prebuilt wheel, nothing to compile) turns our .log files
# into a database, and compare_dbs.py checks that database against ours table by table and
# row by row, and both against a CSV of the runs.
#
#   check.sh DB CSV LOG... [-- COMPARE_OPTIONS...]   e.g. -- --map success=solved
#   check.sh --sample        write the ompl_bench crate's sample (examples/sample.rs), check it
#
# The reader is installed once into a virtual environment, $OMPL_VENV or
# ~/.cache/rrt-control/ompl-venv, and reinstalled when its ompl version is not the pinned one.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
ompl_version="2.0.1"
venv="${OMPL_VENV:-${HOME}/.cache/rrt-control/ompl-venv}"

usage() {
  grep '^#   check.sh' "$0" | sed 's/^#   /usage: /' >&2
  exit 2
}

ensure_reader() {
  local check="import importlib.metadata as m, sys; sys.exit(m.version('ompl') != '$ompl_version')"
  if ! "$venv/bin/python" -c "$check" 2>/dev/null; then
    local start=$SECONDS
    echo "== installing ompl==$ompl_version into $venv"
    command -v python3 >/dev/null || { echo "error: python3 is needed" >&2; exit 1; }
    rm -rf "$venv"
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet --disable-pip-version-check "ompl==$ompl_version"
    echo "   ($((SECONDS - start)) s)"
  fi
  "$venv/bin/python" -c "from ompl.tools import readBenchmarkLog" ||
    { echo "error: ompl $ompl_version in $venv does not provide ompl.tools.readBenchmarkLog" >&2; exit 1; }
}

check() {
  local db="$1" csv="$2"
  shift 2
  local logs=() compare_options=()
  while (($#)); do
    if [[ "$1" == "--" ]]; then
      shift
      compare_options=("$@")
      break
    fi
    logs+=("$1")
    shift
  done
  ((${#logs[@]})) || usage
  echo "== OMPL's reader: ${#logs[@]} log(s) -> reference database"
  "$venv/bin/ompl_benchmark_statistics" -d "$work/reference.db" "${logs[@]}" >"$work/reader.out" ||
    { cat "$work/reader.out"; echo "error: OMPL's reader failed on the logs" >&2; exit 1; }
  grep -i "ignoring\|warn" "$work/reader.out" && { echo "error: the reader complained" >&2; exit 1; }
  echo "== compare $db with the reference, and both with $csv"
  "$venv/bin/python" "$here/compare_dbs.py" "$db" "$work/reference.db" --csv "$csv" \
    ${compare_options[@]+"${compare_options[@]}"}
}

start=$SECONDS
[[ "${1:-}" == "--sample" || $# -ge 3 ]] || usage
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
ensure_reader
if [[ "$1" == "--sample" ]]; then
  sample="$work/sample"
  echo "== writing the sample (cargo run -p ompl_bench --example sample)"
  (cd "$root" && cargo run --quiet --locked -p ompl_bench --example sample -- "$sample")
  check "$sample/sample.db" "$sample/sample.csv" "$sample"/*.log
else
  check "$@"
fi
echo "ompl check: ok ($((SECONDS - start)) s)"
