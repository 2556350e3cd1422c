"""A pendulum environment written in numpy, in the Gymnasium protocol ncp.train and
ncp.evaluate take (env=Pendulum), and its task file pendulum.toml beside it. Used by
train_python_env.py and by the Python tests."""

import math
import pathlib

import numpy as np

import ncp

TASK_FILE = pathlib.Path(__file__).with_name("pendulum.toml")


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
