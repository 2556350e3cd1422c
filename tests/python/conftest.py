"""Shared fixtures: where the CLI and the reference circuits are (set by CTest; see
python/CMakeLists.txt), and the numpy pendulum of examples/python/pendulum_env.py."""

import os
import pathlib
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "examples" / "python"))
from pendulum_env import TASK_FILE, Pendulum  # noqa: E402  (the example's environment)


@pytest.fixture(scope="session")
def reference():
    """The original release's circuits, read in place (never copied into the repository)."""
    directory = pathlib.Path(os.environ.get("NCP_REFERENCE_DIR", REPO.parent / "shared" / "reference"))
    if not directory.is_dir():
        pytest.skip(f"no reference circuits in {directory}")
    return lambda name: str(directory / name)


@pytest.fixture(scope="session")
def cli():
    path = pathlib.Path(os.environ.get("NCP_CLI", REPO / "build" / "ncp"))
    if not path.is_file():
        pytest.skip(f"no ncp CLI at {path}")
    return str(path)


@pytest.fixture
def pendulum():
    return Pendulum


@pytest.fixture
def pendulum_task(tmp_path):
    """The task file, written where a user would keep it."""
    path = tmp_path / "pendulum.toml"
    path.write_text(TASK_FILE.read_text())
    return str(path)
