"""A built-in environment with the Gymnasium conventions, driven by a circuit policy.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/gymnasium_loop.py [CIRCUIT]

CIRCUIT (a .ncp or .bnn file) defaults to "trained": ncp's own trained mountain-car circuit,
built in.
"""

import sys

import numpy as np

import ncp

task = ncp.load_task("mountaincar-gym")
circuit = task.load_circuit(sys.argv[1] if len(sys.argv) > 1 else "trained")
# The task's environment, truncated at its horizon; float64 observations are the exact values
# ncp's rollouts see (Gym's float32, the default, rounds them: returns then differ slightly).
env = ncp.make("mountaincar-gym", dtype=np.float64)
policy = ncp.Policy(task, circuit)
print(env, "observations", env.observation_space, "actions", env.action_space)

for seed in ncp.episode_seeds(1, 3):  # the seeds `ncp run --seed 1` uses
    obs, info = env.reset(seed=seed)
    policy.reset()  # the first step() also runs the task's warm-up step, as the evaluator does
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy.step(obs))
        total += reward
        steps += 1
        if terminated or truncated:
            break
    print(f"seed {seed}: return {total:.3f} in {steps} steps; "
          f"motor neurons at {policy.potentials[9]:.1f} / {policy.potentials[10]:.1f} mV")

# The same on the C++ engine, in parallel, as `ncp run --json`:
result = ncp.evaluate(task, circuit, episodes=100, seed=1)
print(f"100 episodes: mean {result.mean:.3f} +- {result.std:.3f}, success {result.success}")
