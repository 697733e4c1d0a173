#!/usr/bin/env python3
"""The one plotting module of refshape (matplotlib): the figures of `refshape plot` and, through
scripts/plot_reproduce.py, those of `refshape reproduce`.

    refshape_plot.py SPEC.json      draw the figure a spec describes (written by `refshape plot`)

The spec (JSON) has a "kind" and an "out" file (.png or .svg):
  traces   "x_label", "x_from", "x_to" (null: no limit), "marks" (bool), "panels": [{"y_label",
           "series": [{"name", "columns", "norm"}]}], "runs": [{"label", "csv" (a run's
           timeseries.csv), "x_column", "x_offset", and with marks "t_contact", "t_detect" (s, null:
           none) and "surfaces" (per panel: null or {"column", "offset"}: the obstacle's surface
           along the panel's axis is column + offset)}]: each run its own colour x dash pair
           (RUN_STYLES: 70 distinct), a series with "norm" is the Euclidean norm of its columns;
           x = x_column - x_offset. With marks: a circle on each trace at first touch, a triangle
           at detection (x_column t only), the surface as a thin dotted line in the run's colour.
  lines    "title", "x_label", "log_x", "x_categories" (null, or the names of x = 0, 1, ...),
           "interval" (null, or what the error bars are, for the legend),
           "panels": [{"y_label", "lines": [{"label", "x", "y", and optionally "low", "high"}]}]:
           numeric x as lines with error bars; categories as points with error bars, no line,
           the hues side by side
  heatmap  "title", "x_label", "y_label", "x_ticks", "y_ticks",
           "panels": [{"label", "values": [[...] per y tick]}]   (null: no value)
Numeric tick labels are the shortest that tell the values apart (short_labels); log axes label
the 2 and 5 of every decade too.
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
# A run's colour and dash: colour i mod 10 and dash i mod 7 together, so that runs 0..69 all differ
# (10 and 7 are coprime), neighbours differ in both, and identical traces still show each other
# through the gaps of their dashes.
COLOURS = tuple("C%d" % i for i in range(10))
DASHES = ("-", (0, (6, 2)), (0, (1.5, 1.5)), (0, (6, 2, 1.5, 2)), (0, (10, 3)), (0, (3, 1, 1, 1, 1, 1)),
          (0, (1.5, 4)))
RUN_STYLES = len(COLOURS) * len(DASHES)
MARK_LABELS = ("first touch", "detection", "obstacle surface")


def run_style(i):
    """(colour, dash) of the i-th run: distinct for i < RUN_STYLES, then repeating."""
    return COLOURS[i % len(COLOURS)], DASHES[i % len(DASHES)]


def _round_sig(v, p):
    """v rounded to p significant digits, written positionally (no exponent) when 1e-4 <= |v| < 1e7."""
    if v == 0 or not math.isfinite(v):
        return "0" if v == 0 else str(v)
    if not 1e-4 <= abs(v) < 1e7:
        return ("%." + str(max(p - 1, 0)) + "e") % v
    digits = p - 1 - int(math.floor(math.log10(abs(v))))
    r = round(v, digits)
    if digits <= 0:
        return "%d" % int(r)
    text = ("%." + str(digits) + "f") % r
    return text.rstrip("0").rstrip(".") if "." in text else text


def short_labels(values, tolerance=0.02):
    """The shortest labels that tell `values` apart: the fewest significant digits (the same for all)
    at which distinct values get distinct labels and each label is within `tolerance` (relative) of
    its value; at most 6 digits. Text that is not a number is kept."""
    try:
        nums = [float(v) for v in values]
    except (TypeError, ValueError):
        return [str(v) for v in values]
    distinct = len(set(nums))
    for p in range(1, 7):
        labels = [_round_sig(v, p) for v in nums]
        close = all(v == 0 or abs(float(t) - v) <= tolerance * abs(v) for t, v in zip(labels, nums))
        if len(set(labels)) == distinct and close:
            return labels
    return [_round_sig(v, 6) for v in nums]


def _short_tick(v, _pos=None):
    return short_labels([v], tolerance=1e-9)[0]


def format_x_axis(ax, log_x):
    """Numeric x ticks in their short form; a log axis also labels 2 and 5 of each decade."""
    from matplotlib import ticker
    if log_x:
        ax.set_xscale("log")
        ax.xaxis.set_major_locator(ticker.LogLocator(base=10))
        ax.xaxis.set_minor_locator(ticker.LogLocator(base=10, subs=(2.0, 5.0)))
        ax.xaxis.set_minor_formatter(ticker.FuncFormatter(_short_tick))
    ax.xaxis.set_major_formatter(ticker.FuncFormatter(_short_tick))
    ax.tick_params(axis="x", which="minor", labelsize=8)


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


def draw_lines(ax, lines, x_label, y_label, log_x=False, x_categories=None, interval=None):
    """A metric against an axis: [{"label", "x", "y", optionally "low", "high" (the interval's ends,
    null: none there) and "style"}]; gaps where y is nan. Numeric x: lines through the points, with
    error bars where an interval is given. Categorical x (`x_categories`: the names of x = 0, 1,
    ...): points with error bars and no line (categories have no order to join), the lines of a hue
    side by side around each category. `interval` names the error bars in the legend."""
    n = max(len(lines), 1)
    width = 0.6 if x_categories else 0.0  # the span of a category the hues share
    bars = False
    for i, line in enumerate(lines):
        ys = [float("nan") if y is None else y for y in line["y"]]
        xs = list(line["x"])
        if x_categories and n > 1:
            xs = [x - width / 2 + width * (i + 0.5) / n for x in xs]
        lo = [_nan(v) for v in line.get("low") or [None] * len(xs)]
        hi = [_nan(v) for v in line.get("high") or [None] * len(xs)]
        err_lo = [y - v if math.isfinite(v) and math.isfinite(y) else 0.0 for y, v in zip(ys, lo)]
        err_hi = [v - y if math.isfinite(v) and math.isfinite(y) else 0.0 for y, v in zip(ys, hi)]
        fmt = "o" if x_categories else line.get("style", "o-")
        colour = COLOURS[i % len(COLOURS)]
        if any(e > 0 for e in err_lo + err_hi):
            bars = True
            ax.errorbar(xs, ys, yerr=[err_lo, err_hi], fmt=fmt, color=colour, capsize=3, ms=5, lw=1.2,
                        label=line.get("label") or None)
        else:
            ax.plot(xs, ys, fmt, color=colour, ms=5, lw=1.2, label=line.get("label") or None)
    if x_categories:
        ax.set_xticks(range(len(x_categories)))
        ax.set_xticklabels(x_categories, rotation=30 if max(len(c) for c in x_categories) > 6 else 0,
                           ha="right" if max(len(c) for c in x_categories) > 6 else "center")
        ax.set_xlim(-0.5, len(x_categories) - 0.5)
    else:
        format_x_axis(ax, log_x)
    if bars and interval:
        ax.plot([], [], " ", label="error bars: " + interval)  # a legend row naming the bars
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.grid(True, which="both", alpha=0.3)
    return bars


def draw_traces(ax, traces, x_label, y_label):
    """Time series: [{"label", "x", "y", and optionally "style" (a format string or a dash tuple),
    "color", "lw"}]."""
    for tr in traces:
        kwargs = {k: tr[k] for k in ("color", "lw") if k in tr}
        style = tr.get("style", "-")
        if isinstance(style, (tuple, list)):
            ax.plot(tr["x"], tr["y"], linestyle=tuple(style) if isinstance(style, list) else style,
                    label=tr.get("label"), **kwargs)
        else:
            ax.plot(tr["x"], tr["y"], style, label=tr.get("label"), **kwargs)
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
    format_x_axis(ax, log_x)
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
    """A grid of values (rows = y ticks) with a colour bar labelled `label`; cells without a value
    stay blank. Numeric ticks in their short form (short_labels), at most ~12 labelled per axis."""
    import numpy as np
    grid = np.ma.masked_invalid(np.array([[float("nan") if v is None else v for v in row] for row in values],
                                         dtype=float))
    im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
    bar = fig.colorbar(im, ax=ax)
    bar.set_label(label)
    for axis, ticks, set_ticks, set_labels in ((ax.xaxis, x_ticks, ax.set_xticks, ax.set_xticklabels),
                                               (ax.yaxis, y_ticks, ax.set_yticks, ax.set_yticklabels)):
        step = max(1, int(math.ceil(len(ticks) / 12.0)))
        at = list(range(0, len(ticks), step))
        labels = short_labels(ticks)
        set_ticks(at)
        set_labels([labels[i] for i in at], rotation=30 if axis is ax.xaxis and max(map(len, labels or [""])) > 6 else 0)
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    if len(x_ticks) * len(y_ticks) <= 144:
        finite = grid.compressed()
        mid = (finite.min() + finite.max()) / 2 if finite.size else 0
        for yi, row in enumerate(values):
            for xi, v in enumerate(row):
                if v is not None:
                    ax.text(xi, yi, "%.3g" % v, ha="center", va="center", fontsize=8,
                            color="black" if v > mid else "white")


def _at(xs, ys, x0):
    """y at x0 on the polyline (xs increasing), or None outside it."""
    for k in range(1, len(xs)):
        if xs[k - 1] <= x0 <= xs[k] and math.isfinite(ys[k - 1]) and math.isfinite(ys[k]):
            if xs[k] == xs[k - 1]:
                return ys[k]
            return ys[k - 1] + (ys[k] - ys[k - 1]) * (x0 - xs[k - 1]) / (xs[k] - xs[k - 1])
    return None


def build_traces(spec):
    """The traces figure as a matplotlib figure (plot_traces saves it)."""
    panels, runs = spec["panels"], spec["runs"]
    marks = bool(spec.get("marks"))
    width = 9 if len(runs) <= 8 else 9 + 3.2 * (1 + (len(runs) + 2) // 25)  # room for the legend beside
    fig, axes = plt.subplots(len(panels), 1, figsize=(width, 1.2 + 2.6 * len(panels)), sharex=True, squeeze=False)
    data = []
    for run in runs:
        names = {run["x_column"]} | {c for p in panels for s in p["series"] for c in s["columns"]}
        names |= {sf["column"] for sf in (run.get("surfaces") or []) if sf} if marks else set()
        data.append(read_columns(run["csv"], sorted(names)))
    lo = -math.inf if spec.get("x_from") is None else spec["x_from"]
    hi = math.inf if spec.get("x_to") is None else spec["x_to"]
    for k, (p, (ax,)) in enumerate(zip(panels, axes)):
        traces, touches, detections, surfaces = [], [], [], []
        for i, (run, cols) in enumerate(zip(runs, data)):
            colour, dash = run_style(i)
            xs = [x - run["x_offset"] for x in cols[run["x_column"]]]
            keep = [n for n, x in enumerate(xs) if lo <= x <= hi]
            kx = [xs[n] for n in keep]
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
                style = dash if len(runs) > 1 else LINE_STYLES[j % len(LINE_STYLES)]
                traces.append({"label": label, "x": kx, "y": ys, "color": colour, "style": style, "lw": 1.3})
                if marks and run["x_column"] == "t" and j == 0:
                    for key, out in (("t_contact", touches), ("t_detect", detections)):
                        t = run.get(key)
                        if t is None:
                            continue
                        y = _at(kx, ys, t - run["x_offset"])
                        if y is not None:
                            out.append((t - run["x_offset"], y, colour))
            surface = (run.get("surfaces") or [None] * len(panels))[k] if marks else None
            if surface:
                sy = [cols[surface["column"]][n] + surface["offset"] for n in keep]
                surfaces.append((kx, sy, colour))
        draw_traces(ax, traces, "", p["y_label"])
        for n, (sx, sy, colour) in enumerate(surfaces):
            ax.plot(sx, sy, color=colour, lw=0.9, ls=(0, (1, 2)), alpha=0.8,
                    label="obstacle surface" if n == 0 else None, gid="surface")
        for n, (x, y, colour) in enumerate(touches):
            ax.plot([x], [y], "o", ms=6, mfc="none", mec=colour, mew=1.5,
                    label="first touch" if n == 0 else None, gid="first_touch")
        for n, (x, y, colour) in enumerate(detections):
            ax.plot([x], [y], "v", ms=6, color=colour, mec="k", mew=0.5,
                    label="detection" if n == 0 else None, gid="detection")
        # A run is one colour x dash in every panel: one legend (the first panel's) names the runs,
        # unless the panels' series differ; another panel's legend names only its marks (the
        # surface). Many runs: the legend beside the panels, in columns of at most 25.
        handles, labels = ax.get_legend_handles_labels()
        if not (k == 0 or len(p["series"]) > 1 or len(runs) == 1):
            pairs = [(h, l) for h, l in zip(handles, labels) if l == "obstacle surface"]
            handles, labels = [h for h, _ in pairs], [l for _, l in pairs]
        if handles:
            if k == 0 and len(runs) > 8:
                ax.legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                          ncol=1 + (len(labels) - 1) // 25, handlelength=3.5)
            else:
                ax.legend(handles, labels, fontsize=8, handlelength=3.5)
    axes[-1][0].set_xlabel(spec["x_label"])
    fig.tight_layout()
    return fig


def plot_traces(spec):
    save(build_traces(spec), spec["out"])


def build_panels(spec, width, height, draw, margin=0.0):
    """One figure of spec["panels"] side by side (each `width` wide, plus `margin`), each drawn by
    draw(fig, ax, panel); the spec's title above them."""
    panels = spec["panels"]
    fig, axes = plt.subplots(1, len(panels), figsize=(margin + width * len(panels), height), squeeze=False)
    for p, ax in zip(panels, axes[0]):
        draw(fig, ax, p)
    if spec.get("title"):
        fig.suptitle(spec["title"])
    fig.tight_layout()
    return fig


def build_lines(spec):
    def draw(fig, ax, p):
        bars = draw_lines(ax, p["lines"], spec["x_label"], p["y_label"], spec.get("log_x"), spec.get("x_categories"),
                          spec.get("interval"))
        if any(line.get("label") for line in p["lines"]) or bars:
            ax.legend(fontsize=8)
    return build_panels(spec, 6.5, 4.5, draw)


def plot_lines(spec):
    save(build_lines(spec), spec["out"])


def build_heatmap(spec):
    def draw(fig, ax, p):
        draw_heatmap(fig, ax, p["values"], spec["x_ticks"], spec["y_ticks"], spec["x_label"], spec["y_label"],
                     p["label"])
        ax.set_title(p["label"])
    return build_panels(spec, 5.5, 4.8, draw, margin=1.5)


def plot_heatmap(spec):
    save(build_heatmap(spec), spec["out"])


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
