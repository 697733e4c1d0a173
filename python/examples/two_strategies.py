#!/usr/bin/env python3
"""python/README.md's worked example: the shipped wood contact run with the built-in shaper and with
a strategy written here (stop and back off 5 mm along the force), plotted with matplotlib; then a
small sweep of the shaper's k read as a pandas DataFrame.

    python3 two_strategies.py [OUT_DIR]      (default: ./two_strategies_out)
"""
import os
import sys

import numpy as np

import refshape


class BackOff:
    """Detects with the scenario's gate; then moves the reference 5 mm back along the force of the
    detection over 0.2 s (a smoothstep), and holds it there."""

    def __init__(self, fth, distance=0.005, duration=0.2):
        self.fth, self.distance, self.duration = fth, distance, duration
        self.t_detect = None

    def step(self, tick):
        if self.t_detect is None and np.any(np.abs(tick.f) >= self.fth):
            self.t_detect = tick.t
            self.start = tick.sn.copy()
            self.direction = tick.f / np.linalg.norm(tick.f)
        if self.t_detect is None:
            return tick.sn.copy()
        u = min(1.0, (tick.t - self.t_detect) / self.duration)
        sd = self.start + self.distance * u * u * (3.0 - 2.0 * u) * self.direction
        return refshape.Command(sd, detected=True)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "two_strategies_out"
    os.makedirs(out, exist_ok=True)
    wood = os.path.join(refshape.data_dir(), "scenarios", "wood_contact.yaml")
    scenario = refshape.Scenario(wood, {"record.pose_rate": 0})

    shaper = refshape.run(scenario)
    backoff = refshape.run(scenario, strategy=BackOff(scenario["strategy.shaper.fth"]))
    for r in (shaper, backoff):
        print("%-28s peak force %6.2f %s, displacement %.4f %s, %s" % (
            r.strategy, *r.metric("peak_force_true_sensors"), *r.metric("disp_3d_from_detect"), r.status))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax_f, ax_s) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    for r in (shaper, backoff):
        t = r["t"] - r.metrics["t_contact"]
        ax_f.plot(t, np.hypot(np.hypot(r["ft_x"], r["ft_y"]), r["ft_z"]), label=r.strategy)
        ax_s.plot(t, r["s_y"], label=r.strategy)
    ax_f.set_ylabel("|ft| [N]")
    ax_s.set_ylabel("s_y [m]")
    ax_s.set_xlabel("t - t_contact [s]")
    ax_f.set_xlim(-0.05, 0.6)
    ax_f.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "two_strategies.png"), dpi=120)
    print("figure:", os.path.join(out, "two_strategies.png"))

    sweep = refshape.sweep({"base": wood, "set": {"record.pose_rate": 0, "record.level": "metrics"},
                            "axes": [{"key": "strategy.shaper.k", "values": [20, 50, 100]}]},
                           out=os.path.join(out, "k_sweep"))
    df = sweep.summary
    print(df[["strategy.shaper.k", "peak_force_true_sensors", "disp_3d_from_detect"]].to_string(index=False))
    return sweep.returncode


if __name__ == "__main__":
    sys.exit(main())
