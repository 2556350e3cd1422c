"""Train the TW circuit on a built-in task with a progress callback, as `ncp train`.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/train_builtin.py [ITERATIONS] [OUT]
"""

import sys

import ncp

iterations = int(sys.argv[1]) if len(sys.argv) > 1 else 200
out = sys.argv[2] if len(sys.argv) > 2 else None
best = {}


def progress(p):
    # Called from the trainer's threads, one call at a time; return False to stop early.
    best[p.agent] = p.objective
    if p.iteration % 50 == 0 or p.iteration == p.iterations:
        print(f"agent {p.agent} iteration {p.iteration}/{p.iterations} objective {p.objective:.2f}")


result = ncp.train("mountaincar-gym", agents=2, iterations=iterations, seed=1, out=out,
                   overrides={"horizon": 300, "objective.rollouts": 8, "objective.filter": 4,
                              "success.episodes": 20},
                   progress=progress)
for agent in result.agents:
    print(f"agent {agent.agent}: final {agent.final_mean:.2f} +- {agent.final_std:.2f} "
          f"({'solved' if agent.success else 'not solved'})")
print("best agent", result.best_agent, result.best_circuit)
