#!/usr/bin/env python3
"""scripts/plot_reproduce.py (the figures of `refshape reproduce`, drawn through refshape_plot.py)
on small hand-made figure CSVs with the columns experiments/reproduce/figure_data.h writes: every
figure is written as PNG and SVG, nothing else (no temporary file) is left, each SVG holds its
title, its axis labels (from metrics_schema.json) and what the figure must show (the paper's numbers,
the band, the knee on the grid's edge, a far-out strategy annotated, the primary reading marked).
Usage: plot_reproduce_check.py [KEEP_DIR] (with KEEP_DIR the figures are kept there)."""
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "plot_reproduce.py")
V = "trajectory.contact_velocity"
SUFFIXES = ("_mean", "_ci95_low", "_ci95_high", "_n", "_band_low", "_band_high")


def write(path, header, rows):
    with open(path, "w", newline="") as fp:
        w = csv.writer(fp)
        w.writerow(header)
        w.writerows(rows)


# (name, unit, label) of the metrics the figures show; each label must reach its figure.
LABELS = [("peak_force_measured", "N", "peak measured force |F|"),
          ("peak_force_measured_any_axis", "N", "peak measured force, any axis"),
          ("disp_3d_from_detect", "m", "displacement 3-D from detection"),
          ("disp_normal_from_detect", "m", "displacement along the normal from detection"),
          ("disp_normal_from_touch", "m", "displacement along the normal from first touch"),
          ("disp_lateral_from_detect", "m", "sideways deviation from detection"),
          ("peak_force_true_robot", "N", "peak true force on the robot |F|")]


def stats(mean, half, band):
    """The six cells of a metric: mean, interval (half width or None), n, band (pair or None)."""
    return [mean, "" if half is None else mean - half, "" if half is None else mean + half,
            3 if half is not None else 1, "" if band is None else band[0], "" if band is None else band[1]]


