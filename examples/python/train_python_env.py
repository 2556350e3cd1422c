"""Train a circuit on an environment written in Python (numpy): a pendulum kept upright.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/train_python_env.py [ITERATIONS]

The task file (pendulum.toml) still names the mapping (which observation drives which sensory
neurons, which motor neurons make the action); the environment itself (pendulum_env.py) comes
from Python.
"""

import sys

import ncp
from pendulum_env import TASK_FILE, Pendulum

iterations = int(sys.argv[1]) if len(sys.argv) > 1 else 100
task = ncp.load_task(str(TASK_FILE))

before = ncp.evaluate(task, "tw", episodes=20, seed=7, env=Pendulum)
result = ncp.train(task, agents=2, iterations=iterations, seed=2, env=Pendulum)
after = ncp.evaluate(task, result.best_circuit, episodes=20, seed=7, env=Pendulum)
print(f"mean return over 20 episodes: untrained {before.mean:.1f}, trained {after.mean:.1f} "
      f"(100 = upright throughout)")
