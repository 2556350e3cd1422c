#!/usr/bin/env python3
"""Restart portfolios simulated from runs trained without restarts (docs/training.md).

Each RUN_DIR is an `ncp train` output whose agents ran without restarts, e.g.
  build/ncp train parking-4dof --agents 24 --seed 1 --threads 2 \\
      --set search.restart_patience=30000 --out /tmp/p4-s1
Every agent is one sample of a fresh run. A portfolio (K, T) starts K fresh runs of T
iterations each, then continues the one with the best evaluation for the rest of the budget;
it solves when one of its runs reached the threshold in its share of the budget.

usage: bench/portfolio_from_curves.py THRESHOLD BUDGET RUN_DIR...
"""
import csv
import glob
import random
import sys


def load_runs(dirs, threshold):
    """Per agent: (first iteration at the threshold or None, best evaluation so far by
    iteration, environment steps by iteration)."""
    runs = []
    for d in dirs:
        for path in sorted(glob.glob(f"{d}/agent-*/curve.csv")):
            rows = list(csv.DictReader(open(path)))
            if any(int(r["restarts"]) > 0 for r in rows):
                sys.exit(f"{path}: the agent restarted; train with "
                         "--set search.restart_patience=30000 (no restarts)")
            first = next((int(r["iteration"]) for r in rows
                          if float(r["evaluation"]) >= threshold), None)
            best, steps, so_far = {}, {}, float("-inf")
            for r in rows:
                so_far = max(so_far, float(r["evaluation"]))
                best[int(r["iteration"])] = so_far
                steps[int(r["iteration"])] = int(r["environment_steps"])
            runs.append((first, best, steps))
    return runs


def solved_share(runs, k, t, budget, trials=20000):
    rng = random.Random(1)
    solved = 0
    for _ in range(trials):
        portfolio = rng.sample(runs, k)
        if any(first is not None and first <= t for first, _, _ in portfolio):
            solved += 1
            continue
        first = max(portfolio, key=lambda run: run[1].get(t, float("-inf")))[0]
        solved += first is not None and first <= t + (budget - k * t)
    return solved / trials


def runs_from_arguments(usage):
    """THRESHOLD BUDGET RUN_DIR... from the command line: (threshold, budget, runs)."""
    if len(sys.argv) < 4:
        sys.exit(usage)
    threshold, budget = float(sys.argv[1]), int(sys.argv[2])
    runs = load_runs(sys.argv[3:], threshold)
    if len(runs) < 8:
        sys.exit(f"need at least 8 agents' curves, found {len(runs)}")
    print(f"{len(runs)} runs, {sum(f is not None for f, _, _ in runs)} solved alone")
    return threshold, budget, runs


def main():
    threshold, budget, runs = runs_from_arguments(__doc__)
    for k in (2, 3, 4, 6, 8):
        for t in (500, 1000, 1500, 2000, 2500):
            if k * t < budget:
                print(f"K {k}  T {t:5d}  solved {solved_share(runs, k, t, budget):.3f}")


if __name__ == "__main__":
    main()
