#!/usr/bin/env bash
# CI of the Python package (issue 22): the README's install command in a virtual environment,
# the pytest suite (crates/py/tests) and the tour notebook (examples/python/tour.ipynb,
# executed by nbclient).
#
#   .ci/python/check.sh [REPO_ROOT]
#
# The virtual environment with the third-party packages is kept under
# $HOME/.cache/rrt-control/, keyed by the Python version and the package list; the package
# itself is built from the checkout and re-installed every time. The extension is built by
# maturin into $CARGO_TARGET_DIR (default $HOME/.cache/rrt-control/target), release profile,
# with the same features as the CLI's build, so it reuses the CLI's compiled dependencies
# (Rerun among them) and only the extension crate itself is compiled.
set -euo pipefail
root="$(cd "${1:-$(dirname "$0")/../..}" && pwd)"
cd "$root"

cache="${HOME}/.cache/rrt-control"
mkdir -p "$cache"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$cache/target}"
export CARGO_INCREMENTAL=0

# The README's install command: the package plus what the tests and the notebook use.
packages="numpy pytest nbclient ipykernel matplotlib pandas"
python="${PYTHON:-python3}"
key="$("$python" -c 'import sys; print("%d.%d" % sys.version_info[:2])')-$(echo "$packages" | sha256sum | cut -c1-10)"
venv="$cache/py-venv-$key"
start=$SECONDS
if ! "$venv/bin/python" -c "import numpy, pytest, nbclient, ipykernel, matplotlib, pandas" 2>/dev/null; then
  rm -rf "$venv"
  "$python" -m venv "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check $packages
fi
echo "   (virtual environment $venv: $((SECONDS - start)) s)"

echo "-- the release CLI (the tests compare the package's numbers with it)"
start=$SECONDS
cargo build --release --locked --quiet
echo "   ($((SECONDS - start)) s)"

echo "-- pip install ./crates/py (maturin, release profile, CARGO_TARGET_DIR=$CARGO_TARGET_DIR)"
start=$SECONDS
"$venv/bin/pip" uninstall --quiet --yes rrt_control 2>/dev/null || true
"$venv/bin/pip" install --quiet --disable-pip-version-check ./crates/py $packages
"$venv/bin/python" -c "import rrt_control; print('   rrt_control', rrt_control.__version__, 'from', rrt_control.__file__)"
echo "   ($((SECONDS - start)) s)"

echo "-- pytest crates/py/tests"
start=$SECONDS
export RRT_CONTROL_CLI="$CARGO_TARGET_DIR/release/rrt-control"
export RRT_CONTROL_RERUN="${RRT_CONTROL_RERUN:-$cache/rerun-venv-0.36.3/bin/rerun}"
"$venv/bin/python" -m pytest -q -p no:cacheprovider crates/py/tests
echo "   ($((SECONDS - start)) s)"

echo "-- the tour notebook (nbclient)"
start=$SECONDS
"$venv/bin/python" .ci/python/run_notebook.py examples/python/tour.ipynb
echo "   ($((SECONDS - start)) s)"
