#!/usr/bin/env python3
"""The one plotting module of refshape (matplotlib): the figures of `refshape plot` and, through
scripts/plot_reproduce.py, those of `refshape reproduce`.

    refshape_plot.py SPEC.json      draw the figure a spec describes (written by `refshape plot`)

The spec (JSON) has a "kind" and an "out" file (.png or .svg):
  traces   "x_label", "x_from", "x_to" (null: no limit), "panels": [{"y_label", "series": [{"name",
           "columns", "norm"}]}], "runs": [{"label", "csv" (a run's timeseries.csv), "x_column",
           "x_offset"}]: a colour per run, a line style per series of a panel; a series with "norm"
           is the Euclidean norm of its columns; x = x_column - x_offset.
  lines    "title", "x_label", "log_x", "x_categories" (null, or the names of x = 0, 1, ...),
           "panels": [{"y_label", "lines": [{"label", "x", "y"}]}]
  heatmap  "title", "x_label", "y_label", "x_ticks", "y_ticks",
           "panels": [{"label", "values": [[...] per y tick]}]   (null: no value)
Figures are written atomically: under a temporary name beside "out", then renamed. SVG text stays
text (searchable, editable). Needs matplotlib (Debian: python3-matplotlib, for /usr/bin/python3).
"""
import csv
import json
import math
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.stderr.write("refshape_plot.py: matplotlib is missing: install python3-matplotlib "
                     "(Debian: apt-get install python3-matplotlib), or run it with a python3 that has it\n")
    sys.exit(1)

matplotlib.rcParams["svg.fonttype"] = "none"  # text as text, not as paths
matplotlib.rcParams["svg.hashsalt"] = "refshape"  # the same figure gives the same SVG

LINE_STYLES = ("-", "--", ":", "-.")


def num(s):
    """A finite float from a CSV cell, else nan (empty, null, not a number)."""
    try:
        v = float(s)
        return v if math.isfinite(v) else float("nan")
    except (TypeError, ValueError):
        return float("nan")


def read_csv(path):
    """A CSV with a header as a list of dicts (text cells)."""
    with open(path, newline="") as fp:
        return list(csv.DictReader(fp))


def read_columns(path, names):
    """The named columns of a CSV with a header, as lists of floats (nan where not a number)."""
    with open(path, newline="") as fp:
        reader = csv.reader(fp)
        header = next(reader)
        missing = [n for n in names if n not in header]
        if missing:
            raise SystemExit("refshape_plot.py: %s has no column %s" % (path, ", ".join(missing)))
        at = [header.index(n) for n in names]
        out = {n: [] for n in names}
        for row in reader:
            for n, i in zip(names, at):
                out[n].append(num(row[i]) if i < len(row) else float("nan"))
    return out


def _write(fig, path, dpi):
    folder, name = os.path.split(path)
    ext = os.path.splitext(name)[1].lower().lstrip(".")
    tmp = os.path.join(folder, ".%s.tmp-%d" % (name, os.getpid()))
    try:
        fig.savefig(tmp, format=ext, dpi=dpi, metadata={"Date": None} if ext == "svg" else None)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def save(fig, path, dpi=130):
    """Writes the figure to path (format from its extension) under a temporary name, then renames."""
    fig.tight_layout()
    _write(fig, path, dpi)
    plt.close(fig)


def save_all(fig, folder, stem, exts=("png", "svg"), dpi=130):
    """The same figure as folder/stem.png and folder/stem.svg (each written as save() does)."""
    fig.tight_layout()
    for ext in exts:
        _write(fig, os.path.join(folder, stem + "." + ext), dpi)
    plt.close(fig)


def draw_lines(ax, lines, x_label, y_label, log_x=False, x_categories=None):
    """Lines of (x, y) points: [{"label", "x", "y", "style" (default "o-")}]; gaps where y is nan."""
    for line in lines:
        ys = [float("nan") if y is None else y for y in line["y"]]
        ax.plot(line["x"], ys, line.get("style", "o-"), label=line.get("label") or None)
    if log_x:
        ax.set_xscale("log")
    if x_categories:
        ax.set_xticks(range(len(x_categories)))
        ax.set_xticklabels(x_categories, rotation=30 if max(len(c) for c in x_categories) > 6 else 0)
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.grid(True, which="both", alpha=0.3)


def draw_traces(ax, traces, x_label, y_label):
    """Time series: [{"label", "x", "y", and optionally "style", "color", "lw"}]."""
    for tr in traces:
        kwargs = {k: tr[k] for k in ("color", "lw") if k in tr}
        ax.plot(tr["x"], tr["y"], tr.get("style", "-"), label=tr.get("label"), **kwargs)
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.grid(True, alpha=0.3)


