#!/usr/bin/env python3
"""The `restarts` method's progress window simulated from runs trained without restarts
(docs/results.md, "A shorter, stricter progress window").

Each RUN_DIR is an `ncp train` output whose agents ran without restarts, e.g.
  build/ncp train parking-4dof --seed 1 --threads 1 \\
      --set search.restart_patience=30000 --out /tmp/p4-s1
Every agent is one sample of a fresh run. A simulated agent runs fresh runs drawn at random
under the rule (a run's first evaluation opens its window; when a window of PATIENCE
iterations has gained less than MIN_GAIN of its distance to the threshold, and at least
PATIENCE iterations are left, the run starts again) until one reaches the threshold or the
budget ends. Printed per rule: the share of agents solved and the median environment steps
until an agent first reached the threshold.

usage: bench/restart_rule_from_curves.py THRESHOLD BUDGET RUN_DIR...
"""
import math
import random
import sys

from portfolio_from_curves import runs_from_arguments


def agent(runs, rng, threshold, budget, patience, min_gain):
    """Environment steps until the simulated agent first reached the threshold, or inf."""
    left, used = budget, 0
    while True:
        _, best, steps = rng.choice(runs)
        iterations = sorted(best)
        window = iterations[1]  # main() refuses curves of fewer than two evaluations
        restart_at = None
        for i in iterations:
            if i > left:
                return math.inf
            if best[i] >= threshold:
                return used + steps[i]
            if i - window >= patience:
                gap = threshold - best[window]
                if best[i] - best[window] < min_gain * gap and left - i >= patience:
                    restart_at = i
                    break
                window = i
        if restart_at is None:
            return math.inf
        left -= restart_at
        used += steps[restart_at]


def simulate(runs, threshold, budget, patience, min_gain, trials=6000):
    rng = random.Random(1)
    results = sorted(agent(runs, rng, threshold, budget, patience, min_gain)
                     for _ in range(trials))
    solved = sum(r < math.inf for r in results) / trials
    return solved, results[trials // 2]


def main():
    threshold, budget, runs = runs_from_arguments(__doc__)
    if any(len(best) < 2 for _, best, _ in runs):
        sys.exit("every curve needs at least two evaluations")
    for patience in (500, 750, 1000, 1500, 2500):
        for min_gain in (0.05, 0.1, 0.2, 0.3):
            solved, median = simulate(runs, threshold, budget, patience, min_gain)
            print(f"patience {patience:5d}  min_gain {min_gain:.2f}  solved {solved:.3f}  "
                  f"median steps {median:.3g}")


if __name__ == "__main__":
    main()
