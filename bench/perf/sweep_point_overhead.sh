#!/usr/bin/env bash
# Per-point overhead of the sweep's fork runner, two builds on the same machine in alternating pairs
# (OLD then NEW, REPS times): a sweep of N points of wood_contact.yaml with `duration: 0.01` (10 ticks:
# almost all of a point is set-up, writing and the sweep's own work) and `record.pose_rate: 0`,
# whole-sweep wall time / N. Prints each pair and the min / median of each build.
# With INSTR=1 it also counts instructions (callgrind, --trace-children=yes) of a 5-point sweep with
# each build: the sweep process's own (planning, bookkeeping, the summary) and each
# forked point's (callgrind counts a forked child from the parent's count at the fork: its own
# figure is its total minus that count), per point; bench/perf/callgrind_phases.py splits them.
# Usage: [INSTR=1] bash bench/perf/sweep_point_overhead.sh OLD_REFSHAPE NEW_REFSHAPE [N=20] [REPS=5] [JOBS=1]
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
old=${1:?usage: sweep_point_overhead.sh OLD_REFSHAPE NEW_REFSHAPE [N] [REPS] [JOBS]}
new=${2:?usage: sweep_point_overhead.sh OLD_REFSHAPE NEW_REFSHAPE [N] [REPS] [JOBS]}
n=${3:-20}
reps=${4:-5}
jobs=${5:-1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sweep_file() {  # $1 = points
  printf 'base: %s\nset: {duration: 0.01, record.pose_rate: 0}\naxes:\n  - {key: strategy.shaper.k, values: [%s]}\n' \
    "$here/scenarios/wood_contact.yaml" "$(seq -s, 30 30 $((30 * $1)))"
}
sweep_file "$n" >"$work/s.yaml"
declare -a old_ms new_ms
for ((r = 0; r < reps; ++r)); do
  for which in old new; do
    exe=$old
    [[ $which == new ]] && exe=$new
    rm -rf "$work/out"
    t0=$(date +%s.%N)
    "$exe" sweep "$work/s.yaml" --out "$work/out" --jobs "$jobs" --runner fork 2>/dev/null
    t1=$(date +%s.%N)
    ms=$(echo "($t1 - $t0) * 1000 / $n" | bc -l)
    if [[ $which == old ]]; then old_ms+=("$ms"); else new_ms+=("$ms"); fi
  done
  printf 'pair %d: old %.1f ms/point, new %.1f ms/point (load %s)\n' "$r" "${old_ms[r]}" "${new_ms[r]}" \
    "$(cut -d' ' -f1 /proc/loadavg)"
done
stats() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {printf "min %.1f median %.1f", a[1], (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
echo "old: $(stats "${old_ms[@]}") ms/point"
echo "new: $(stats "${new_ms[@]}") ms/point"
if [[ ${INSTR:-0} == 1 ]]; then
  python=/usr/bin/python3
  [[ -x $python ]] || python=python3
  sweep_file 5 >"$work/s5.yaml"
  for which in old new; do
    exe=$old
    [[ $which == new ]] && exe=$new
    mkdir -p "$work/cg-$which"
    rm -rf "$work/out"
    valgrind --tool=callgrind --trace-children=yes --callgrind-out-file="$work/cg-$which/callgrind.out.%p" \
      "$exe" sweep "$work/s5.yaml" --out "$work/out" --jobs 1 --runner fork >/dev/null 2>&1
    echo "== $which"
    "$python" "$here/bench/perf/callgrind_phases.py" "$work/cg-$which" 5
  done
fi
