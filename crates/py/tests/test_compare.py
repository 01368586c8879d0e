"""compare: the CLI's files, check=True, planner selection, and the GIL released meanwhile."""

import json
import threading
import time

import pytest

import rrt_control
from conftest import ROOT


def test_compare_writes_the_cli_files(tmp_path):
    out = tmp_path / "osc"
    result = rrt_control.compare("oscillator", out=out, trials=3, rrd=False, planners=["paper", "sst"])
    assert result.report_dir == str(out)
    for name in ["report.md", "trials.csv", "anytime.csv", "summary.json"]:
        assert (out / name).exists() and name in result.files
    assert not any(p.suffix == ".rrd" for p in out.iterdir())
    summary = json.loads((out / "summary.json").read_text())
    assert summary == result.summary
    assert [e["name"] for e in summary["experiments"]] == ["anytime", "random_starts", "single"]
    planners = {p["summary"]["planner"] for e in summary["experiments"] for p in e["planners"]}
    assert planners == {"paper", "sst"}
    # Checks on planners not run are dropped; the rest are evaluated.
    assert result.checks and all(c["check"]["planner"] == "paper" for c in result.checks)
    assert set(result.trials["planner"]) == {"paper", "sst"}
    assert len(result.trials) == 3 * 3  # sst in anytime, paper in random_starts and single


def test_check_true_raises_when_a_check_falls_short(tmp_path):
    text = (ROOT / "problems" / "oscillator.toml").read_text()
    text += (
        '\n[[checks]]\nexperiment = "single"\nplanner = "paper"\nmetric = "success_rate"\n'
        'min = 1.01\nreason = "cannot hold: a rate is at most 1"\n'
    )
    path = tmp_path / "osc_check.toml"
    path.write_text(text)
    with pytest.raises(rrt_control.ChecksFailed) as e:
        rrt_control.compare(str(path), out=tmp_path / "r", trials=3, rrd=False, planners=["paper"], check=True)
    assert 1.01 in [c["check"]["min"] for c in e.value.failed]
    assert "single/paper success_rate" in str(e.value)
    assert (tmp_path / "r" / "summary.json").exists()  # the report is written all the same


def test_long_work_releases_the_gil(tmp_path):
    done = threading.Event()
    result = {}

    def work():
        result["c"] = rrt_control.compare("oscillator", out=tmp_path / "g", trials=200, rrd=False, planners=["paper"])
        done.set()

    t = threading.Thread(target=work)
    t.start()
    ticks, started = 0, time.perf_counter()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    elapsed = time.perf_counter() - started
    assert elapsed > 0.2, "the comparison was too short to tell"
    assert ticks > 0.2 * elapsed / 0.001, (ticks, elapsed)  # this thread ran meanwhile
    assert len(result["c"].trials) == 400