def make_inputs(out):
    values = [5, 10, 20, 50, 100, 200, 500]
    metrics = ["peak_force_measured", "disp_3d_from_detect", "disp_normal_from_touch"]
    for name, param, replicated in (("fig4", "k", True), ("fig5", "ko", False)):
        rows = []
        for v in ("0.1", "0.2"):
            for x in values:
                f = 2 + float(v) * 10 + math.log10(x)
                d = 0.004 / math.log10(x + 1)
                row = [v, x, 3 if replicated else 1, 3 if replicated else 1]
                # Fig. 4: replicates and a band at the ends; Fig. 5: R = 1 (no interval), no band.
                band = replicated and x in (5, 500)
                row += stats(f, 0.2 if replicated else None, (f - 1, f + 1) if band else None)
                row += stats(d, 0.0005 if replicated else None, (d * 0.8, d * 1.3) if band else None)
                row += stats(-0.5 * d, 0.0003 if replicated else None, None)
                rows.append(row)
        write(os.path.join(out, name + ".csv"),
              [V, "strategy.shaper." + param, "runs", "ok"] + [m + s for m in metrics for s in SUFFIXES], rows)
    for v in ("0.1", "0.3"):
        rows = []
        for i in range(-100, 1001, 2):
            t = i * 1e-3
            f = max(0.0, math.sin(min(t, 0.2) * 15)) if t >= 0 else 0.0
            d = 0.002 * (1 - math.exp(-t / 0.05)) if t >= 0.02 else None
            cell = lambda x: "" if x is None else x  # noqa: E731
            rows.append([2 + t, t, 0.1 * f, -f, 0.05 * f, f, f * 1.006, 0.1 * f, -1.1 * f, 0.05 * f, f * 1.11,
                         cell(d), cell(d and 0.9 * d), 0.001 + (d or 0) if t >= 0 else "", cell(d and 0.1 * d),
                         1e-4 * f])
        write(os.path.join(out, "fig6_%s.csv" % v),
              ["t", "t_since_contact", "f_x", "f_y", "f_z", "f_any_axis", "f_norm", "ft_x", "ft_y", "ft_z", "ft_norm",
               "disp_3d_from_detect", "disp_normal_from_detect", "disp_normal_from_touch", "disp_lateral_from_detect",
               "penetration"], rows)
    summary = []
    for v, pf, pd, role in (("0.1", 0.76, 0.0107, "calibration"), ("0.3", 1.64, 0.0221, "prediction")):
        summary.append(["fig6.force.v" + v, role, v, "peak_force_measured_any_axis", 1, 0, pf, 0.15, 0.9, 0.85, 0.95, 3,
                        0.7, 1.2])
        summary.append(["fig6.force.v" + v, role, v, "peak_force_measured", 0, 0, pf, 0.15, 1.0, 0.9, 1.1, 3, "", ""])
        summary.append(["fig6.disp.v" + v, role, v, "disp_3d_from_detect", 1, 0, pd, 0.25, 0.002, 0.0018, 0.0022, 3,
                        0.0015, 0.003])
        summary.append(["fig6.disp.v" + v, role, v, "disp_normal_from_touch", 0, 1, pd, 0.25, 0.003, "", "", 1, "", ""])
    write(os.path.join(out, "fig6_summary.csv"),
          ["claim", "role", V, "metric", "primary", "magnitude", "paper", "tolerance", "mean", "ci95_low", "ci95_high",
           "n", "band_low", "band_high"], summary)
    rows = []
    for obstacle in ("box", "forearm"):
        for v in ("0.1", "0.2", "0.3"):
            for i, s in enumerate(("shaper", "none", "stop", "impedance", "float")):
                disp = 1.3 if s == "float" and v == "0.3" else 0.001 * (i + 1) * (1 + float(v))
                rows.append([obstacle, v, s, "ok", 1 + i + float(v), 0.5 + i, 0.01, disp])
    write(os.path.join(out, "strategies.csv"),
          ["obstacle.type", V, "strategy.type", "status", "peak_force_true_robot", "peak_force_measured", "impulse",
           "disp_3d_from_detect"], rows)
    rows = []
    for k in values:
        for ko in values:
            f = 5 + math.log10(k) - 0.3 * math.log10(ko)
            d = 0.01 / math.log10(k + 1)
            rows.append([k, ko, 3, 3] + stats(f, 0.1, None) + stats(d, 0.0002, None) +
                        ["1" if ko == 500 else "0", "1" if (k, ko) == (10, 500) else "0", "1",
                         "1" if (k, ko) == (50, 50) else "0"])
    write(os.path.join(out, "pareto.csv"),
          ["strategy.shaper.k", "strategy.shaper.ko", "runs", "ok"] +
          [m + s for m in ("peak_force_measured", "disp_3d_from_detect") for s in SUFFIXES] +
          ["on_front", "knee", "knee_on_edge", "paper_point"], rows)
    # The labels, as reproduce writes them (run_folder schema.h MetricSchemaJson).
    with open(os.path.join(out, "metrics_schema.json"), "w") as fp:
        json.dump({"format": "refshape-metrics-schema-1", "metrics": [
            {"name": n, "unit": u, "label": lab, "meaning": ""} for n, u, lab in LABELS]}, fp)
    # claims.json (written before the figures): which reading is primary.
    with open(os.path.join(out, "claims.json"), "w") as fp:
        json.dump({"claims": [{"id": "fig4.force.v0.1", "figure": "Fig. 4", "reading": "peak_force_measured",
                               "primary": True},
                              {"id": "fig4.disp.v0.1", "figure": "Fig. 4", "reading": "disp_normal_from_touch",
                               "primary": False}]}, fp)


