#!/usr/bin/env bash
# 12-agent ensemble runs of the paper's tasks (docs/results.md, "Ensembles"): one `ncp train`
# per task with the budget given here, one after another, each resumable (run the script
# again after an interruption). Prints the wall time of each run and Table 2 from its
# summary.json.
#   [NCP_METHOD=paper|restarts] [NCP_SEED=S] bench/ensembles.sh OUT_ROOT TASK:ITERATIONS ...
# e.g. NCP_METHOD=paper bench/ensembles.sh /work/runs parking:20000 cartpole-rllab:2000
# (without NCP_METHOD: the task's method, by default "restarts").
set -euo pipefail
ncp="${NCP:-$(dirname "$0")/../build/ncp}"
method="${NCP_METHOD:-}"
seed="${NCP_SEED:-1}"
root="$1"
mkdir -p "$root"
shift
for spec in "$@"; do
  task="${spec%%:*}"
  iterations="${spec##*:}"
  out="$root/$task-$iterations${method:+-$method}-s$seed"
  options=(--iterations "$iterations" --seed "$seed" --out "$out")
  [[ -n "$method" ]] && options+=(--method "$method")
  [[ -e "$out/run.json" ]] && options+=(--resume)
  start=$(date +%s)
  "$ncp" train "$task" "${options[@]}" > "$out.log" 2>&1
  seconds=$(( $(date +%s) - start ))
  python3 - "$out/summary.json" "$task" "$iterations" "$seconds" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
ok = [a for a in s["per_agent"] if a["success"]]
def ms(v):
    import statistics
    return f"{statistics.fmean(v):.2f} +- {statistics.pstdev(v):.2f}" if v else "-"
print(f"{sys.argv[2]} ({s['method']}, seed {s['seed']}): {sys.argv[3]} iterations x {s['agents']} agents, {sys.argv[4]} s wall; "
      f"success {len(ok)}/{len(s['per_agent'])}; final (successful) {ms([a['final_mean'] for a in ok])}; "
      f"average over training (successful) {ms([a['average_over_training'] for a in ok])}; "
      f"best final {max(a['final_mean'] for a in s['per_agent']):.2f}")
PY
done
