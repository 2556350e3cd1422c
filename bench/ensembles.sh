#!/usr/bin/env bash
# 12-agent ensemble runs of the paper's tasks (docs/results.md, "Ensembles"): one `ncp train`
# per task with the budget given here, one after another, each resumable (run the script
# again after an interruption). Prints the wall time of each run and Table 2 from its
# summary.json.
#   bench/ensembles.sh OUT_ROOT TASK:ITERATIONS [TASK:ITERATIONS ...]
# e.g. bench/ensembles.sh /work/runs parking:20000 cartpole-rllab:2000
set -euo pipefail
ncp="${NCP:-$(dirname "$0")/../build/ncp}"
root="$1"
mkdir -p "$root"
shift
for spec in "$@"; do
  task="${spec%%:*}"
  iterations="${spec##*:}"
  out="$root/$task-$iterations"
  resume=()
  [[ -e "$out/run.json" ]] && resume=(--resume)
  start=$(date +%s)
  "$ncp" train "$task" --iterations "$iterations" --out "$out" "${resume[@]}" > "$out.log" 2>&1
  seconds=$(( $(date +%s) - start ))
  python3 - "$out/summary.json" "$task" "$iterations" "$seconds" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
ok = [a for a in s["per_agent"] if a["success"]]
def ms(v):
    import statistics
    return f"{statistics.fmean(v):.2f} +- {statistics.pstdev(v):.2f}" if v else "-"
print(f"{sys.argv[2]}: {sys.argv[3]} iterations x {s['agents']} agents, {sys.argv[4]} s wall; "
      f"success {len(ok)}/{len(s['per_agent'])}; final (successful) {ms([a['final_mean'] for a in ok])}; "
      f"average over training (successful) {ms([a['average_over_training'] for a in ok])}; "
      f"best final {max(a['final_mean'] for a in s['per_agent']):.2f}")
PY
done
