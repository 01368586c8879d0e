"""Bad problem files raise ProblemError (a ValueError) with the CLI's message: file, key, reason."""

import subprocess
from pathlib import Path

import pytest

import rrt_control
from conftest import ROOT

OSC = (ROOT / "problems" / "oscillator.toml").read_text()


def bad_file(tmp_path: Path, old: str, new: str) -> Path:
    assert old in OSC
    path = tmp_path / "bad.toml"
    path.write_text(OSC.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    "old,new,key",
    [
        ("goal_tol = 0.1\n", "goal_tol = -0.1\n", "problem.goal_tol"),
        ("dt = 0.1", "dtt = 0.1", "dtt"),
        ("prob_contr = 0.5\nstop_at_first", "prob_contr = 1.5\nstop_at_first", "planners.paper.prob_contr"),
        ('algorithm = "sst"', 'algorithm = "rrt-star"', "planners.sst.algorithm"),
    ],
)
def test_bad_files_name_file_and_key(tmp_path, cli, old, new, key):
    path = bad_file(tmp_path, old, new)
    with pytest.raises(rrt_control.ProblemError) as e:
        rrt_control.load(str(path))
    assert isinstance(e.value, ValueError)
    message = str(e.value)
    assert str(path) in message and key in message, message
    # The CLI's message is the same.
    out = subprocess.run([str(cli), "run", str(path)], capture_output=True, text=True)
    assert out.returncode != 0 and message in out.stderr, (message, out.stderr)
    # compare refuses the file the same way, before writing anything.
    with pytest.raises(rrt_control.ProblemError, match=key.replace(".", r"\.")):
        rrt_control.compare(str(path), out=tmp_path / "report")
    assert not (tmp_path / "report").exists()


def test_a_missing_file_is_a_problem_error():
    with pytest.raises(rrt_control.ProblemError, match="does not exist"):
        rrt_control.load("problems/no_such_problem.toml")


def test_compare_arguments_are_checked(tmp_path):
    with pytest.raises(rrt_control.ProblemError, match="no planner `nope`"):
        rrt_control.compare("oscillator", out=tmp_path / "r", planners=["nope"])
    with pytest.raises(TypeError, match="not an rrt_control.Planner"):
        rrt_control.compare("oscillator", out=tmp_path / "r", extra_planners=[object()])
    with pytest.raises(RuntimeError, match="--trials must be at least 1"):
        rrt_control.compare("oscillator", out=tmp_path / "r", trials=0, planners=["paper"])
