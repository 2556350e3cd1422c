#!/usr/bin/env python3
"""The cost of one control step of exported C policies: one markdown row per policy file.

Usage: bench/c_step_cost.py [--ncp build/ncp] [--steps 200000] TASK LABEL=FILE [LABEL=FILE ...]

For each policy (a circuit or a network file, as `ncp train` writes them) it runs
`ncp export TASK --circuit FILE`, builds examples/embedded against the export (CMake,
Release), records the observations of one episode of the policy (`ncp trace`) and feeds them
to the example's `step_timing`: once natively (p50 and p99 of single timed steps, on this
machine and its load) and once under `valgrind --tool=callgrind --toggle-collect=NAME_step`,
whose count of executed instructions (the step and the libm calls it makes) does not depend
on the machine's load. The operation counts are the exporter's.
"""
import argparse
import csv
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "embedded"


def run(command, **kwargs):
    result = subprocess.run(command, capture_output=True, text=True, **kwargs)
    if result.returncode != 0:
        sys.exit(f"c_step_cost: {' '.join(map(str, command))} failed:\n{result.stderr}")
    return result


def observations(trace_csv, out_csv):
    """The trace's obs columns, one row per step, as examples/embedded reads them."""
    with open(trace_csv) as f:
        rows = list(csv.reader(f))
    columns = [i for i, name in enumerate(rows[0]) if re.fullmatch(r"obs\d+", name)]
    with open(out_csv, "w") as f:
        for row in rows[1:]:
            f.write(",".join(row[i] for i in columns) + "\n")
    return len(rows) - 1


def cost(ncp, task, label, policy, steps, work):
    name = "exported"  # not "policy": the example's own aliases are POLICY_*
    scratch = work / re.sub(r"[^A-Za-z0-9_-]", "_", label)  # make cannot take ':' in paths
    exported = scratch / "exported"
    export = run([ncp, "export", task, "--circuit", policy, "--name", name, "--out", exported])
    kind = re.search(r"^policy: (.*)$", export.stdout, re.M).group(1)
    per_step = re.search(r"^per step: (.*)$", export.stdout, re.M).group(1)
    build = scratch / "build"
    run(["cmake", "-S", EXAMPLE, "-B", build, f"-DNCP_EXPORT_DIR={exported}",
         f"-DNCP_EXPORT_NAME={name}", "-DCMAKE_BUILD_TYPE=Release"])
    run(["cmake", "--build", build])
    trace = scratch / "trace.csv"
    run([ncp, "trace", task, "--circuit", policy, "--out", trace])
    obs = scratch / "obs.csv"
    rows = observations(trace, obs)
    with open(obs) as rows_in:
        timing = run([build / "step_timing", str(steps)], stdin=rows_in).stdout
    p50 = re.search(r"p50 (\d+) ns", timing).group(1)
    p99 = re.search(r"p99 (\d+) ns", timing).group(1)
    instructions = "(no valgrind)"
    if shutil.which("valgrind"):
        counted = 10000
        with open(obs) as rows_in:
            grind = run(["valgrind", "--tool=callgrind",
                         f"--callgrind-out-file={scratch / 'cg.out'}",
                         f"--toggle-collect={name}_step", build / "step_timing", str(counted)],
                        stdin=rows_in)
        collected = int(re.search(r"Collected : (\d+)", grind.stderr).group(1))
        instructions = f"{collected / counted:,.0f}"
    return f"| {label} | {kind} | {per_step} | {instructions} | {p50} / {p99} ns | {rows} |"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ncp", default=str(ROOT / "build" / "ncp"))
    parser.add_argument("--steps", type=int, default=200000)
    parser.add_argument("task")
    parser.add_argument("policies", nargs="+", metavar="LABEL=FILE")
    args = parser.parse_args()
    print("| policy | kind | operations per step (exporter) | instructions per step (callgrind) "
          "| p50 / p99, this machine | episode steps replayed |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for item in args.policies:
            label, sep, policy = item.partition("=")
            if not sep or not label or not policy:
                sys.exit(f"c_step_cost: '{item}': expected LABEL=FILE")
            if not pathlib.Path(policy).exists():
                sys.exit(f"c_step_cost: {label}: no file {policy}")
            print(cost(args.ncp, args.task, label, policy, args.steps, pathlib.Path(tmp)),
                  flush=True)


if __name__ == "__main__":
    main()
