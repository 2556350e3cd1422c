"""Shared fixtures: where the CLI and the reference circuits are (set by CTest; see
python/CMakeLists.txt), and a pendulum environment written in numpy."""

import math
import os
import pathlib

import numpy as np
import pytest

import ncp

REPO = pathlib.Path(__file__).resolve().parents[2]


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


class Pendulum:
    """Keep a pendulum upright (theta = 0) with a bounded torque: Gym's Pendulum-v1 dynamics,
    started near the top, rewarded cos(theta) per step (1 upright, -1 hanging down)."""

    g, m, l, dt, max_torque, max_speed = 10.0, 1.0, 1.0, 0.05, 2.0, 8.0

    def __init__(self):
        self.observation_space = ncp.Box([-np.pi, -self.max_speed], [np.pi, self.max_speed])
        self.action_space = ncp.Box([-1.0], [1.0])
        self.state = np.zeros(2)

    def reset(self, seed=None, options=None):
        rng = np.random.default_rng(seed)
        self.state = rng.uniform([-0.3, -0.3], [0.3, 0.3])
        return self.state.copy(), {}

    def step(self, action):
        # Scalar math on floats: numpy's per-call overhead would dominate a 2-state system.
        torque = self.max_torque * min(max(float(np.asarray(action).reshape(-1)[0]), -1.0), 1.0)
        theta, omega = float(self.state[0]), float(self.state[1])
        omega += (3 * self.g / (2 * self.l) * math.sin(theta)
                  + 3 / (self.m * self.l**2) * torque) * self.dt
        omega = min(max(omega, -self.max_speed), self.max_speed)
        theta = (theta + omega * self.dt + math.pi) % (2 * math.pi) - math.pi
        self.state = np.array([theta, omega])
        return self.state.copy(), math.cos(theta), False, False, {}


# The pendulum's angle and angular velocity onto the TW circuit's sensory neurons, the torque
# from its motor neurons, as the mountain-car task does.
PENDULUM_TASK = """
name = "pendulum-numpy"
environment = "pendulum (Python)"
circuit = "tw"
horizon = 100

[model]
dt = 0.01
unfolds = 10
gap_junctions = "bidirectional"
sensory_saturation = false
motor_v_lo = -60.0
warmup_step = true

[[sensory]]
observation = 0
positive = "PLM"
negative = "AVM"
bound = 0.5

[[sensory]]
observation = 1
positive = "ALM"
negative = "PVD"
bound = 2.0

[[motor]]
action = 0
positive = "FWD"
negative = "REV"
bound = 1.0

[objective]
rollouts = 6
filter = 3

[search]
eval_interval = 10
eval_episodes = 4
stall_limit = 5

[success]
threshold = 95.0
episodes = 8
"""


@pytest.fixture
def pendulum():
    return Pendulum


@pytest.fixture
def pendulum_task(tmp_path):
    """The task file, written where a user would keep it."""
    path = tmp_path / "pendulum.toml"
    path.write_text(PENDULUM_TASK)
    return str(path)
