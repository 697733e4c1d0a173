#!/usr/bin/env bash
# A whole `refshape run` as a user runs it (start-up, loading, the tick loop, writing and verifying
# the run folder, exit), timed end to end, REPS times: wall clock (time.perf_counter around the
# process) and CPU (the child's user + sys from getrusage, microsecond resolution). With a second
# binary the two alternate (A B A B ...) so that both see the same load, and each pair's ratio B/A
# is printed. The real-time factor is the scenario's simulated duration over the process's wall time.
# Usage: bash bench/perf/run_end_to_end.sh [SCENARIO] [REPS=10] [REFSHAPE_A] [REFSHAPE_B]
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
scenario=${1:-$here/scenarios/wood_contact.yaml}
reps=${2:-10}
a=${3:-$here/build/release/bin/refshape}
b=${4:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 - "$scenario" "$reps" "$work" "$a" $b <<'PY'
import json, os, resource, shutil, statistics, subprocess, sys, time
scenario, reps, work, binaries = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4:]
def run(exe, out):
    shutil.rmtree(out, ignore_errors=True)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([exe, "run", scenario, "--out", out], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
for exe in binaries:  # warm the page cache; the simulated time from the metrics
    run(exe, os.path.join(work, "warm"))
sim = json.load(open(os.path.join(work, "warm", "metrics.json")))["simulated_time"]
results = {exe: [] for exe in binaries}
for r in range(reps):
    line = []
    for exe in binaries:
        results[exe].append(run(exe, os.path.join(work, "out")))
        line.append("wall %.3f s cpu %.3f s" % results[exe][-1])
    if len(binaries) == 2:
        (wa, ca), (wb, cb) = results[binaries[0]][-1], results[binaries[1]][-1]
        line.append("B/A wall %.3f cpu %.3f" % (wb / wa, cb / ca))
    print("rep %d: " % r + " | ".join(line))
print("simulated: %g s; load average: %s" % (sim, " ".join(open("/proc/loadavg").read().split()[:3])))
for name, exe in zip("AB", binaries):
    walls = [w for w, _ in results[exe]]
    cpus = [c for _, c in results[exe]]
    print("%s %s: wall min %.3f median %.3f s, cpu min %.3f median %.3f s, real time %.1fx (min wall) "
          "%.1fx (median wall), %.1fx (min cpu)" % (name, exe, min(walls), statistics.median(walls),
          min(cpus), statistics.median(cpus), sim / min(walls), sim / statistics.median(walls), sim / min(cpus)))
if len(binaries) == 2:
    pairs = [(b[0] / a[0], b[1] / a[1]) for a, b in zip(results[binaries[0]], results[binaries[1]])]
    print("B/A paired: wall median %.3f, cpu median %.3f" % (statistics.median(p[0] for p in pairs),
                                                          statistics.median(p[1] for p in pairs)))
PY
