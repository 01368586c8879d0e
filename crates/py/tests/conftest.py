"""Shared fixtures: the repository root (tests run from it, as the CLI resolves problem
names in problems/), the release CLI built from the same commit, the rerun command."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(autouse=True)
def _in_repo_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def _target_dir() -> Path:
    default = Path.home() / ".cache" / "rrt-control" / "target"
    return Path(os.environ.get("CARGO_TARGET_DIR", default))


@pytest.fixture(scope="session")
def cli() -> Path:
    """The release `rrt-control` binary (RRT_CONTROL_CLI, else $CARGO_TARGET_DIR/release)."""
    path = Path(os.environ.get("RRT_CONTROL_CLI", _target_dir() / "release" / "rrt-control"))
    if not path.exists():
        pytest.fail(f"no rrt-control binary at {path}: run `cargo build --release` or set RRT_CONTROL_CLI")
    return path


@pytest.fixture(scope="session")
def rerun_cmd() -> str:
    """The `rerun` command of rerun-sdk 0.36.3 (RRT_CONTROL_RERUN, else the CI's venv)."""
    default = Path.home() / ".cache" / "rrt-control" / "rerun-venv-0.36.3" / "bin" / "rerun"
    path = os.environ.get("RRT_CONTROL_RERUN", str(default))
    if not Path(path).exists() and shutil.which(path) is None:
        pytest.skip(f"no rerun command at {path} (set RRT_CONTROL_RERUN; .ci/run installs it)")
    return path


def run_json(cli: Path, *args: str):
    import json

    out = subprocess.run([str(cli), *args], check=True, capture_output=True, text=True, cwd=ROOT)
    return json.loads(out.stdout)
