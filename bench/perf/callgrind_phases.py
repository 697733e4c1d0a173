#!/usr/bin/env python3
"""Splits the instructions of a fork-runner sweep recorded by callgrind --trace-children=yes
(one callgrind.out.PID per process in DIR) into the sweep process's own work and each forked
point's, per point. The sweep is the file of the lowest pid; every other file is a forked point.
Callgrind counts a forked child from its parent's count at the fork, so a point's own work is read
from functions only a point runs (inclusive): the run of the point (the fork runner's call), its
Simulation set-up, of which the plant's build, its tick loop and its
run folder. Usage: python3 bench/perf/callgrind_phases.py DIR POINTS"""
import glob
import os
import re
import subprocess
import sys

SWEEP = [
    ("sweep process, total", r"PROGRAM TOTALS"),
    ("  Launch (resolve + write the point, fork)", r"SweepEngine::Launch\("),
    ("    ResolvePoint (the point's scenario, YAML)", r"experiments::ResolvePoint\["),
    ("    fork (ChildProcess; user instructions only)", r"ChildProcess::ChildProcess\(std::function<int \(\)>"),
    ("  ClassifyEndedRun (verify the folder, read metrics.json)", r"experiments::ClassifyEndedRun\("),
    ("    VerifyRunFolder (CRCs)", r"run_folder::VerifyRunFolder\("),
    ("  WriteSummary (summary.csv, timing.csv)", r"SweepEngine::WriteSummary\("),
]
POINT = [
    ("point, total of its own (the fork runner's call)", r"RunPointInThisProcess\(.*\)::\{lambda\(refshape::experiments::PointRun const&\)#1\}::operator\(\)\(refshape::experiments::PointRun const&\) const::\{lambda\(\)#1\}::operator\(\)\(\) const"),
    ("  Simulation set-up", r"sim::Simulation::Simulation\("),
    ("    its plant (the world build)", r"sim::Simulation::Impl::MakePlant\("),
    ("  Simulation::Run (the tick loop)", r"sim::Simulation::Run\(\)"),
    ("  WriteRunFolder", r"run_folder::WriteRunFolder\(std::filesystem"),
]


def inclusive(path):
    out = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", path],
                         capture_output=True, text=True, check=True).stdout
    rows = []
    for line in out.splitlines():
        m = re.match(r"\s*([\d,]+)\s+(?:\([^)]*\)\s+)?(.*)", line)
        if m:
            rows.append((int(m.group(1).replace(",", "")), m.group(2)))
    return rows


def cost(rows, pattern):
    best = 0
    for n, name in rows:
        if re.search(pattern, name):
            best = max(best, n)
    return best


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    files = sorted(glob.glob(os.path.join(sys.argv[1], "callgrind.out.*")),
                   key=lambda f: int(f.rsplit(".", 1)[1]))
    points = int(sys.argv[2])
    sweep, children = files[0], files[1:]
    rows = inclusive(sweep)
    for label, pat in SWEEP:
        print(f"{label:64s} {cost(rows, pat) / points / 1e6:8.2f} M per point")
    sums = [0] * len(POINT)
    for f in children:
        r = inclusive(f)
        for k, (_, pat) in enumerate(POINT):
            sums[k] += cost(r, pat)
    for k, (label, _) in enumerate(POINT):
        print(f"{label:64s} {sums[k] / max(len(children), 1) / 1e6:8.2f} M per point")
    print(f"({len(children)} forked points)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