def _nan(v):
    return float("nan") if v is None else v


def draw_means(ax, series, x_label, y_label, log_x=False, band_label="shaded: band over the declared unknowns"):
    """Means with 95 % error bars and a shaded band: [{"label", "x", "y", "low", "high", "band_low",
    "band_high", and optionally "style", "color"}] (lists; nan where a value is absent: no bar, no
    band there). The first band drawn carries `band_label` in the legend."""
    labelled = False
    for i, s in enumerate(series):
        color = s.get("color", "C%d" % (i % 10))
        x = s["x"]
        y = [_nan(v) for v in s["y"]]
        bl = [_nan(v) for v in s.get("band_low", [None] * len(x))]
        bh = [_nan(v) for v in s.get("band_high", [None] * len(x))]
        # The band where it ran: shaded between neighbouring points that have it, a translucent bar
        # at a point whose neighbours have none (a band over the ends of a sweep only).
        has = [math.isfinite(a) and math.isfinite(b) for a, b in zip(bl, bh)]
        for j in range(len(x)):
            if not has[j]:
                continue
            lab = None if labelled else band_label
            if j + 1 < len(x) and has[j + 1]:
                ax.fill_between(x[j:j + 2], bl[j:j + 2], bh[j:j + 2], color=color, alpha=0.18, lw=0, label=lab)
            elif not (j > 0 and has[j - 1]):
                ax.vlines(x[j], bl[j], bh[j], color=color, alpha=0.25, lw=9, label=lab)
            else:
                continue
            labelled = True
        lo = [yy - _nan(v) if math.isfinite(_nan(v)) else float("nan") for yy, v in zip(y, s.get("low", [None] * len(x)))]
        hi = [_nan(v) - yy if math.isfinite(_nan(v)) else float("nan") for yy, v in zip(y, s.get("high", [None] * len(x)))]
        if any(math.isfinite(v) for v in lo + hi):
            lo = [v if math.isfinite(v) else 0.0 for v in lo]  # no interval there: no bar
            hi = [v if math.isfinite(v) else 0.0 for v in hi]
            ax.errorbar(x, y, yerr=[lo, hi], fmt=s.get("style", "o-"), color=color, capsize=3, ms=4, lw=1.2,
                        label=s.get("label"))
        else:
            ax.plot(x, y, s.get("style", "o-"), color=color, ms=4, lw=1.2, label=s.get("label"))
    if log_x:
        ax.set_xscale("log")
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.grid(True, which="both", alpha=0.3)


