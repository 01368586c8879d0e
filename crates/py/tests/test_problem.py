"""load, Problem, Plan and reference against the CLI: the same numbers, bit for bit."""

import numpy as np
import pytest

import rrt_control
from conftest import run_json


@pytest.fixture(scope="module")
def osc():
    return rrt_control.load("oscillator")


def test_problem_attributes(osc):
    assert osc.name == "oscillator"
    assert osc.state_names == ["x1", "x2"]
    assert osc.control_names == ["u"]
    assert osc.dt == 0.1 and osc.goal_tol == 0.1
    for a, want in [(osc.x0, [0, 0]), (osc.goal, [1, 1]), (osc.u_min, [-3]), (osc.u_max, [3])]:
        assert a.dtype == np.float64 and a.tolist() == want
    assert osc.planners == ["ao-rrt", "ao-rrt-ih", "paper", "paper-c2f", "paper-polished", "sst"]
    assert osc.is_valid([1.9, -1.9]) and not osc.is_valid([2.1, 0.0])


@pytest.mark.parametrize("planner,seed", [("paper", 7), ("paper", 11), ("ao-rrt", 3)])
def test_plan_equals_run_json(osc, cli, planner, seed):
    plan = osc.plan(planner, seed=seed)
    cli_out = run_json(cli, "run", "oscillator", "--planner", planner, "--seed", str(seed), "--json")
    assert plan.solved == cli_out["success"]
    assert plan.cost == cli_out["best_cost"]  # bit for bit (serde_json prints round-trip floats)
    assert plan.steps == cli_out["best_steps"]
    assert plan.iterations == cli_out["iterations"]
    assert plan.first_iteration == cli_out["first_iteration"]
    assert plan.first_cost == cli_out["first_cost"]
    assert plan.stop_reason == cli_out["stop_reason"]
    assert plan.tree_states.shape[0] == cli_out["tree_nodes"]
    assert plan.path_states.tolist() == cli_out["path_states"]
    assert plan.path_controls.tolist() == cli_out["path_controls"]
    assert (plan.polished is None) == (cli_out["polished"] is None)
    if plan.polished is not None:
        assert plan.polished["cost"] == cli_out["polished"]["cost"]
    for key in ["first_iteration", "best_cost", "best_steps", "iterations", "tree_nodes", "seed", "start"]:
        assert plan.record[key] == cli_out[key], key


def test_plan_arrays_have_the_stated_shapes_and_dtypes(osc):
    plan = osc.plan("ao-rrt", seed=1, iterations=3000)
    n, nodes = plan.steps, plan.tree_states.shape[0]
    assert plan.iterations == 3000
    assert plan.path_states.shape == (n + 1, 2) and plan.path_states.dtype == np.float64
    assert plan.path_controls.shape == (n, 1) and plan.path_controls.dtype == np.float64
    assert plan.path_times.shape == (n + 1,) and np.allclose(plan.path_times, 0.1 * np.arange(n + 1))
    assert plan.tree_controls.shape == (nodes, 1) and plan.tree_costs.shape == (nodes,)
    assert plan.tree_parents.dtype == np.int64 and plan.tree_parents[0] == -1
    assert np.all(plan.tree_parents[1:] < np.arange(1, nodes)) and np.all(plan.tree_parents[1:] >= 0)
    assert np.all(plan.tree_controls[0] == 0.0)
    assert plan.path_states[0].tolist() == [0.0, 0.0]
    assert np.linalg.norm(plan.path_states[-1] - osc.goal) <= osc.goal_tol
    a = plan.anytime
    assert a["iterations"].dtype == np.int64 and a["costs"].dtype == np.float64
    assert len(a["iterations"]) == len(a["seconds"]) == len(a["costs"]) >= 1
    assert np.all(np.diff(a["costs"]) < 0) and a["costs"][-1] == plan.cost
    # The path is the file's integrator: each step re-propagated gives the next state exactly.
    for k in range(n):
        x = osc.propagate(plan.path_states[k], plan.path_controls[k])
        assert x.tolist() == plan.path_states[k + 1].tolist()
    # extend adds the step's running cost u^2/2 dt to the cost.
    x, c = osc.extend(plan.path_states[0], plan.path_controls[0], 0.0)
    assert c == pytest.approx(0.5 * plan.path_controls[0, 0] ** 2 * 0.1, rel=1e-15)
    assert osc.extend([1.95, 1.95], [3.0]) is None  # leaves the state box


def test_plan_from_another_start_and_bad_arguments(osc):
    plan = osc.plan("paper", seed=2, x0=[-1.0, 0.5])
    assert plan.record["start"] == [-1.0, 0.5]
    if plan.solved:
        assert plan.path_states[0].tolist() == [-1.0, 0.5]
    with pytest.raises(ValueError, match="not a valid state"):
        osc.plan("paper", x0=[5.0, 0.0])
    with pytest.raises(ValueError, match="x0: must have 2 entries"):
        osc.plan("paper", x0=[0.0])
    with pytest.raises(ValueError, match="no planner `nope`"):
        osc.plan("nope")
    with pytest.raises(ValueError, match="iterations"):
        osc.plan("paper", iterations=0)


def test_reference_at_1_8_s(osc, cli):
    rows = {r["solver"]: r for r in osc.reference(horizon=1.8)}
    assert round(rows["qp"]["cost"], 12) == 0.743512723058
    assert round(rows["pmp (closedform)"]["cost"], 12) == 0.743247569465
    qp = rows["qp"]
    assert qp["steps"] == 18 and qp["states"].shape == (19, 2) and qp["controls"].shape == (18, 1)
    assert qp["times"].shape == (19,) and qp["states"].dtype == np.float64
    assert np.allclose(qp["states"][-1], osc.goal, atol=1e-7)
    for terminal in ["exact", "ball"]:
        mine = osc.reference(horizon=1.8, terminal=terminal)
        theirs = run_json(cli, "reference", "oscillator", "--horizon", "1.8", "--terminal", terminal, "--json")
        assert [r["solver"] for r in mine] == [r["solver"] for r in theirs]
        for a, b in zip(mine, theirs):
            for key in ["status", "steps", "horizon", "cost", "lower_bound", "max_abs_control"]:
                assert a[key] == b[key], (terminal, a["solver"], key)
    ball = {r["solver"]: r["cost"] for r in osc.reference(horizon=1.8, terminal="ball")}
    assert ball["qp"] < rows["qp"]["cost"]  # the ball is a relaxation of the exact hit


def test_reference_best_horizon_and_bad_arguments(osc):
    rows = osc.reference(best_horizon=True)
    best = next(r for r in rows if r["solver"] == "qp best horizon")
    assert best["steps"] == 1000  # energy only: J*(N) falls with N, the best N is max_iter
    assert best["states"].shape == (1001, 2)
    with pytest.raises(ValueError, match="terminal"):
        osc.reference(horizon=1.0, terminal="wall")
    with pytest.raises(ValueError, match="solver"):
        osc.reference(horizon=1.0, solver="lqr")
    with pytest.raises(ValueError, match="horizon"):
        osc.reference()
    with pytest.raises(RuntimeError, match="positive number of seconds"):
        osc.reference(horizon=-1.0)
