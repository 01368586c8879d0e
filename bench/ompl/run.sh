#!/usr/bin/env bash
# OMPL's control::RRT and control::SST against the project's planners on the paper's
# oscillator and on the forest (problems/double_integrator_2d_forest.toml), measured side by
# side in one run; prints the project/OMPL time ratios.
#
#   bench/ompl/run.sh [ROUNDS] [--update]     (default 3; `just bench-ompl`)
#
# With --update the ratio table also replaces the `<!-- ompl-ratios -->` region of docs/src/ompl.md.
#
# Installs Debian's libompl-dev if it is missing (apt-get; 1.5.2 on bookworm), builds
# bench/ompl/oscillator.cpp and bench/ompl/forest.cpp with g++ -O2 against it and the project's
# side (crates/planners/examples/peer_oscillator.rs and peer_forest.rs) with cargo --release,
# then runs every case ROUNDS times, alternating OMPL and the project (the order flips each
# round), and reports per case the best per-run on-CPU and wall times of each side over all
# rounds and their ratios. Both sides are single-threaded; on a shared machine trust the
# on-CPU column.
#
# Cases (planner propagator iterations repeats-per-process): on the oscillator, RRT at 10^3,
# 10^5, 10^6 iterations and SST at 10^4 and 10^5 with the exact zero-order-hold step; RRT at
# 10^5 with RK4 (OMPL's ODEBasicSolver, boost::odeint runge_kutta4, one step of dt; the
# project's rk4 with one step). `wall`: the exact step among oscillator_obstacle's box, checked
# at 4 instants per step on both sides. `forest`: the planar double integrator among the
# forest's five rectangles, the exact step of dt = 1 checked at its 8 instants per step on
# both sides (OMPL: propagation step dt/8, a control held for exactly 8, the state box at the
# knots only), RRT and SST (the file's radii 1.0 and 0.3) at 10^4 and 10^5 iterations; each
# forest line also gives the last run's rejections (rejected_box, rejected_collision). Set
# CASES to run others, e.g. CASES="rrt exact 1000 50".
#
# `forest_ompl verdicts FILE` replays the steps of `peer_forest verdicts N` through OMPL's
# propagateWhileValid and counts those where the two sides' validity differs (0 expected).
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
rounds=${1:-3}
update=()
[ "${2:-}" = "--update" ] && update=(--update "$root/docs/src/ompl.md")
target=${CARGO_TARGET_DIR:-$root/target}
out="$target/ompl"
mkdir -p "$out"

if ! dpkg -s libompl-dev >/dev/null 2>&1; then
    echo "installing libompl-dev (apt-get)" >&2
    sudo_cmd=""
    [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
    $sudo_cmd apt-get install -y libompl-dev >&2
fi
ompl_version=$(dpkg-query -W -f='${Version}' libompl-dev)
ompl_include=$(ls -d /usr/include/ompl-* | sort -V | tail -n 1)

for scene in oscillator forest; do
    g++ -O2 -std=c++17 -I"$ompl_include" -I/usr/include/eigen3 \
        "$root/bench/ompl/$scene.cpp" -lompl -o "$out/${scene}_ompl"
done
(cd "$root" && cargo build --release --quiet -p planners --example peer_oscillator --example peer_forest)

default_cases="rrt exact 1000 50
rrt exact 100000 3
rrt exact 1000000 1
sst exact 10000 5
sst exact 100000 1
rrt rk4 100000 3
rrt wall 100000 3
sst wall 100000 1
rrt forest 10000 10
rrt forest 100000 3
sst forest 10000 5
sst forest 100000 1"
cases=${CASES:-$default_cases}

log=$(mktemp)
trap 'rm -f "$log"' EXIT
machine="$(nproc) cores (\`nproc\`), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
build="libompl-dev $ompl_version (g++ $(g++ -dumpfullversion) -O2), $(rustc --version | cut -d' ' -f1-2) --release"
started=$(date -u +%Y-%m-%dT%H:%MZ)
echo "# $started, $machine; $build" >&2
for round in $(seq 1 "$rounds"); do
    echo "# round $round of $rounds, load $(cut -d' ' -f1-3 /proc/loadavg)" >&2
    while read -r planner propagator iterations repeats; do
        [ -z "$planner" ] && continue
        if [ $((round % 2)) -eq 1 ]; then order="ompl project"; else order="project ompl"; fi
        scene=oscillator
        [ "$propagator" = forest ] && scene=forest
        for side in $order; do
            bin="$out/${scene}_ompl"
            [ "$side" = project ] && bin="$target/release/examples/peer_$scene"
            line=$("$bin" "$planner" "$propagator" "$iterations" "$repeats")
            echo "$line load=$(cut -d' ' -f1 /proc/loadavg)" | tee -a "$log" >&2
        done
    done <<<"$cases"
done

python3 "$root/bench/ompl/ratios.py" "$log" "${update[@]}" \
    --note "\`bench/ompl/run.sh $rounds\`, $started, $machine; $build; best of $rounds alternating rounds."
