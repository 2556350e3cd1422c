#!/usr/bin/env python3
"""One markdown row per `ncp train --out` directory: method, seed, agents solved, the median
environment steps until an agent's evaluation first reached the success threshold, restarts,
and the agents' summed training time (from curve.csv).

Usage: bench/method_table.py RUN_DIR [RUN_DIR ...]

The median is over all agents, an agent that never reached the threshold counting as
"never" (so the median is "never" when fewer than half did); the median over the agents
that did reach it is given too.
"""
import csv
import json
import pathlib
import statistics
import sys


def median_with_never(values):
    """Median with None as +infinity; None when the median is infinite."""
    middle = statistics.median(float("inf") if v is None else v for v in values)
    return None if middle == float("inf") else middle


def agent_seconds(run):
    total = 0.0
    for curve in sorted(run.glob("agent-*/curve.csv")):
        rows = list(csv.DictReader(open(curve)))
        total += float(rows[-1]["elapsed_seconds"]) if rows else 0.0
    return total


def row(run):
    summary = json.loads((run / "summary.json").read_text())
    agents = summary["per_agent"]
    firsts = [a.get("first_success_environment_steps") for a in agents]
    reached = [f for f in firsts if f is not None]
    overall = median_with_never(firsts)
    fmt = lambda v: "never" if v is None else f"{v:.3g}"
    return "| {} | {} | {} | {}/{} | {} | {} ({}, {} agents) | {} | {:.0f} s |".format(
        summary["task"], summary.get("method", "paper"), summary["seed"],
        summary["successful_agents"], summary["agents"],
        "-" if summary["final_return"] is None else
        f"{summary['final_return']['mean']:.2f} ± {summary['final_return']['std']:.2f}",
        fmt(overall), fmt(statistics.median(reached)) if reached else "-", len(reached),
        sum(a.get("restarts", 0) for a in agents), agent_seconds(run))


print("| task | method | seed | solved | final (solved agents) | median steps to threshold "
      "(over agents that reached it) | restarts | agents' training time |")
print("|---|---|---|---|---|---|---|---|")
for arg in sys.argv[1:]:
    print(row(pathlib.Path(arg)))
