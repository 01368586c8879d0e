"""rrt_control: the rrt-control framework from Python.

Sampling-based optimal control (the paper's sampled-control RRT, AO-RRT, SST) measured
against optimal-control references (Pontryagin, a Clarabel QP, a certified branch and bound
among obstacles). Every number comes from the Rust library the CLI runs, so the same call
gives the same numbers in both:

>>> import rrt_control
>>> problem = rrt_control.load("oscillator")
>>> plan = problem.plan("paper", seed=7)          # = rrt-control run oscillator --planner paper --seed 7
>>> rows = problem.reference(horizon=1.8)         # = rrt-control reference oscillator --horizon 1.8
>>> result = rrt_control.compare("oscillator", out="/tmp/osc", trials=10)

A planner of one's own: subclass :class:`Planner` and pass an instance in
``compare(..., extra_planners=[...])`` (see examples/python/random_controls.py).
"""

from __future__ import annotations

import csv
import json
import os
from typing import Any, Iterable, Sequence

from ._native import Plan, Problem, ProblemError, Tree, __version__, load
from ._native import compare as _compare

__all__ = [
    "ChecksFailed",
    "Comparison",
    "Plan",
    "Planner",
    "Problem",
    "ProblemError",
    "Tree",
    "compare",
    "load",
    "__version__",
]


class Planner:
    """Base class of a planner written in Python.

    Give the subclass a ``name`` and implement :meth:`start` and :meth:`step`; the framework
    runs the loop (iterations, termination, the best path, the anytime curve), exactly as for
    its built-in planners. Optional class attributes:

    ``settings``
        the keys every planner table has: ``max_iter`` (default: the problem's
        floor(t_max / dt)), ``max_nodes``, ``stop_at_first``, ``time_limit`` (s), ``polish``.
    ``experiments``
        the names of the experiments that run it in :func:`compare` (default: all).

    Keep everything about one run in the search object ``start`` returns (one planner
    instance serves every trial); the trials of a Python planner take the GIL in turn.
    """

    name: str = "python"
    settings: dict[str, Any] = {}
    experiments: Sequence[str] | None = None

    def start(self, problem: Problem, x0):
        """A new search from ``x0``: an :class:`rrt_control.Tree` rooted at ``x0`` (or an
        object whose ``tree`` attribute is one)."""
        raise NotImplementedError(f"{type(self).__name__}.start")

    def step(self, search, rng):
        """One iteration, drawing random numbers from ``rng`` (a ``numpy.random.Generator``
        seeded from the trial's seed). Return ``None``, ``("improved", node)`` when the path
        to ``node`` reaches the goal ball cheaper than the best so far, or ``"exhausted"`` to
        end the run."""
        raise NotImplementedError(f"{type(self).__name__}.step")


class ChecksFailed(AssertionError):
    """``compare(..., check=True)`` and a gap check of the problem file fell short; the
    report is written (``comparison`` holds it) and ``failed`` lists the failures."""

    def __init__(self, comparison: "Comparison", failed: list[dict]):
        self.comparison = comparison
        self.failed = failed
        lines = [
            f"{c['check']['experiment']}/{c['check']['planner']} {c['check']['metric']}:"
            f" measured {c.get('measured')} (min {c['check'].get('min')},"
            f" max {c['check'].get('max')}; {c.get('unfinished', 0)} unfinished trials)"
            for c in failed
        ]
        super().__init__(
            f"{len(failed)} check(s) failed in {comparison.report_dir}:\n  " + "\n  ".join(lines)
        )


def _read_csv(path: str):
    """A CSV file as a pandas DataFrame when pandas is installed, else a dict of numpy
    arrays (numbers as float64 where every value parses)."""
    try:
        import pandas  # noqa: F401
    except ImportError:
        pandas = None
    if pandas is not None:
        return pandas.read_csv(path)
    import numpy as np

    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    columns: dict[str, Any] = {}
    names = rows[0].keys() if rows else []
    for name in names:
        values = [r[name] for r in rows]
        try:
            columns[name] = np.array([float(v) if v != "" else np.nan for v in values])
        except ValueError:
            columns[name] = np.array(values, dtype=object)
    return columns


class Comparison:
    """The report ``compare`` wrote: ``report_dir`` (the folder), ``summary`` (summary.json
    as a dict), ``checks`` (the gap checks of summary.json, each a dict: ``check`` (the
    file's experiment, planner, metric, min, max, reason), ``measured``, ``passed``), ``trials`` and
    ``anytime`` (trials.csv and anytime.csv: DataFrames with pandas, dicts of arrays
    without), ``files`` (the files written)."""

    def __init__(self, report_dir: str):
        self.report_dir = report_dir
        with open(os.path.join(report_dir, "summary.json")) as f:
            self.summary: dict = json.load(f)
        self.checks: list[dict] = list(self.summary.get("checks", []))
        self.files: list[str] = list(self.summary.get("files", []))
        self.trials = _read_csv(os.path.join(report_dir, "trials.csv"))
        anytime = os.path.join(report_dir, "anytime.csv")
        self.anytime = _read_csv(anytime) if os.path.exists(anytime) else None

    @property
    def failed_checks(self) -> list[dict]:
        """The checks that fell short."""
        return [c for c in self.checks if not c.get("passed")]

    def __repr__(self) -> str:
        n = len(self.checks)
        return (
            f"Comparison({self.report_dir!r}: {n - len(self.failed_checks)}/{n} checks passed)"
        )


def compare(
    name_or_path: str,
    out: str | os.PathLike | None = None,
    trials: int | None = None,
    check: bool = False,
    rrd: bool = True,
    planners: Sequence[str] | None = None,
    extra_planners: Iterable[Planner] = (),
) -> Comparison:
    """Run the comparison of ``rrt-control compare``: every experiment of the problem file,
    the references, the gaps, the checks, the report files and the Rerun recording, written
    into ``out`` (default ``reports/<problem>``; the previous report is replaced whole, or
    left as it was when the run stops early).

    ``trials`` overrides every experiment's trial count; ``rrd=False`` skips the recording;
    ``planners`` keeps only those of the file's planners (experiments left without any are
    dropped, with their checks); ``extra_planners`` are :class:`Planner` instances, each run,
    referenced, gapped, reported and recorded like a built-in planner. ``check=True`` raises
    :class:`ChecksFailed` when a gap check of the file falls short.

    Ctrl-C stops it (``KeyboardInterrupt``) and leaves the previous report whole; an
    exception raised inside a Python planner stops it and is raised with its traceback.
    """
    extra = list(extra_planners)
    for p in extra:
        if not (isinstance(p, Planner) or (hasattr(p, "start") and hasattr(p, "step"))):
            raise TypeError(
                f"extra_planners: {p!r} is not an rrt_control.Planner (start/step methods)"
            )
    report_dir = _compare(
        str(name_or_path),
        None if out is None else os.fspath(out),
        trials,
        rrd,
        None if planners is None else list(planners),
        extra,
    )
    result = Comparison(report_dir)
    if check and result.failed_checks:
        raise ChecksFailed(result, result.failed_checks)
    return result
