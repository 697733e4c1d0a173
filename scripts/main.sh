#!/usr/bin/env bash
# The README's first command: installs every package, builds, and runs the main job: `refshape
# reproduce` on the shipped defaults (the paper's Figs. 4-6, the strategy comparison, the Pareto
# figure, report.md and a video), written to ./reproduce (or $REFSHAPE_OUT).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
out="${REFSHAPE_OUT:-reproduce}"
./build/release/bin/refshape reproduce --out "$out"
echo "main job done: $out/report.md"
