#!/usr/bin/env bash
# The main job after the build: train an ensemble on the default task with the default search
# method, evaluate the best circuit against the untrained one, draw its episode and its neurons'
# activity, and say what was learned. Usage: scripts/demo.sh [NCP_BINARY] [OUT_DIR]
# NCP_DEMO_TASK, NCP_DEMO_AGENTS and NCP_DEMO_ITERATIONS change the task and the budget.
set -euo pipefail
ncp=${1:-build/ncp}
out=${2:-runs/quickstart}
task=${NCP_DEMO_TASK:-parking}
agents=${NCP_DEMO_AGENTS:-8}
iterations=${NCP_DEMO_ITERATIONS:-10000}

if [ -e "$out/run.json" ]; then
  echo "== $out holds an earlier demo run: continuing it (--resume) =="
  resume=--resume
else
  resume=
fi
echo "== training $agents agents on $task for $iterations iterations =="
"$ncp" train "$task" --agents "$agents" --iterations "$iterations" --seed 1 --out "$out" $resume
echo
echo "== the best circuit against the untrained one, on fresh episodes =="
"$ncp" run "$task" --json >"$out/untrained.json"
"$ncp" run "$task" --circuit "$out/best.ncp" --json >"$out/best.json"
"$ncp" run "$task" --circuit "$out/best.ncp"
echo
echo "== drawing the best circuit's episode and its neurons =="
"$ncp" plot episode "$task" --circuit "$out/best.ncp" --out "$out/best-episode"
"$ncp" plot activity "$task" --circuit "$out/best.ncp" --out "$out/best-activity"
echo
echo "== what was learned =="
/usr/bin/python3 - "$out" <<'EXPLAIN'
import json, sys
out = sys.argv[1]
untrained = json.load(open(f"{out}/untrained.json"))
best = json.load(open(f"{out}/best.json"))
summary = json.load(open(f"{out}/summary.json"))
which = "environment return" if "environment" in summary["per_agent"][0]["final_return"] else "return"
print(f"Task {summary['task']}: {best['description']}.")
print(f"Untrained, the circuit's mean {which} is {untrained['criterion_return']:.3f}; the best of "
      f"the {summary['agents']} trained circuits scores {best['criterion_return']:.3f} over "
      f"{best['episodes']} fresh episode(s), and the task counts {summary['success_threshold']:g} "
      f"or more as solved:")
if best["success"]:
    print("solved: the circuit learned the task.")
elif best["trap"]:
    print(f"not solved: it is stuck in {best['trap']}.")
else:
    print("not solved yet: train longer (--iterations) or with more agents (--agents).")
solved = summary["successful_agents"]
restarts = sum(a["restarts"] for a in summary["per_agent"])
print(f"{solved} of {summary['agents']} agents solved it (method {summary['method']}, "
      f"{restarts} restart(s) of stalled searches).")
print(f"Episode animation: {out}/best-episode.gif; neuron activity: {out}/best-activity.png "
      f"(time constants: {out}/best-activity-time-constants.png).")
EXPLAIN
echo
"$ncp" circuit show "$out/best.ncp" | head -n 14
echo "(full circuit: $ncp circuit show $out/best.ncp; curves: $ncp plot curves $out)"
