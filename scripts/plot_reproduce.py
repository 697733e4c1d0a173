#!/usr/bin/env python3
"""Figures of `refshape reproduce` from the CSVs it wrote (experiments/reproduce/figure_data.h): fig4,
fig5, fig6, strategies, pareto as PNG and SVG. Usage: plot_reproduce.py OUT_DIR [FIGURE_DIR] (the
figures go to FIGURE_DIR, default OUT_DIR: refshape gives a temporary folder and moves them into
OUT_DIR). Drawn with refshape's one plotting module (refshape_plot.py, beside this file), as
`refshape plot` draws. Needs matplotlib (Debian: python3-matplotlib, for /usr/bin/python3).

What each figure shows:
  fig4, fig5   per contact velocity (a row), the force readings and the displacement readings (a
               column each) of the protocol's claims against k / ko (log x): the mean over seeds with
               its 95 % interval as error bars, the band over the declared unknowns shaded, the
               paper's choice (50) marked
  fig6         per velocity (a column): the measured force per axis and its largest axis (what the
               claim compares) against the paper's bound, with our peak's band; the displacement
               traces with the paper's number
  strategies   force against displacement per obstacle (linear axes; colour = strategy, marker =
               speed; a point far out is drawn at the edge with its values written)
  pareto       the (k, ko) grid in the (displacement, force) plane: colour = k, marker size = ko,
               lines of equal k, the front, the knee (and whether it is on the grid's edge), the
               paper's (50, 50), 95 % error bars where the grid has replicates
"""
import glob
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import refshape_plot as rp  # noqa: E402  (exits naming python3-matplotlib if matplotlib is missing)
from refshape_plot import num, plt, read_csv  # noqa: E402


# The CSVs' columns carry the sweep summaries' names (metrics as refshape names them, axes by key
# path; a metric M of a point as M_mean, M_ci95_low, M_ci95_high, M_n, M_band_low, M_band_high);
# their labels and units come from the metrics_schema.json that reproduce writes beside them, so
# that the figures, report.md and `refshape plot` use the same words for the same quantity.
V = "trajectory.contact_velocity"
ROBOT_FORCE = "peak_force_true_robot"  # the strategy comparison's force (the whole robot)
DISP = "disp_3d_from_detect"          # ... and its displacement
SCHEMA = {}
FIGURE_DIR = None  # where the figures go; main() sets it
SPEED_MARKERS = ("o", "s", "^", "D", "v", "P")


def load_schema(out):
    path = os.path.join(out, "metrics_schema.json")
    if os.path.exists(path):
        with open(path, encoding="utf-8") as fp:
            SCHEMA.update({m["name"]: m for m in json.load(fp)["metrics"]})


def unit(name):
    m = SCHEMA.get(name)
    return m["unit"] if m else ""


def label(name, unit_override=None):
    """The schema's "label [unit]" (the unit overridden for a scaled axis, e.g. mm)."""
    m = SCHEMA.get(name)
    if m is None:
        return name
    u = m["unit"] if unit_override is None else unit_override
    return m["label"] if u in ("", "1") else "%s [%s]" % (m["label"], u)


def scale_of(name):
    """(factor, unit) for drawing: metres in mm, the rest as they are."""
    return (1000.0, "mm") if unit(name) == "m" else (1.0, None)


def metrics_of(header):
    """The metrics with statistics in a figure CSV, in column order."""
    return [h[:-len("_mean")] for h in header if h.endswith("_mean")]


def header_of(path):
    with open(path, newline="") as fp:
        return fp.readline().strip().split(",")


class OlderFormat(Exception):
    """A figure CSV without the columns this script draws (written by an older refshape)."""


def require(path, names, header=None):
    header = header_of(path) if header is None else header
    missing = [n for n in names if n not in header]
    if missing:
        raise OlderFormat("%s has no column %s" % (os.path.basename(path), ", ".join(missing)))
    return header


def primaries(out, figure):
    """The primary readings of the figure's claims (claims.json, written before the figures), or {}."""
    path = os.path.join(out, "claims.json")
    if not os.path.exists(path):
        return set()
    try:
        with open(path, encoding="utf-8") as fp:
            claims = json.load(fp).get("claims", [])
    except (OSError, ValueError):
        return set()
    return {c.get("reading") for c in claims if c.get("figure") == figure and c.get("primary")}


def save(fig, out, stem):
    rp.save_all(fig, FIGURE_DIR or out, stem)


