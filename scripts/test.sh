#!/usr/bin/env bash
# The README's second command: installs every package, builds, and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
ctest --preset release -j"$(nproc)"
