#!/usr/bin/env bash
# The hardening half of CI (README "Reliability"): the whole test suite a second time, built by
# clang 14 under AddressSanitizer + UndefinedBehaviorSanitizer (the `asan` preset; any report fails
# the test), then every fuzz target of tests/fuzz/ for a bounded time.
#   Usage: scripts/hardening.sh [FUZZ_SECONDS_PER_TARGET (default 60)]
set -euo pipefail
cd "$(dirname "$0")/.."
fuzz_seconds="${1:-60}"
t0=$(date +%s)
bash scripts/setup.sh
bash scripts/build.sh asan
t1=$(date +%s)
ctest --preset asan -j"$(nproc)"
t2=$(date +%s)
bash scripts/fuzz.sh "$fuzz_seconds"
t3=$(date +%s)
echo "hardening.sh: asan build $((t1 - t0)) s, asan tests $((t2 - t1)) s, fuzzing $((t3 - t2)) s"
