#!/usr/bin/env bash
# Fuzz campaigns (tests/fuzz/README.md): builds the libFuzzer harnesses with clang 14
# (ASan + UBSan) in build-fuzz/ and runs each for SECONDS (default 600), NCP_JOBS (default:
# the cores) at a time.
#   scripts/fuzz.sh [SECONDS] [HARNESS...]     e.g. scripts/fuzz.sh 60 ncp bnn
# SECONDS 0 only builds them (`ctest --test-dir build-fuzz` then runs each over its seeds).
# New inputs go to build-fuzz/corpus/HARNESS/ (kept between campaigns, never in the
# repository); a failing input is saved as build-fuzz/artifacts/HARNESS-crash-*. Exits nonzero
# if any harness found a crash, a failed check, a leak, a timeout or a sanitizer report.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(ncp bnn task set observations trace checkpoint network)
reference=${NCP_REFERENCE_DIR:-$(pwd)/../shared/reference}

echo "== fuzz build (clang 14, ASan + UBSan + libFuzzer) =="
CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DNCP_FUZZ=ON -DNCP_WERROR=ON \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DNCP_BUILD_TESTS=OFF -DNCP_BUILD_BENCH=OFF \
  -DNCP_BUILD_PYTHON=OFF -DNCP_WITH_MPI=OFF -DNCP_REFERENCE_DIR="$reference" >/dev/null
# shellcheck disable=SC2046
cmake --build build-fuzz -j "${NCP_JOBS:-$(nproc)}" --target $(printf 'fuzz_%s ' "${harnesses[@]}")
[ "$seconds" -gt 0 ] || exit 0

seeds_of() {
  case $1 in
    ncp) echo circuits ;;
    task) echo tasks ;;
    bnn) echo tests/fuzz/seeds/bnn; [ -d "$reference" ] && echo "$reference" ;;
    *) echo "tests/fuzz/seeds/$1" ;;
  esac
}
dict_of() {
  case $1 in
    ncp | bnn | task | set) echo "-dict=tests/fuzz/dicts/$1.dict" ;;
  esac
}

mkdir -p build-fuzz/artifacts
# One campaign per harness, NCP_JOBS (default: the cores) at a time; each writes its own log
# and result line, printed in the harnesses' order once all have ended.
fuzz_one() {
  local h=$1 corpus=build-fuzz/corpus/$1 log=build-fuzz/fuzz-$1.log result runs
  mkdir -p "$corpus"
  # shellcheck disable=SC2046
  if ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    build-fuzz/fuzz/fuzz_$h -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 \
      -max_len=8192 -print_final_stats=1 -artifact_prefix="build-fuzz/artifacts/$h-" \
      $(dict_of "$h") "$corpus" $(seeds_of "$h") >"$log" 2>&1; then
    result=ok
  else
    result="FAILED (see $log)"
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  echo "fuzz_$h: ${seconds}s, ${runs:-?} executions, corpus $(ls "$corpus" | wc -l) files: $result" \
    >"build-fuzz/fuzz-$h.result"
}
parallel=${NCP_JOBS:-$(nproc)}
echo "== fuzzing ${#harnesses[@]} harnesses for ${seconds}s each, $parallel at a time =="
for h in "${harnesses[@]}"; do
  rm -f "build-fuzz/fuzz-$h.result"
  while [ "$(jobs -rp | wc -l)" -ge "$parallel" ]; do wait -n || true; done
  fuzz_one "$h" &
done
wait
echo "== summary =="
for h in "${harnesses[@]}"; do
  cat "build-fuzz/fuzz-$h.result" 2>/dev/null || echo "fuzz_$h: no result (see build-fuzz/fuzz-$h.log)"
done | tee build-fuzz/fuzz-summary.txt
! grep -qv ': ok$' build-fuzz/fuzz-summary.txt