def mean_series(rows, x_col, metric, scale, name, style):
    rows = sorted(rows, key=lambda r: num(r[x_col]))
    col = lambda suffix: [scale * num(r.get(metric + suffix)) for r in rows]  # noqa: E731
    return {"label": name, "x": [num(r[x_col]) for r in rows], "y": col("_mean"), "low": col("_ci95_low"),
            "high": col("_ci95_high"), "band_low": col("_band_low"), "band_high": col("_band_high"), "style": style}


# ---- Figs. 4 and 5 ------------------------------------------------------------------------------
def sweep_figure(out, name, title, mark):
    path = os.path.join(out, name + ".csv")
    if not os.path.exists(path):
        return
    header = require(path, ["runs"])
    if not metrics_of(header):
        raise OlderFormat("%s has no M_mean column" % os.path.basename(path))
    rows = read_csv(path)
    axes = header[:header.index("runs")]
    param = [a for a in axes if a != V][0]
    short = param.split(".")[-1]  # k or ko
    metrics = metrics_of(header)
    groups = [[m for m in metrics if unit(m) == "N"], [m for m in metrics if unit(m) == "m"]]
    groups = [g for g in groups if g] or [metrics]
    velocities = sorted({num(r[V]) for r in rows}) if V in axes else [None]
    primary_readings = primaries(out, title.split(":")[0])  # "Fig. 4"
    fig, grid = plt.subplots(len(velocities), len(groups), figsize=(6.2 * len(groups), 3.8 * len(velocities)),
                             squeeze=False)
    x_label = short + (" [N s/m]" if short == "k" else " [1/(N s)]")
    for i, v in enumerate(velocities):
        sel = [r for r in rows if v is None or abs(num(r[V]) - v) < 1e-9]
        for j, group in enumerate(groups):
            a = grid[i][j]
            factor, u = scale_of(group[0])
            series = [mean_series(sel, param, m, factor, label(m, u) + (" (primary)" if m in primary_readings else ""),
                                  "o-") for m in group]
            y_label = label(group[0], u) if len(group) == 1 else (
                "force [N]" if unit(group[0]) == "N" else "displacement [%s]" % (u or unit(group[0])))
            rp.draw_means(a, series, x_label, y_label, log_x=True)
            a.axvline(mark, color="grey", ls=":", label="paper's choice %s = %g" % (short, mark))
            if v is not None:
                a.set_title("wooden surface, %g m/s" % v)
            a.legend(fontsize=7)
    fig.suptitle(title + " (mean over seeds, 95 % error bars)")
    save(fig, out, name)


# ---- Fig. 6 -------------------------------------------------------------------------------------
def fig6_summary(out):
    path = os.path.join(out, "fig6_summary.csv")
    return read_csv(path) if os.path.exists(path) else []


def primary(summary, v, u):
    """The primary reading of the Fig. 6 claim at velocity v whose metric has unit u, or None."""
    for r in summary:
        if r["primary"] == "1" and abs(num(r[V]) - v) < 1e-9 and unit(r["metric"]) == u:
            return r
    return None