def _bulk_limit(values, factor=4.0):
    """The upper limit of an axis that shows the bulk of `values` (>= 0) when a few lie far out
    (beyond `factor` times the upper quartile; at most a quarter of the points): (limit, True);
    else (None, False)."""
    finite = sorted(v for v in values if math.isfinite(v) and v >= 0)
    if len(finite) < 4:
        return None, False
    q = finite[(3 * len(finite)) // 4]
    inside = [v for v in finite if v <= factor * q]
    if q <= 0 or len(inside) == len(finite) or len(finite) - len(inside) > len(finite) // 4:
        return None, False
    return 1.15 * max(inside), True


def draw_points(ax, points, x_label, y_label, cut_x=True, cut_y=False, units=("", "")):
    """A scatter on linear axes from 0: [{"x", "y", "color", "marker", "name"}]. On an axis with
    cut_x / cut_y, the few points far out (_bulk_limit) are drawn at the axis' edge as an arrow head
    with their name and values written beside them, so that the bulk stays readable without a log
    scale (`units`: written after the values, e.g. ("mm", "N"))."""
    x_lim, x_cut = _bulk_limit([p["x"] for p in points]) if cut_x else (None, False)
    y_lim, y_cut = _bulk_limit([p["y"] for p in points]) if cut_y else (None, False)
    for p in points:
        x, y = p["x"], p["y"]
        if not (math.isfinite(x) and math.isfinite(y)):
            continue
        out_x = x_cut and x > x_lim
        out_y = y_cut and y > y_lim
        if out_x or out_y:
            xe = 0.97 * x_lim if out_x else x
            ye = 0.97 * y_lim if out_y else y
            ax.plot(xe, ye, ">" if out_x else "^", color=p["color"], ms=9, mec="k", mew=0.5)
            ax.annotate("%s: %.4g %s, %.4g %s (off scale)" % (p.get("name", ""), x, units[0], y, units[1]), (xe, ye),
                        fontsize=7,
                        xytext=(-6, 6), textcoords="offset points", ha="right")
        else:
            ax.plot(x, y, p.get("marker", "o"), color=p["color"], ms=7, mec="k", mew=0.5)
    ax.set_xlim(left=0, right=x_lim)
    ax.set_ylim(bottom=0, top=y_lim)
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.grid(True, alpha=0.3)


def draw_heatmap(fig, ax, values, x_ticks, y_ticks, x_label, y_label, label):
    """A grid of values (rows = y ticks) with a colour bar; cells without a value stay blank."""
    import numpy as np
    grid = np.ma.masked_invalid(np.array([[float("nan") if v is None else v for v in row] for row in values],
                                         dtype=float))
    im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
    fig.colorbar(im, ax=ax, label=label)
    ax.set_xticks(range(len(x_ticks)))
    ax.set_xticklabels(x_ticks)
    ax.set_yticks(range(len(y_ticks)))
    ax.set_yticklabels(y_ticks)
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    if len(x_ticks) * len(y_ticks) <= 144:
        finite = grid.compressed()
        mid = (finite.min() + finite.max()) / 2 if finite.size else 0
        for yi, row in enumerate(values):
            for xi, v in enumerate(row):
                if v is not None:
                    ax.text(xi, yi, "%.4g" % v, ha="center", va="center", fontsize=8,
                            color="black" if v > mid else "white")


def plot_traces(spec):
    panels, runs = spec["panels"], spec["runs"]
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 1.2 + 2.6 * len(panels)), sharex=True, squeeze=False)
    data = []
    for run in runs:
        names = sorted({run["x_column"]} | {c for p in panels for s in p["series"] for c in s["columns"]})
        data.append(read_columns(run["csv"], names))
    lo = -math.inf if spec.get("x_from") is None else spec["x_from"]
    hi = math.inf if spec.get("x_to") is None else spec["x_to"]
    for k, (p, (ax,)) in enumerate(zip(panels, axes)):
        traces = []
        for i, (run, cols) in enumerate(zip(runs, data)):
            xs = [x - run["x_offset"] for x in cols[run["x_column"]]]
            keep = [n for n, x in enumerate(xs) if lo <= x <= hi]
            for j, s in enumerate(p["series"]):
                if s["norm"]:
                    ys = [math.sqrt(sum(v * v for v in vals)) for vals in zip(*(cols[c] for c in s["columns"]))]
                else:
                    ys = cols[s["columns"][0]]
                ys = [ys[n] for n in keep]
                if len(runs) == 1:
                    label = s["name"]
                elif len(p["series"]) == 1:
                    label = run["label"]
                else:
                    label = "%s: %s" % (run["label"], s["name"])
                traces.append({"label": label, "x": [xs[n] for n in keep], "y": ys, "color": "C%d" % (i % 10),
                               "style": LINE_STYLES[j % len(LINE_STYLES)], "lw": 1.2})
        draw_traces(ax, traces, "", p["y_label"])
        # A colour is a run in every panel: one legend suffices, unless the panels' series differ.
        if k == 0 or len(p["series"]) > 1 or len(runs) == 1:
            ax.legend(fontsize=8)
    axes[-1][0].set_xlabel(spec["x_label"])
    save(fig, spec["out"])


def plot_lines(spec):
    panels = spec["panels"]
    fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 4.5), squeeze=False)
    for p, ax in zip(panels, axes[0]):
        draw_lines(ax, p["lines"], spec["x_label"], p["y_label"], spec.get("log_x"), spec.get("x_categories"))
        if any(line.get("label") for line in p["lines"]):
            ax.legend(fontsize=8)
    if spec.get("title"):
        fig.suptitle(spec["title"])
    save(fig, spec["out"])


def plot_heatmap(spec):
    panels = spec["panels"]
    fig, axes = plt.subplots(1, len(panels), figsize=(1.5 + 5.5 * len(panels), 4.8), squeeze=False)
    for p, ax in zip(panels, axes[0]):
        draw_heatmap(fig, ax, p["values"], spec["x_ticks"], spec["y_ticks"], spec["x_label"], spec["y_label"],
                     p["label"])
        ax.set_title(p["label"])
    if spec.get("title"):
        fig.suptitle(spec["title"])
    save(fig, spec["out"])


def main(argv):
    if len(argv) != 2:
        sys.exit("usage: refshape_plot.py SPEC.json (written by `refshape plot`)")
    with open(argv[1]) as fp:
        spec = json.load(fp)
    kinds = {"traces": plot_traces, "lines": plot_lines, "heatmap": plot_heatmap}
    if spec.get("kind") not in kinds:
        sys.exit("refshape_plot.py: %s: unknown kind %r; allowed: %s" % (argv[1], spec.get("kind"), ", ".join(kinds)))
    kinds[spec["kind"]](spec)


if __name__ == "__main__":
    main(sys.argv)
