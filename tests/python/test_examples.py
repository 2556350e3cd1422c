"""Every example script runs (with a small budget) and prints what it promises."""

import os
import pathlib
import re
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python"


def run(name, *args):
    return subprocess.run([sys.executable, str(EXAMPLES / name), *args], check=True,
                          capture_output=True, text=True, env=os.environ, timeout=120).stdout


def test_circuit_basics(tmp_path):
    assert "saved and reloaded" in run("circuit_basics.py", str(tmp_path))
    assert (tmp_path / "reflex.ncp").is_file()


def test_gymnasium_loop():
    # Without an argument: ncp's own trained circuit, built in (no ../shared needed).
    assert "100 episodes: mean 99.38" in run("gymnasium_loop.py")


def test_gymnasium_loop_on_the_release_circuit(reference):
    out = run("gymnasium_loop.py", reference("mountaincar_gym_tw_optimized.bnn"))
    assert "100 episodes: mean 99.285" in out


def test_circuit_policy(tmp_path):
    out = run("circuit_policy.py", str(tmp_path / "frame.ppm"))
    assert "equal: True" in out and "(float32, as the action space)" in out
    assert (tmp_path / "frame.ppm").read_bytes().startswith(b"P6 600 400 255\n")


def test_openai_es(tmp_path):
    # 2 generations of 4 candidates, 2 episodes each.
    out = run("openai_es.py", "2", "4", "2", str(tmp_path / "es.ncp"))
    assert "generation 1: best" in out
    assert re.search(r"worst 2 of 2 returns\): untrained \d+\.\d, after ES \d+\.\d", out)
    assert (tmp_path / "es.ncp").is_file()


def test_train_builtin(tmp_path):
    out = run("train_builtin.py", "5", str(tmp_path / "run"))
    assert "best agent" in out and (tmp_path / "run" / "summary.json").is_file()


def test_train_python_env():
    assert re.search(r"untrained \d+\.\d, trained \d+\.\d", run("train_python_env.py", "10"))


def test_pendulum_env():
    """The environment module the pendulum example and these tests share: Gymnasium's
    reset/step protocol, and its task file loads."""
    sys.path.insert(0, str(EXAMPLES))
    from pendulum_env import TASK_FILE, Pendulum

    import ncp

    env = Pendulum()
    obs, info = env.reset(seed=3)
    assert obs.shape == (2,) and info == {}
    assert (env.reset(seed=3)[0] == obs).all()  # seeded
    obs, reward, terminated, truncated, info = env.step([0.5])
    assert obs.shape == (2,) and -1 <= reward <= 1 and not terminated and not truncated
    assert ncp.load_task(str(TASK_FILE)).horizon == 100


@pytest.mark.parametrize("name", sorted(p.name for p in EXAMPLES.glob("*.py")))
def test_every_example_is_covered(name):
    assert f"test_{name[:-3]}" in globals()
