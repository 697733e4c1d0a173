#!/usr/bin/env python3
"""Runs the protocol's calibration grid on its own and prints the best points.
Runs `refshape sweep scenarios/paper/calibrate_forearm.yaml`, then ranks the points by the protocol's
objective (scenarios/paper/protocol.yaml, docs/protocol.md "Calibration"), sum_sq_log_error:
  J = ln(F / 0.76)^2 + ln(d / 0.0107)^2
(F: peak_force_measured_any_axis, the largest axis of the measured force; d: disp_3d_from_detect, the
3-D displacement from the detection: the primary readings of the two calibration targets). It changes
nothing: the shipped human keeps the sourced defaults of ForearmConfig (docs/models.md); `refshape
reproduce` runs the same grid as its calibration stage and sets the chosen point in fig6_human.
Usage: calibrate_forearm.py [REFSHAPE_BINARY] [OUT_DIR]"""
import csv
import math
import os
import subprocess
import sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
exe = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build", "release", "bin", "refshape")
out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(root, "sweeps", "calibrate_forearm")
subprocess.run([exe, "sweep", os.path.join(root, "scenarios", "paper", "calibrate_forearm.yaml"), "--out", out],
               check=True)
rows = list(csv.DictReader(open(os.path.join(out, "summary.csv"))))
scored = []
for r in rows:
    if r["status"] != "ok":
        continue
    f = float(r["peak_force_measured_any_axis"])
    d = float(r["disp_3d_from_detect"])
    scored.append((math.log(f / 0.76) ** 2 + math.log(d / 0.0107) ** 2, f, d, r))
scored.sort(key=lambda s: s[0])  # stable: the first in index order on a tie, as the protocol
axes = [k for k in rows[0] if k.startswith("obstacle.")]  # the grid's parameters (summary.csv columns)
print("rank  J      F[N]   disp[m]  " + "  ".join(a.split(".")[-1] for a in axes))
for i, (j, f, d, r) in enumerate(scored[:8]):
    print("%-5d %-6.3f %-6.3f %-8.4f " % (i + 1, j, f, d) + "  ".join("%.4g" % float(r[a]) for a in axes))
