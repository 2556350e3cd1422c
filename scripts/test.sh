#!/usr/bin/env bash
# The test command (README, .ci/run): installs what is missing, builds with warnings as
# errors, runs every test, then again under AddressSanitizer + UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
jobs=$(nproc)

echo "== release build (warnings as errors) =="
cmake -S . -B build -G Ninja -DNCP_WERROR=ON -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$jobs"
ctest --test-dir build -j "$jobs" --output-on-failure --timeout 900

# MPI runs are covered by the release build; Open MPI's own allocations are not ASan-clean.
# -O1 -g1 (line tables: what a sanitizer's stack trace needs) compiles in about 0.6 of the
# CPU time of RelWithDebInfo's -O2 -g, the bulk of this script's time on 2 cores.
echo "== AddressSanitizer + UBSan build =="
cmake -S . -B build-asan -G Ninja -DNCP_WERROR=ON -DNCP_SANITIZE=ON \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DNCP_BUILD_BENCH=OFF -DNCP_WITH_MPI=OFF \
  >/dev/null
cmake --build build-asan -j "$jobs"
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan -j "$jobs" --output-on-failure --timeout 1800

# The fuzz harnesses (tests/fuzz/README.md): built with clang 14 + ASan/UBSan + libFuzzer, run
# once over their seeds, then fuzzed briefly each (NCP_FUZZ_SECONDS, default 20; long
# campaigns: scripts/fuzz.sh 600).
echo "== fuzz harnesses (clang 14, libFuzzer, ASan + UBSan) =="
NCP_JOBS=$jobs scripts/fuzz.sh 0
ctest --test-dir build-fuzz -j "$jobs" --output-on-failure --timeout 300
NCP_JOBS=$jobs scripts/fuzz.sh "${NCP_FUZZ_SECONDS:-20}"