def main():
    keep = sys.argv[1] if len(sys.argv) > 1 else None
    out = keep or tempfile.mkdtemp(prefix="refshape_plot_reproduce_")
    os.makedirs(out, exist_ok=True)
    try:
        make_inputs(out)
        inputs = set(os.listdir(out))
        r = subprocess.run([sys.executable, SCRIPT, out], capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit("plot_reproduce.py failed (%d): %s" % (r.returncode, r.stderr))
        if "Warning" in r.stderr:
            sys.exit("plot_reproduce.py warned: %s" % r.stderr)
        figures = {"fig4": "Fig. 4: sensitivity to k", "fig5": "Fig. 5: sensitivity to ko",
                   "fig6": "human forearm, 0.1 m/s", "strategies": "wooden surface",
                   "pareto": "Pareto front"}
        # What each figure must show: its axis labels (from metrics_schema.json, mm where the axis
        # is scaled), the paper's numbers and choices, the band, the knee's edge, the far-out point.
        shows = {"fig4": ["peak measured force |F| [N] (primary)", "displacement 3-D from detection [mm]",
                          "displacement along the normal from first touch [mm]",
                          "shaded: band over the declared unknowns", "paper's choice k = 50",
                          "wooden surface, 0.2 m/s", "95 % error bars"],
                 "fig5": ["paper's choice ko = 50", "peak measured force |F| [N]"],
                 "fig6": ["human forearm, 0.3 m/s", "paper's number: max 0.76 N in any direction",
                          "paper's number: max 1.64 N in any direction", "paper's number: 10.7 mm",
                          "paper's number: 22.1 mm", "band of our peak (declared unknowns)",
                          "largest axis max |F_i| (what the claim compares)", "measured F_x",
                          "displacement along the normal from first touch [mm]", "sideways deviation from detection [mm]",
                          "our peak, mean over seeds 0.9 N [0.85, 0.95]", "band of our maximum (declared unknowns)",
                          "our maximum, mean over seeds 2 mm [1.8, 2.2]",
                          "0.3 m/s: the claim compares displacement 3-D from detection"],
                 "strategies": ["peak true force on the robot |F| [N]", "displacement 3-D from detection [mm]",
                                "float 0.3 m/s: 1300 mm", "(off scale)", "0.3 m/s", "forearm"],
                 "pareto": ["peak measured force |F| [N]", "displacement 3-D from detection [mm]",
                            "knee (k = 10, ko = 500): on the grid's edge", "paper: k = 50, ko = 50", "ko = 500",
                            "ko = 5", "Pareto front", "log10 k"]}
        expected = inputs | {n + "." + e for n in figures for e in ("png", "svg")}
        written = set(os.listdir(out))
        if written != expected:
            sys.exit("files: %s, expected %s" % (sorted(written), sorted(expected)))
        for name, text in figures.items():
            with open(os.path.join(out, name + ".png"), "rb") as fp:
                if fp.read(8) != b"\x89PNG\r\n\x1a\n":
                    sys.exit(name + ".png is not a PNG")
            with open(os.path.join(out, name + ".svg"), encoding="utf-8") as fp:
                svg = fp.read().replace("&#39;", "'").replace("&amp;", "&").replace("&lt;", "<").replace("&gt;", ">")
            if text not in svg:
                sys.exit("%s.svg does not hold %r" % (name, text))
            for lab in shows.get(name, []):
                if lab not in svg:
                    sys.exit("%s.svg does not hold %r" % (name, lab))
        # The primary mark comes from claims.json: a reading it calls not primary is not marked.
        with open(os.path.join(out, "fig4.svg"), encoding="utf-8") as fp:
            if "from first touch [mm] (primary)" in fp.read():
                sys.exit("fig4.svg marks a reading primary that claims.json does not")
        # An older folder's fig4.csv (the columns of the summary, no statistics): that figure is
        # skipped with a message naming the file, the others are drawn, the script succeeds.
        old = os.path.join(out, "older")
        os.makedirs(old)
        write(os.path.join(old, "fig4.csv"), [V, "strategy.shaper.k", "status", "peak_force_measured"],
              [["0.1", 5, "ok", 3.0], ["0.1", 50, "ok", 4.0]])
        shutil.copy(os.path.join(out, "strategies.csv"), old)
        r = subprocess.run([sys.executable, SCRIPT, old], capture_output=True, text=True)
        if r.returncode != 0 or "fig4.csv has no column runs" not in r.stderr:
            sys.exit("older fig4.csv: exit %d, %s" % (r.returncode, r.stderr))
        if set(os.listdir(old)) != {"fig4.csv", "strategies.csv", "strategies.png", "strategies.svg"}:
            sys.exit("older fig4.csv: files %s" % sorted(os.listdir(old)))
        print("plot_reproduce_check: %d figures ok" % len(figures))
    finally:
        if not keep:
            shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main()