def fig6(out):
    files = sorted(glob.glob(os.path.join(out, "fig6_*.csv")), key=lambda p: num(os.path.basename(p)[5:-4]))
    files = [f for f in files if math.isfinite(num(os.path.basename(f)[5:-4]))]
    if not files:
        return
    for f in files:
        require(f, ["t_since_contact", "f_x", "f_y", "f_z", "f_any_axis"])
    summary = fig6_summary(out)
    fig, grid = plt.subplots(2, len(files), figsize=(6.2 * len(files), 7.5), squeeze=False)
    for col, path in enumerate(files):
        v = num(os.path.basename(path)[5:-4])
        rows = read_csv(path)
        t = [num(r["t_since_contact"]) for r in rows]
        a = grid[0][col]
        force = primary(summary, v, "N")
        traces = [{"label": lab, "x": t, "y": [num(r[c]) for r in rows], "lw": 0.9}
                  for c, lab in (("f_x", "measured F_x"), ("f_y", "measured F_y"), ("f_z", "measured F_z"))]
        traces.insert(0, {"label": "largest axis max |F_i| (what the claim compares)", "x": t,
                          "y": [num(r["f_any_axis"]) for r in rows], "lw": 2.6, "color": "0.55"})
        rp.draw_traces(a, traces, "time since first touch [s]", "measured force [N]")
        if force is not None:
            paper = num(force["paper"])
            if math.isfinite(paper):
                a.axhline(paper, color="r", ls="--", lw=1.2, label="paper's number: max %.2f N in any direction" % paper)
            lo, hi = num(force["band_low"]), num(force["band_high"])
            if math.isfinite(lo) and math.isfinite(hi):
                a.axhspan(lo, hi, color="C1", alpha=0.2, label="band of our peak (declared unknowns)")
            m, ml, mh = num(force["mean"]), num(force["ci95_low"]), num(force["ci95_high"])
            if math.isfinite(m):
                a.axhline(m, color="C1", lw=1, ls=":",
                          label="our peak, mean over seeds %.3g N" % m +
                          (" [%.3g, %.3g]" % (ml, mh) if math.isfinite(ml) else ""))
        a.set_title("human forearm, %g m/s: %s" % (v, label(force["metric"]) if force else "measured force"))
        a.legend(fontsize=7)
        a = grid[1][col]
        disp = primary(summary, v, "m")
        traces = []
        for c, lw in (("disp_3d_from_detect", 1.8), ("disp_normal_from_detect", 1), ("disp_normal_from_touch", 1),
                      ("disp_lateral_from_detect", 0.8)):
            ys = [1000 * num(r.get(c)) for r in rows]
            if any(math.isfinite(y) for y in ys):
                traces.append({"label": label(c, "mm"), "x": t, "y": ys, "lw": lw})
        rp.draw_traces(a, traces, "time since first touch [s]", "displacement [mm] (normal: + into the arm)")
        if disp is not None:
            paper = num(disp["paper"])
            if math.isfinite(paper):
                a.axhline(1000 * paper, color="r", ls="--", lw=1.2, label="paper's number: %.1f mm" % (1000 * paper))
            lo, hi = num(disp["band_low"]), num(disp["band_high"])
            if math.isfinite(lo) and math.isfinite(hi):
                a.axhspan(1000 * lo, 1000 * hi, color="C0", alpha=0.15, label="band of our maximum (declared unknowns)")
            m, ml, mh = num(disp["mean"]), num(disp["ci95_low"]), num(disp["ci95_high"])
            if math.isfinite(m):
                a.axhline(1000 * m, color="C0", lw=1, ls=":",
                          label="our maximum, mean over seeds %.3g mm" % (1000 * m) +
                          (" [%.3g, %.3g]" % (1000 * ml, 1000 * mh) if math.isfinite(ml) else ""))
        a.set_title("%g m/s: the claim compares %s" % (v, label(disp["metric"], "") if disp else "-"), fontsize=10)
        a.legend(fontsize=7)
    fig.suptitle("Fig. 6: human forearm contact, k = ko = 50 (first replicate's run)")
    save(fig, out, "fig6")


# ---- Strategies ---------------------------------------------------------------------------------
def strategies(out):
    path = os.path.join(out, "strategies.csv")
    if not os.path.exists(path):
        return
    rows = read_csv(path)
    names, speeds = [], []
    for r in rows:
        if r["strategy.type"] not in names:
            names.append(r["strategy.type"])
        if num(r[V]) not in speeds:
            speeds.append(num(r[V]))
    speeds.sort()
    color = {n: "C%d" % (i % 10) for i, n in enumerate(names)}
    marker = {v: SPEED_MARKERS[i % len(SPEED_MARKERS)] for i, v in enumerate(speeds)}
    obstacles = [o for o in ("box", "forearm") if any(r["obstacle.type"] == o for r in rows)]
    fig, axes = plt.subplots(1, max(1, len(obstacles)), figsize=(7 * max(1, len(obstacles)), 5.2), squeeze=False)
    for a, obstacle in zip(axes[0], obstacles):
        points = [{"x": 1000 * num(r[DISP]), "y": num(r[ROBOT_FORCE]), "color": color[r["strategy.type"]],
                   "marker": marker[num(r[V])], "name": "%s %g m/s" % (r["strategy.type"], num(r[V]))}
                  for r in rows if r["obstacle.type"] == obstacle and r["status"] == "ok"]
        rp.draw_points(a, points, label(DISP, "mm"), label(ROBOT_FORCE), units=("mm", "N"))
        for n in names:
            a.plot([], [], "o", color=color[n], label=n)
        for v in speeds:
            a.plot([], [], marker[v], color="grey", label="%g m/s" % v)
        a.set_title({"box": "wooden surface", "forearm": "forearm"}[obstacle])
        a.legend(fontsize=7, ncol=2)
    fig.suptitle("Strategies: force against displacement (obstacle left in place)")
    save(fig, out, "strategies")


