#!/usr/bin/env bash
# `refshape reproduce` (the default scope, --no-video) of two builds on the same machine, in
# alternating pairs (OLD then NEW, REPS times): wall time, user + system CPU and peak RSS of each
# (/usr/bin/time), and the claims of the last pair compared to 1e-6 relative
# (bench/perf/compare_claims.py). Each run goes into its own fresh folder.
# Usage: bash bench/perf/reproduce_pair.sh OLD_REFSHAPE NEW_REFSHAPE [REPS=2] [JOBS=2]
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
old=${1:?usage: reproduce_pair.sh OLD_REFSHAPE NEW_REFSHAPE [REPS] [JOBS]}
new=${2:?usage: reproduce_pair.sh OLD_REFSHAPE NEW_REFSHAPE [REPS] [JOBS]}
reps=${3:-2}
jobs=${4:-2}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python=/usr/bin/python3
[[ -x $python ]] || python=python3
for ((r = 0; r < reps; ++r)); do
  for which in old new; do
    exe=$old
    [[ $which == new ]] && exe=$new
    rm -rf "$work/$which"
    /usr/bin/time -f "%e %U %S %M" -o "$work/time" "$exe" reproduce --out "$work/$which" --jobs "$jobs" --no-video \
      >/dev/null 2>"$work/$which.log" || { echo "$which: reproduce failed (see below)"; tail -5 "$work/$which.log"; exit 1; }
    read -r wall user sys rss <"$work/time"
    printf 'pair %d %s: %.2f s wall, %.2f s CPU (user %.2f + sys %.2f), peak RSS %.1f MB, load %s\n' "$r" "$which" \
      "$wall" "$(echo "$user + $sys" | bc -l)" "$user" "$sys" "$(echo "$rss / 1024" | bc -l)" "$(cut -d' ' -f1 /proc/loadavg)"
  done
done
"$python" "$here/bench/perf/compare_claims.py" "$work/old/claims.json" "$work/new/claims.json" 1e-6
