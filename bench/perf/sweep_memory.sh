#!/usr/bin/env bash
# Memory of a long sweep with the fork runner: N points of wood_contact.yaml, `duration: 0.05`
# (50 ticks of the real simulator, Bullet; every point the same world, a new shaper gain each),
# metrics only (record.level: metrics), --jobs JOBS. Every SECONDS the sampler reads the sweep
# process's VmRSS and VmHWM and each running point's VmHWM (/proc/PID/status), and how many points
# have finished (rows of timing.csv). Prints the sweep's peak RSS, the largest peak of a forked
# point seen, and the sweep's RSS against the points done (from 10 % of N on: the growth per point
# is the least-squares slope). Usage: bash bench/perf/sweep_memory.sh REFSHAPE [N=10000] [JOBS=2] [SECONDS=1]
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
exe=${1:?usage: sweep_memory.sh REFSHAPE [N] [JOBS] [SECONDS]}
n=${2:-10000}
jobs=${3:-2}
period=${4:-1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf 'base: %s\nset: {duration: 0.05, record.pose_rate: 0, record.level: metrics}\naxes:\n  - {key: strategy.shaper.k, values: [%s]}\n' \
  "$here/scenarios/wood_contact.yaml" "$(seq -s, 1 1 "$n")" >"$work/s.yaml"
"$exe" sweep "$work/s.yaml" --out "$work/out" --jobs "$jobs" --yes --progress-seconds 1e9 >/dev/null 2>"$work/log" &
sweep=$!
kb() { awk -v k="$2:" '$1 == k {print $2}' "/proc/$1/status" 2>/dev/null || true; }
: >"$work/samples"
child_peak=0
t0=$(date +%s.%N)
while kill -0 "$sweep" 2>/dev/null; do
  rss=$(kb "$sweep" VmRSS)
  hwm=$(kb "$sweep" VmHWM)
  for c in $(cat "/proc/$sweep/task/$sweep/children" 2>/dev/null); do
    h=$(kb "$c" VmHWM)
    [[ -n $h && $h -gt $child_peak ]] && child_peak=$h
  done
  done_n=0
  [[ -f $work/out/timing.csv ]] && done_n=$(($(wc -l <"$work/out/timing.csv") - 1))
  [[ -n $rss ]] && echo "$done_n $rss $hwm" >>"$work/samples"
  sleep "$period"
done
wait "$sweep" || true
t1=$(date +%s.%N)
tail -1 "$work/log"
python=/usr/bin/python3
[[ -x $python ]] || python=python3
"$python" - "$work/samples" "$n" "$child_peak" "$(echo "$t1 - $t0" | bc -l)" <<'PY'
import sys
rows = [tuple(int(x) for x in l.split()) for l in open(sys.argv[1]) if l.strip()]
n, child_peak, wall = int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
peak = max(r[2] for r in rows)
done = max(r[0] for r in rows)
print(f"{done} of {n} points finished in {wall:.0f} s; sweep process: peak RSS (VmHWM) {peak / 1024:.1f} MB; "
      f"largest peak RSS of a forked point seen: {child_peak / 1024:.1f} MB ({len(rows)} samples)")
tail = [(d, r) for d, r, _ in rows if d >= n // 10]
for frac in (0.1, 0.25, 0.5, 0.75, 1.0):
    near = [r for r in rows if r[0] >= frac * n * 0.999]
    if near:
        print(f"  after {near[0][0]:6d} points: sweep RSS {near[0][1] / 1024:.1f} MB")
if len(tail) >= 2:
    mx = sum(d for d, _ in tail) / len(tail)
    my = sum(r for _, r in tail) / len(tail)
    sxx = sum((d - mx) ** 2 for d, _ in tail)
    slope = sum((d - mx) * (r - my) for d, r in tail) / sxx if sxx else 0.0
    print(f"  growth of the sweep's RSS from {n // 10} points on: {slope * 1024:.2f} bytes per point "
          f"(least squares over {len(tail)} samples; {slope * 1000 / 1024:.3f} MB per 1000 points)")
PY
