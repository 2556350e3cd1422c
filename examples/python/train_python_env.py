"""Train a circuit on an environment written in Python (numpy): a pendulum kept upright.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/train_python_env.py [ITERATIONS]

The task file still names the mapping (which observation drives which sensory neurons, which
motor neurons make the action); the environment itself comes from Python.
"""

import math
import pathlib
import sys
import tempfile

import numpy as np

import ncp


class Pendulum:
    """Gym's Pendulum-v1 dynamics started near the top; reward cos(theta) per step."""

    g, dt, max_torque, max_speed = 10.0, 0.05, 2.0, 8.0

    def __init__(self):
        self.observation_space = ncp.Box([-math.pi, -self.max_speed], [math.pi, self.max_speed])
        self.action_space = ncp.Box([-1.0], [1.0])
        self.state = np.zeros(2)

    def reset(self, seed=None, options=None):
        self.state = np.random.default_rng(seed).uniform(-0.3, 0.3, size=2)
        return self.state.copy(), {}

    def step(self, action):
        torque = self.max_torque * min(max(float(action[0]), -1.0), 1.0)
        theta, omega = float(self.state[0]), float(self.state[1])
        omega += (1.5 * self.g * math.sin(theta) + 3.0 * torque) * self.dt
        omega = min(max(omega, -self.max_speed), self.max_speed)
        theta = (theta + omega * self.dt + math.pi) % (2 * math.pi) - math.pi
        self.state = np.array([theta, omega])
        return self.state.copy(), math.cos(theta), False, False, {}


TASK = """
name = "pendulum"
environment = "Pendulum (Python)"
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

iterations = int(sys.argv[1]) if len(sys.argv) > 1 else 100
task_file = pathlib.Path(tempfile.mkdtemp()) / "pendulum.toml"
task_file.write_text(TASK)
task = ncp.load_task(str(task_file))

before = ncp.evaluate(task, "tw", episodes=20, seed=7, env=Pendulum)
result = ncp.train(task, agents=2, iterations=iterations, seed=2, env=Pendulum)
after = ncp.evaluate(task, result.best_circuit, episodes=20, seed=7, env=Pendulum)
print(f"mean return over 20 episodes: untrained {before.mean:.1f}, trained {after.mean:.1f} "
      f"(100 = upright throughout)")
