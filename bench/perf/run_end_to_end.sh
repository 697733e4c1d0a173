#!/usr/bin/env bash
# A whole `refshape run` as a user runs it (start-up, loading, the tick loop, writing and verifying
# the run folder, exit), timed end to end, REPS times: wall clock (time.perf_counter around the
# process) and CPU (the child's user + sys from getrusage, microsecond resolution). With a second
# binary the two alternate (A B A B ...) so that both see the same load, and each pair's ratio B/A
# is printed. The real-time factor is the scenario's simulated duration over the process's wall time.
# Then, when valgrind is installed (INSTRUCTIONS=0 skips it), each binary's whole process once under
# callgrind: the instruction count of every phase (start-up before main, loading the scenario, the
# world's set-up, the tick loop and its physics step, metrics, writing and verifying the folder),
# the load-independent figure; the wall-clock figures move with the host's load.
# Usage: bash bench/perf/run_end_to_end.sh [SCENARIO] [REPS=10] [REFSHAPE_A] [REFSHAPE_B]
#   e.g. OLD against NEW: bash bench/perf/run_end_to_end.sh scenarios/wood_contact.yaml 10 OLD NEW
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
scenario=${1:-$here/scenarios/wood_contact.yaml}
reps=${2:-10}
a=${3:-$here/build/release/bin/refshape}
b=${4:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
instructions=${INSTRUCTIONS:-1}
command -v valgrind >/dev/null && command -v callgrind_annotate >/dev/null || instructions=0
/usr/bin/python3 - "$scenario" "$reps" "$work" "$instructions" "$a" $b <<'PY'
import json, os, re, resource, shutil, statistics, subprocess, sys, time
scenario, reps, work, instructions = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4] == "1"
binaries = sys.argv[5:]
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
results = [[] for _ in binaries]  # by position: A and B may be the same file (a null comparison)
for r in range(reps):
    line = []
    for i, exe in enumerate(binaries):
        results[i].append(run(exe, os.path.join(work, "out")))
        line.append("wall %.3f s cpu %.3f s" % results[i][-1])
    if len(binaries) == 2:
        (wa, ca), (wb, cb) = results[0][-1], results[1][-1]
        line.append("B/A wall %.3f cpu %.3f" % (wb / wa, cb / ca))
    print("rep %d: " % r + " | ".join(line))
print("simulated: %g s; load average: %s" % (sim, " ".join(open("/proc/loadavg").read().split()[:3])))
for name, exe, res in zip("AB", binaries, results):
    walls = [w for w, _ in res]
    cpus = [c for _, c in res]
    print("%s %s: wall min %.3f median %.3f s, cpu min %.3f median %.3f s, real time %.1fx (min wall) "
          "%.1fx (median wall), %.1fx (min cpu)" % (name, exe, min(walls), statistics.median(walls),
          min(cpus), statistics.median(cpus), sim / min(walls), sim / statistics.median(walls), sim / min(cpus)))
if len(binaries) == 2:
    pairs = [(b[0] / a[0], b[1] / a[1]) for a, b in zip(results[0], results[1])]
    print("B/A paired: wall median %.3f, cpu median %.3f" % (statistics.median(p[0] for p in pairs),
                                                          statistics.median(p[1] for p in pairs)))
if not instructions:
    sys.exit(0)
# Inclusive instruction counts of the phases' functions (callgrind_annotate --inclusive=yes).
PHASES = [  # (name, pattern of the function) in the order of a run
    ("main", r"\?\?\?:main \["),
    ("load the scenario", r"refshape::sim::LoadScenario\("),
    ("set-up (robot, world, start posture)", r"refshape::sim::Simulation::Simulation\("),
    ("tick loop", r"refshape::sim::TickLoop::Run\(\)"),
    ("  physics step", r"refshape::sim::(Plant|MujocoPlant)::Step\(\)"),
    ("metrics", r"refshape::run_folder::ComputeMetrics\("),
    ("resolved scenario text", r"refshape::sim::ResolvedScenarioYaml"),
    ("write the run folder", r"refshape::run_folder::WriteRunFolder\("),
    ("  verify it (read back)", r"refshape::run_folder::VerifyRunFolder\("),
]
def count(exe):
    out = os.path.join(work, "cg.out")
    shutil.rmtree(os.path.join(work, "cg"), ignore_errors=True)
    subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=" + out, exe, "run", scenario,
                    "--out", os.path.join(work, "cg")], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    text = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", out], check=True,
                          capture_output=True, text=True).stdout
    found = {}
    for line in text.splitlines():
        m = re.match(r"\s*([0-9,]+)\s+\([ 0-9.]+%\)\s+(.*)$", line)
        if not m:
            continue
        n, what = int(m.group(1).replace(",", "")), m.group(2)
        if what.startswith("PROGRAM TOTALS"):
            found["total"] = n
        for name, pattern in PHASES:
            if re.search(pattern, what):
                found[name] = max(found.get(name, 0), n)
    found["start-up and exit (outside main)"] = found["total"] - found.get("main", 0)
    tick = found.get("tick loop", 0)
    found["  the rest of the tick (IK, controller, sensors, record)"] = tick - found.get("  physics step", 0)
    return found
counts = [count(exe) for exe in binaries]
rows = ["total", "start-up and exit (outside main)"] + [n for n, _ in PHASES[1:5]] + \
       ["  the rest of the tick (IK, controller, sensors, record)"] + [n for n, _ in PHASES[5:]]
print("instructions (callgrind, whole process, millions):")
print("%-58s" % "phase" + "".join("%10s" % n for n in "AB"[:len(binaries)]) +
      ("%10s" % "B/A" if len(binaries) == 2 else ""))
for r in rows:
    v = [c.get(r, 0) / 1e6 for c in counts]
    print("%-58s" % r + "".join("%10.1f" % x for x in v) +
          ("%10.3f" % (v[1] / v[0]) if len(v) == 2 and v[0] > 0 else ""))
PY
