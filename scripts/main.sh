#!/usr/bin/env bash
# The README's first command: installs every package, builds, and runs the main job.
# Output goes to ./out (or $REFSHAPE_OUT).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
out="${REFSHAPE_OUT:-out}"
mkdir -p "$out"
# Until the simulator lands (issue 3/4 switch this to `refshape reproduce`), the main job replays the
# shipped force log through the reference shaper.
./build/release/bin/refshape shape --params scenarios/replay/params.yaml \
  --input scenarios/replay/force_log.csv --output "$out/replay_shaped.csv"
echo "main job done: $out/replay_shaped.csv"
