"""An evolution strategy (OpenAI-ES, Salimans et al. 2017) of your own, in numpy, scoring its
populations with ncp.evaluate_population: the ask/tell loop of an outside optimiser.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/openai_es.py \
        [GENERATIONS] [POPULATION] [EPISODES] [OUT.ncp]

It searches the TW circuit's parameters for the Roboschool pendulum, in coordinates scaled to
the parameters' bounds (a weight spans [0, 3], a leak potential [-90, 0] mV).
"""

import sys

import numpy as np

import ncp

generations = int(sys.argv[1]) if len(sys.argv) > 1 else 20
population = int(sys.argv[2]) if len(sys.argv) > 2 else 32  # even: antithetic pairs
episodes = int(sys.argv[3]) if len(sys.argv) > 3 else None  # None: the task's 20
task = ncp.load_task("invpend-roboschool", {"horizon": 300})

circuit = ncp.population_circuit(task)  # the untrained TW circuit: what each column is
low, high = circuit.parameter_bounds
mean = (circuit.parameters - low) / (high - low)  # every coordinate in [0, 1]


def parameters(z):  # back to the circuit's units, never a rounding outside the bounds
    return np.clip(low + z * (high - low), low, high)


sigma, learning_rate = 0.05, 0.02
rng = np.random.default_rng(1)

for generation in range(generations):
    half = rng.standard_normal((population // 2, mean.size))
    noise = np.concatenate([half, -half])  # antithetic: +e and -e
    z = np.clip(mean + sigma * noise, 0.0, 1.0)
    fitness = ncp.evaluate_population(task, parameters(z), episodes=episodes, seed=generation)
    # Centred ranks: the update ignores the scale of the returns.
    ranks = np.empty(population)
    ranks[np.argsort(fitness)] = np.arange(population)
    weights = ranks / (population - 1) - 0.5
    mean = np.clip(mean + learning_rate / (population * sigma) * noise.T @ weights, 0.0, 1.0)
    print(f"generation {generation}: best {fitness.max():.1f}, mean {fitness.mean():.1f}")

# Before and after, on the same fresh episodes (common seeds), by the task's objective.
start = (circuit.parameters - low) / (high - low)
before, after = ncp.evaluate_population(task, parameters(np.stack([start, mean])),
                                        episodes=episodes, seed=10**6, common_seeds=True)
n = episodes or task.rollouts
print(f"objective (mean of the worst {min(task.filter, n)} of {n} returns): "
      f"untrained {before:.1f}, after ES {after:.1f}")
circuit.parameters = parameters(mean)  # a circuit to save, run or train further
if len(sys.argv) > 4:
    circuit.save(sys.argv[4])
