#!/usr/bin/env bash
# Regenerates README.md's reproduction summary (the block between its reproduce-summary markers) from
# the claims.json of a `refshape reproduce` run, in one command:
#
#   bash scripts/update_readme_summary.sh [OUT | CLAIMS.json]
#
# With an argument (a reproduce folder or its claims.json), that claims.json is first copied to
# docs/reproduction/claims.json (the committed one); without, the committed one is used. The block is
# made by experiments/reproduce/claims.h's ReproductionSummaryMarkdown through the developer tool
# `readme_summary` (tests/experiments/readme_summary_tool.cc), built here in BUILD_DIR (default
# build/dev, configured as in README.md "Building by hand"). claims_tests checks that the README's
# block is what this makes of docs/reproduction/claims.json: commit both together.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build/dev}
committed=$root/docs/reproduction/claims.json
if [ $# -ge 1 ]; then
  src=$1
  [ -d "$src" ] && src=$src/claims.json
  if [ ! -f "$src" ]; then
    echo "update_readme_summary.sh: $src: no such claims.json (give a reproduce folder or its claims.json)" >&2
    exit 2
  fi
  if [ "$(realpath "$src")" != "$(realpath "$committed")" ]; then
    mkdir -p "$(dirname "$committed")"
    cp "$src" "$committed"
  fi
fi
cmake --build "$build" --target readme_summary >/dev/null
"$build/tests/readme_summary" "$committed" "$root/README.md"
echo "README.md: reproduction summary regenerated from docs/reproduction/claims.json"