# ---- Pareto -------------------------------------------------------------------------------------
def pareto(out):
    path = os.path.join(out, "pareto.csv")
    if not os.path.exists(path):
        return
    header = require(path, ["on_front", "knee"])
    if len(metrics_of(header)) < 2:
        raise OlderFormat("pareto.csv has no M_mean columns")
    rows = read_csv(path)
    k_col, ko_col = header[0], header[1]
    force_m = [m for m in metrics_of(header) if unit(m) == "N"] or metrics_of(header)[:1]
    disp_m = [m for m in metrics_of(header) if unit(m) == "m"] or metrics_of(header)[1:2]
    fm, dm = force_m[0], disp_m[0]
    f = [num(r[fm + "_mean"]) for r in rows]
    d = [1000 * num(r[dm + "_mean"]) for r in rows]
    k = [num(r[k_col]) for r in rows]
    ko = [num(r[ko_col]) for r in rows]
    fig, a = plt.subplots(figsize=(8, 6))
    ko_values = sorted(set(x for x in ko if math.isfinite(x)))
    size = {x: 18 + 110 * i / max(1, len(ko_values) - 1) for i, x in enumerate(ko_values)}  # ko by rank
    for kv in sorted(set(x for x in k if math.isfinite(x))):  # lines of equal k, through ko
        sel = sorted((ko[i], d[i], f[i]) for i in range(len(rows)) if k[i] == kv)
        a.plot([s[1] for s in sel], [s[2] for s in sel], "-", color="grey", lw=0.5, alpha=0.6)
    # The 95 % intervals over seeds, where the grid has replicates.
    def half(col, i, scale, mean):
        lo, hi = scale * num(rows[i].get(col + "_ci95_low")), scale * num(rows[i].get(col + "_ci95_high"))
        return (mean - lo, hi - mean) if math.isfinite(lo) and math.isfinite(hi) else (0.0, 0.0)
    xe = [half(dm, i, 1000.0, d[i]) for i in range(len(rows))]
    ye = [half(fm, i, 1.0, f[i]) for i in range(len(rows))]
    if any(e != (0.0, 0.0) for e in xe + ye):
        a.errorbar(d, f, xerr=[[e[0] for e in xe], [e[1] for e in xe]], yerr=[[e[0] for e in ye], [e[1] for e in ye]],
                   fmt="none", ecolor="grey", elinewidth=0.6, alpha=0.7, zorder=1)
    sc = a.scatter(d, f, c=[math.log10(x) if x > 0 else float("nan") for x in k], cmap="viridis",
                   s=[size.get(x, 18) for x in ko], edgecolors="k", linewidths=0.4, zorder=3)
    fig.colorbar(sc, label="log10 k [N s/m]")
    for x in ko_values:  # the marker size legend
        a.scatter([], [], s=size[x], color="lightgrey", edgecolors="k", linewidths=0.4, label="ko = %.4g" % x)
    front = sorted((dd, ff) for dd, ff, r in zip(d, f, rows) if r["on_front"] == "1")
    if front:
        a.plot([p[0] for p in front], [p[1] for p in front], "k-", lw=1.5, label="Pareto front", zorder=2)
    for dd, ff, r in zip(d, f, rows):
        if r.get("paper_point") == "1":
            a.plot(dd, ff, "r*", ms=16, zorder=4, label="paper: k = %.4g, ko = %.4g" % (num(r[k_col]), num(r[ko_col])))
        if r["knee"] == "1":
            edge = r.get("knee_on_edge") == "1"
            a.plot(dd, ff, "o", mfc="none", mec="orange", mew=2, ms=16, zorder=4,
                   label="knee (k = %.4g, ko = %.4g)%s" % (num(r[k_col]), num(r[ko_col]),
                                                            ": on the grid's edge" if edge else ""))
    a.set_xlabel(label(dm, "mm"))
    a.set_ylabel(label(fm))
    a.set_title("Pareto front of the (k, ko) grid: wooden surface, 0.1 m/s")
    a.grid(True, alpha=0.3)
    a.legend(fontsize=7, ncol=2)
    save(fig, out, "pareto")


def main():
    global FIGURE_DIR
    out = sys.argv[1]
    FIGURE_DIR = sys.argv[2] if len(sys.argv) > 2 else out
    load_schema(out)
    figures = [lambda: sweep_figure(out, "fig4", "Fig. 4: sensitivity to k (ko = 50), wooden surface", 50),
               lambda: sweep_figure(out, "fig5", "Fig. 5: sensitivity to ko (k = 50), wooden surface", 50),
               lambda: fig6(out), lambda: strategies(out), lambda: pareto(out)]
    for draw in figures:
        try:
            draw()
        except OlderFormat as e:  # an older folder's CSV: the other figures are still drawn
            sys.stderr.write("plot_reproduce.py: %s (an older refshape's figure data?): figure skipped\n" % e)


if __name__ == "__main__":
    main()
