"""Planners written in Python: run through plan and compare like the built-in ones, their
trials in trials.csv, summary.json and the recording; their exceptions raised as raised."""

import csv
import importlib.util
import json
import subprocess
import traceback

import numpy as np
import pytest

import rrt_control
from conftest import ROOT


def example_planner():
    spec = importlib.util.spec_from_file_location(
        "random_controls", ROOT / "examples" / "python" / "random_controls.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.RandomControls()


def rows(report, planner):
    with open(report / "trials.csv", newline="") as f:
        return [r for r in csv.DictReader(f) if r["planner"] == planner]


def test_a_python_planner_is_compared_like_a_built_in_one(tmp_path, rerun_cmd):
    out = tmp_path / "osc"
    result = rrt_control.compare("oscillator", out=out, trials=6, extra_planners=[example_planner()])
    mine = rows(out, "py-random")
    assert len(mine) == 6 and {r["experiment"] for r in mine} == {"single"}
    assert len(rows(out, "paper")) == 12  # single and random_starts, beside it
    single = next(e for e in result.summary["experiments"] if e["name"] == "single")
    entry = next(p for p in single["planners"] if p["summary"]["planner"] == "py-random")
    assert entry["summary"]["success"]["trials"] == 6
    solved = [r for r in mine if r["success"] == "true"]
    assert len(solved) == entry["summary"]["success"]["successes"] >= 1
    # Gapped like a built-in planner: the QP at the path's own N is a lower bound.
    assert entry["gaps"]["ratio_own"]["min"] >= 0.999999
    # The DataFrame (pandas is installed in CI) holds the same rows.
    t = result.trials
    assert int((t["planner"] == "py-random").sum()) == 6
    # The recording draws its tree and best path beside the built-in planners'.
    text = subprocess.run(
        [rerun_cmd, "rrd", "print", str(out / "oscillator.rrd")], capture_output=True, text=True, check=True
    ).stdout
    assert "py-random" in text and "paper-c2f" in text
    # A trial of compare is plan() at the trial's seed: the same numbers.
    planner = example_planner()
    problem = rrt_control.load("oscillator")
    for r in mine[:3]:
        plan = problem.plan(planner, seed=int(r["seed"]))
        assert plan.iterations == int(r["iterations"])
        if plan.solved:
            assert plan.cost == float(r["best_cost"]) and plan.steps == int(r["best_steps"])
            assert np.linalg.norm(plan.path_states[-1] - problem.goal) <= problem.goal_tol


class Boom(Exception):
    pass


class Exploding(rrt_control.Planner):
    name = "exploding"
    experiments = ["single"]

    def start(self, problem, x0):
        return rrt_control.Tree(x0)

    def step(self, tree, rng):
        if len(tree) >= 5:
            raise Boom("planner blew up at 5 nodes")
        tree.add(0, tree.state(0) + 0.01, [0.5], 0.01)


def report_state(out):
    return {p.name: p.read_bytes() for p in sorted(out.iterdir()) if p.suffix in {".json", ".csv", ".md"}}


def test_an_exception_in_a_python_planner_surfaces_with_its_traceback(tmp_path):
    out = tmp_path / "osc"
    rrt_control.compare("oscillator", out=out, trials=2, rrd=False, planners=["paper"])
    before = report_state(out)
    with pytest.raises(Boom, match="blew up at 5 nodes") as e:
        rrt_control.compare("oscillator", out=out, trials=3, rrd=False, extra_planners=[Exploding()])
    frames = [f.name for f in traceback.extract_tb(e.value.__traceback__)]
    assert "step" in frames, frames
    assert report_state(out) == before  # the old report is whole
    assert sorted(p.name for p in tmp_path.iterdir()) == ["osc"]  # no staging folder or lock left
    with pytest.raises(Boom):
        rrt_control.load("oscillator").plan(Exploding(), seed=1)
    # The next comparison runs normally.
    rrt_control.compare("oscillator", out=out, trials=2, rrd=False, planners=["paper"])


class BadAnswer(Exploding):
    name = "bad-answer"

    def step(self, tree, rng):
        node = tree.add(0, tree.state(0) + 0.01, [0.5], 0.01)
        return ("improved", node)  # not in the goal ball


def test_malformed_planners_are_refused_with_a_reason():
    problem = rrt_control.load("oscillator")
    with pytest.raises(ValueError, match="is not in the goal ball"):
        problem.plan(BadAnswer(), seed=1)

    class NoTree(Exploding):
        name = "no-tree"

        def start(self, problem, x0):
            return 42

    with pytest.raises(TypeError, match="must return an rrt_control.Tree"):
        problem.plan(NoTree())

    class WrongRoot(Exploding):
        name = "wrong-root"

        def start(self, problem, x0):
            return rrt_control.Tree([1.0, 1.0])

    with pytest.raises(ValueError, match="rooted at x0"):
        problem.plan(WrongRoot())

    class BadSettings(Exploding):
        name = "bad-settings"
        settings = {"max_iterz": 10}

    with pytest.raises(rrt_control.ProblemError, match="planners.bad-settings"):
        problem.plan(BadSettings())


def test_tree():
    t = rrt_control.Tree(np.array([0.0, 1.0]))
    assert len(t) == 1 and t.parent(0) == -1 and t.cost(0) == 0.0
    i = t.add(0, [0.5, 1.0], [2.0], 0.2)
    j = t.add(i, [0.7, 1.1], [1.0], 0.25)
    assert (i, j) == (1, 2) and t.parents.tolist() == [-1, 0, 1]
    assert t.states.shape == (3, 2) and t.controls.tolist() == [[0.0], [2.0], [1.0]]
    assert t.nearest([0.69, 1.0]) == 2 and t.state(-1).tolist() == [0.7, 1.1]
    with pytest.raises(IndexError):
        t.add(7, [0.0, 0.0], [0.0], 0.0)
    with pytest.raises(ValueError, match="state: must have 2 entries"):
        t.add(0, [0.0], [0.0], 0.0)
    with pytest.raises(ValueError, match="control: must have 1 entries"):
        t.add(0, [0.0, 0.0], [0.0, 1.0], 0.0)
