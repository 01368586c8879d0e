"""A planner written in Python, measured by the same comparison as the built-in ones: the
paper's RRT with continuous random controls only (nearest node, one random control, one step).

    python examples/python/random_controls.py [OUT_DIR] [TRIALS]
"""
import sys

import numpy as np
import rrt_control


class RandomControls(rrt_control.Planner):
    name = "py-random"
    settings = {"stop_at_first": True}  # as `paper` in problems/oscillator.toml
    experiments = ["single"]  # the experiments that run it (default: all)

    def start(self, problem, x0):
        self.problem = problem
        return rrt_control.Tree(x0)

    def step(self, tree, rng):
        p = self.problem
        near = tree.nearest(rng.uniform(p.state_min, p.state_max))
        u = rng.uniform(p.u_min, p.u_max)
        child = p.extend(tree.state(near), u, tree.cost(near))  # None: left the box
        if child is None:
            return None
        node = tree.add(near, child[0], u, child[1])
        if np.linalg.norm(child[0] - p.goal) <= p.goal_tol:
            return ("improved", node)  # stop_at_first: the first path ends the run
        return None


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "reports/random_controls"
    trials = int(sys.argv[2]) if len(sys.argv) > 2 else None
    result = rrt_control.compare("oscillator", out=out, trials=trials, extra_planners=[RandomControls()])
    single = next(e for e in result.summary["experiments"] if e["name"] == "single")
    print(result, next(p for p in single["planners"] if p["summary"]["planner"] == "py-random"))
