#!/usr/bin/env python3
"""The paper's reference shaper (docs/law.md, eqs. 2-11) written in Python, run in refshape's tick
loop in place of the C++ shaper, and compared with the C++ shaper's run of the same scenario.

    python3 shaper_in_python.py [SCENARIO.yaml]     (default: the shipped wood contact)

Prints the largest difference over every recorded column; exit 1 if it exceeds 1e-12.
The same discrete-time contract as shaper/reference_shaper.h, operation for operation:
  Df_i = F_i if |F_i| >= fth else 0                          (2)
  latched at an earlier sample: x_i += dt Df_i / k_i, z_i += dt ko_i |Df_i|   (4), (5)
  the first sample with some Df_i != 0 latches: x = sn, nothing integrated
  not latched: x = sn, z = 0
  If_i = S(z_i / delta), S the quintic (or cubic) switch     (6)-(11)
  sd_i = (1 - If_i) sn_i + If_i x_i                           (3)
"""
import os
import sys

import numpy as np

import refshape


def switch(kind, u):
    if not u > 0.0:
        return 0.0
    if u >= 1.0:
        return 1.0
    if kind == "cubic":
        return u * u * (3.0 - 2.0 * u)
    return u * u * u * (10.0 + u * (-15.0 + 6.0 * u))


def per_axis(v):
    return [float(x) for x in v] if isinstance(v, list) else [float(v)] * 3


class PythonShaper:
    """refshape's strategy interface: step(tick) -> sd, or a refshape.Command."""

    def __init__(self, scenario):
        self.fth = float(scenario["strategy.shaper.fth"])
        self.inv_k = [1.0 / k for k in per_axis(scenario["strategy.shaper.k"])]
        self.ko = per_axis(scenario["strategy.shaper.ko"])
        self.inv_delta = 1.0 / float(scenario["strategy.shaper.delta"])
        self.switching = scenario["strategy.shaper.switching"]
        self.t_prev = None
        self.latched = False
        self.x = [0.0, 0.0, 0.0]
        self.z = [0.0, 0.0, 0.0]

    def step(self, tick):
        t, sn, f = tick.t, tick.sn.tolist(), tick.f.tolist()
        dt = 0.0 if self.t_prev is None else t - self.t_prev
        self.t_prev = t
        fth = self.fth
        df = [fi if (fi >= fth or fi <= -fth) else 0.0 for fi in f]
        if self.latched:
            for i in range(3):
                self.x[i] += dt * df[i] * self.inv_k[i]
                self.z[i] += dt * self.ko[i] * abs(df[i])
        elif any(d != 0.0 for d in df):
            self.latched = True
            self.x = list(sn)
        else:
            self.x = list(sn)
            self.z = [0.0, 0.0, 0.0]
        if_ = [switch(self.switching, zi * self.inv_delta) for zi in self.z]
        sd = [(1.0 - if_[i]) * sn[i] + if_[i] * self.x[i] for i in range(3)]
        return refshape.Command(sd, detected=self.latched, z=list(self.z), if_=if_, x=list(self.x))


def largest_difference(a, b):
    """max |a - b| over every column both runs record (NaN equal to NaN)."""
    worst, where = 0.0, ""
    for name in a.columns:
        x, y = a[name].astype(float), b[name].astype(float)
        both_nan = np.isnan(x) & np.isnan(y)
        d = np.where(both_nan, 0.0, np.abs(x - y))
        d = np.where(np.isnan(d), np.inf, d)
        if d.size and d.max() > worst:
            worst, where = float(d.max()), name
    return worst, where


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(refshape.data_dir(), "scenarios", "wood_contact.yaml")
    scenario = refshape.Scenario(path, {"strategy.type": "shaper"})
    ours = refshape.run(scenario, strategy=PythonShaper(scenario))
    theirs = refshape.run(scenario)
    worst, where = largest_difference(ours, theirs)
    print("C++ shaper: %s, peak force %.4f N, t_detect %.4f s; Python shaper: %s, peak force %.4f N, run in %.2f s"
          % (theirs.status, theirs.metrics["peak_force_true_sensors"], theirs.metrics["t_detect"],
             ours.status, ours.metrics["peak_force_true_sensors"], ours.wall_time))
    print("largest difference over %d columns and %d ticks: %.3g (%s)" % (len(ours.columns), len(ours["t"]), worst,
                                                                        where or "-"))
    return 0 if worst <= 1e-12 and ours.ok and theirs.ok else 1


if __name__ == "__main__":
    sys.exit(main())
