"""Type stubs of the compiled module rrt_control._native (re-exported by rrt_control)."""

from collections.abc import Sequence
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
VectorLike = Sequence[float] | FloatArray

__version__: str

class ProblemError(ValueError):
    """A problem file, or a planner table, that does not load: the message names the file,
    the key and the reason, as the CLI's does."""

def load(name_or_path: str) -> Problem:
    """Load a problem: a file name in problems/ (``"oscillator"``) or a path. Raises
    ProblemError for a file that does not load."""

class Problem:
    """A loaded and validated problem file."""

    @property
    def name(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def state_names(self) -> list[str]: ...
    @property
    def control_names(self) -> list[str]:
        """``["u"]`` for one control, else ``["u1", "u2", ...]``."""
    @property
    def dt(self) -> float: ...
    @property
    def t_max(self) -> float: ...
    @property
    def x0(self) -> FloatArray: ...
    @property
    def goal(self) -> FloatArray: ...
    @property
    def goal_tol(self) -> float: ...
    @property
    def state_min(self) -> FloatArray: ...
    @property
    def state_max(self) -> FloatArray: ...
    @property
    def u_min(self) -> FloatArray: ...
    @property
    def u_max(self) -> FloatArray: ...
    @property
    def planners(self) -> list[str]:
        """The names of the file's ``[planners.NAME]`` tables, in order."""
    @property
    def experiments(self) -> list[str]: ...
    def propagate(self, x: VectorLike, u: VectorLike) -> FloatArray:
        """One step of dt under the constant control u with the file's integrator
        (ValueError when the integration fails)."""
    def extend(
        self, x: VectorLike, u: VectorLike, cost: float = 0.0
    ) -> tuple[FloatArray, float] | None:
        """One tree edge as the built-in planners take it: (x_next, cost + the step's
        running cost), or None when the child is discarded (integration failed, out of the
        state box, a checked state collides)."""
    def is_valid(self, x: VectorLike) -> bool:
        """Inside the state box and outside every obstacle."""
    def plan(
        self,
        planner: str | Any,
        seed: int = 0,
        iterations: int | None = None,
        x0: VectorLike | None = None,
    ) -> Plan:
        """Plan once with a planner of the file (by name) or an rrt_control.Planner: the
        numbers of ``rrt-control run --planner NAME --seed SEED``."""
    def reference(
        self,
        horizon: float | None = None,
        terminal: Literal["exact", "ball"] = "exact",
        solver: Literal["pmp", "qp", "scp", "all"] = "all",
        best_horizon: bool = False,
    ) -> list[dict[str, Any]]:
        """The rows of ``rrt-control reference --json`` (solver, status, steps, horizon,
        cost, lower_bound, max_abs_control, solve_seconds) with ``times``, ``states`` and
        ``controls`` arrays (None when the solver gives no trajectory)."""

class Plan:
    """One plan's outcome."""

    planner: str
    seed: int
    solved: bool
    cost: float | None
    steps: int | None
    iterations: int
    first_iteration: int | None
    first_cost: float | None
    stop_reason: str
    seconds: float
    path_states: FloatArray
    """(N+1, nx)"""
    path_controls: FloatArray
    """(N, nu)"""
    path_times: FloatArray
    """(N+1,): k dt"""
    tree_states: FloatArray
    """(n, nx)"""
    tree_parents: IntArray
    """(n,), -1 for the root"""
    tree_controls: FloatArray
    """(n, nu), zeros for the root"""
    tree_costs: FloatArray
    """(n,)"""
    anytime: dict[str, FloatArray | IntArray]
    """``iterations`` (int64), ``seconds``, ``costs``: one entry per improvement"""
    polished: dict[str, Any] | None
    record: dict[str, Any]
    """The record ``rrt-control run --json`` prints."""

class Tree:
    """The search tree of a Python planner, rooted at x0 (cost 0)."""

    def __init__(self, x0: VectorLike) -> None: ...
    def __len__(self) -> int: ...
    def add(self, parent: int, state: VectorLike, control: VectorLike, cost: float) -> int:
        """Append a child of ``parent``; returns its index."""
    def state(self, i: int) -> FloatArray: ...
    def control(self, i: int) -> FloatArray: ...
    def cost(self, i: int) -> float: ...
    def parent(self, i: int) -> int: ...
    def nearest(self, x: VectorLike) -> int:
        """The node nearest x (Euclidean on the state, linear scan)."""
    @property
    def states(self) -> FloatArray: ...
    @property
    def controls(self) -> FloatArray: ...
    @property
    def costs(self) -> FloatArray: ...
    @property
    def parents(self) -> IntArray: ...

def compare(
    name_or_path: str,
    out: str | None = None,
    trials: int | None = None,
    rrd: bool = True,
    planners: list[str] | None = None,
    extra_planners: list[Any] = ...,
) -> str:
    """The comparison (use rrt_control.compare); returns the report folder."""
