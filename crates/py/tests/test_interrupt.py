"""Ctrl-C in a long compare: KeyboardInterrupt, promptly, and the previous report whole."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import rrt_control
from conftest import ROOT


def test_ctrl_c_stops_a_long_compare_and_keeps_the_old_report(tmp_path):
    out = tmp_path / "osc"
    rrt_control.compare("oscillator", out=out, trials=2, rrd=False, planners=["paper"])
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    # 20000 trials per planner of every experiment: minutes of work.
    script = textwrap.dedent(
        f"""
        import signal, sys, rrt_control
        # As in a terminal or a notebook kernel: a job started in the background by a
        # non-interactive shell (CI, nohup) inherits SIGINT ignored, and Python keeps it so.
        signal.signal(signal.SIGINT, signal.default_int_handler)
        try:
            rrt_control.compare("oscillator", out={str(out)!r}, trials=20000)
        except KeyboardInterrupt:
            print("KeyboardInterrupt", flush=True)
            sys.exit(3)
        print("finished", flush=True)
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", script], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    staging = None
    deadline = time.time() + 60
    while time.time() < deadline and staging is None:
        staging = next((p for p in tmp_path.iterdir() if ".staging-" in p.name), None)
        time.sleep(0.05)
    assert staging is not None, "the comparison did not start"
    time.sleep(1.0)  # well inside the trials
    sent = time.time()
    proc.send_signal(signal.SIGINT)
    stdout, _ = proc.communicate(timeout=60)
    stopped_after = time.time() - sent
    assert proc.returncode == 3 and "KeyboardInterrupt" in stdout, (proc.returncode, stdout)
    assert stopped_after < 10, f"took {stopped_after:.1f} s to stop"
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["osc"]  # staging and lock removed
    print(f"stopped {stopped_after:.2f} s after SIGINT")
