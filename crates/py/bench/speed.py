"""The Python call overhead, measured (issue 22):

1. `Problem.plan` of 1000 iterations from Python against the same plan timed inside Rust (the
   `seconds` of the plan, which `rrt-control run --json` prints too): the paper's planner
   without stop_at_first (problems/oscillator.toml's `paper` table, max_iter = 1000),
   so every call runs exactly 1000 iterations;
2. a Python planner's cost per iteration (examples/python/random_controls.py's planner, run
   for 1000 iterations without stopping at the first solution) against the built-in one's.

    python crates/py/bench/speed.py [REPEATS]      (from the repository root)
"""

import importlib.util
import statistics
import sys
import tempfile
import time
from pathlib import Path

import rrt_control

root = Path(__file__).resolve().parents[3]
repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 200
text = (root / "problems" / "oscillator.toml").read_text()
# The file's `paper` table, running all of max_iter = 1000 (no stop at the first solution).
table = '[planners.paper]\nalgorithm = "paper"\nprob_contr = 0.5\n'
assert table + "stop_at_first = true\n" in text
text = text.replace(table + "stop_at_first = true\n", table, 1)
with tempfile.TemporaryDirectory() as d:
    path = Path(d) / "oscillator_1000.toml"
    path.write_text(text)
    problem = rrt_control.load(str(path))

    def run(planner, n):
        walls, inner = [], []
        for seed in range(n):
            t = time.perf_counter()
            plan = problem.plan(planner, seed=seed, iterations=1000)
            walls.append(time.perf_counter() - t)
            inner.append(plan.seconds)
            assert plan.iterations == 1000, plan
        return statistics.median(walls), statistics.median(inner), plan

    run("paper", 20)  # warm up
    wall, inner, plan = run("paper", repeats)
    print(f"paper, 1000 iterations ({plan.tree_states.shape[0]} nodes), median of {repeats}:")
    print(f"  Problem.plan from Python   {wall * 1e3:8.3f} ms")
    print(f"  the plan inside Rust       {inner * 1e3:8.3f} ms  (Plan.seconds = run --json's seconds)")
    print(f"  Python call overhead       {(wall - inner) * 1e3:8.3f} ms  ({wall / inner:.2f}x)")

    spec = importlib.util.spec_from_file_location("rc", root / "examples" / "python" / "random_controls.py")
    rc = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(rc)

    class RandomControls1000(rc.RandomControls):
        settings = {}  # run all 1000 iterations

        def step(self, tree, rng):
            super().step(tree, rng)  # keeps growing: improvements are not reported

    n = max(repeats // 10, 5)
    wall_py, inner_py, plan_py = run(RandomControls1000(), n)
    print(f"a Python planner (random_controls.py), 1000 iterations, median of {n}:")
    print(f"  per iteration              {inner_py / 1000 * 1e6:8.2f} us  "
          f"(the paper planner in Rust: {inner / 1000 * 1e6:.2f} us, {inner_py / inner:.0f}x)")
