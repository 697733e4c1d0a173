#!/usr/bin/env python3
"""Writes scenarios/replay/force_log.csv: a synthetic force log as a robot would record it, for the
offline-replay example (`refshape shape`). The nominal reference is the paper's quintic from P0 to P1
at 0.1 m/s peak speed (d = 3.64 s); at t = 1.5 s a person bumps the fingertip: a 250 ms half-sine of
1.6 N along +y (environment on robot) and 0.4 N along +z, measured with an OptoForce-like sensor
(5 mN white noise, 2.5 mN resolution, seeded). Deterministic: same file on every run."""
import math
import os
import random

OUT = os.path.join(os.path.dirname(__file__), "..", "scenarios", "replay", "force_log.csv")


def main():
    rng = random.Random(1)
    d = 0.364 / 0.1
    rows = ["t,sn_x,sn_y,sn_z,f_x,f_y,f_z"]
    for i in range(0, 4001):
        t = i * 1e-3
        u = min(max(t / d, 0.0), 1.0)
        p = 10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5
        sn = (-0.852, 0.094 - 0.194 * p, 0.501)
        pulse = math.sin(math.pi * (t - 1.5) / 0.25) if 1.5 <= t <= 1.75 else 0.0
        f_true = (0.0, 1.6 * pulse, 0.4 * pulse)
        f = [round((fi + rng.gauss(0, 0.005)) / 0.0025) * 0.0025 for fi in f_true]
        rows.append("%.3f,%.17g,%.17g,%.17g,%.4f,%.4f,%.4f" % (t, *sn, *f))
    with open(OUT, "w") as fp:
        fp.write("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
