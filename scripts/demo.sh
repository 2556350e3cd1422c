#!/usr/bin/env bash
# The main job after the build: train a small ensemble on the default task, then evaluate
# the best circuit and show what it learned. Usage: scripts/demo.sh [NCP_BINARY] [OUT_DIR]
# NCP_DEMO_TASK, NCP_DEMO_AGENTS and NCP_DEMO_ITERATIONS change the budget.
set -euo pipefail
ncp=${1:-build/ncp}
out=${2:-runs/quickstart}
task=${NCP_DEMO_TASK:-mountaincar-gym}
agents=${NCP_DEMO_AGENTS:-2}
iterations=${NCP_DEMO_ITERATIONS:-400}

if [ -e "$out/run.json" ]; then
  echo "== $out holds an earlier demo run: continuing it (--resume) =="
  resume=--resume
else
  resume=
fi
echo "== training $agents agents on $task for $iterations iterations =="
"$ncp" train "$task" --agents "$agents" --iterations "$iterations" --seed 1 --out "$out" $resume
echo
echo "== the best circuit, evaluated on 100 fresh episodes =="
"$ncp" run "$task" --circuit "$out/best.ncp" --episodes 100
echo
"$ncp" circuit show "$out/best.ncp" | head -n 14
echo "(full circuit: $ncp circuit show $out/best.ncp; curves: $out/agent-*/curve.csv)"
