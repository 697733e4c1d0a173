"""refshape from Python: scenarios, runs, sweeps and the law (python/README.md).

    import refshape
    sc = refshape.Scenario("scenarios/wood_contact.yaml", {"strategy.shaper.k": 20})
    r = refshape.run(sc)                      # in memory; out="runs/k20" writes a run folder too
    r["f_z"], r.metrics["peak_force_true_sensors"], r.units["peak_force_true_sensors"]
    r2 = refshape.run(sc, strategy=MyStrategy())   # a strategy written in Python, same tick loop
    s = refshape.sweep("scenarios/strategy_cases.yaml", out="sweeps/cases", jobs=2)
    s.summary                                 # summary.csv as a pandas DataFrame

numpy is imported when the first array is made (not by `import refshape` or a run alone), pandas
when the first table is read.

Errors carry the CLI's one-line message: bad input is refshape.InputError (a ValueError), a run
that could not be done refshape.RunError (a RuntimeError), both refshape.Error; SIGINT is
KeyboardInterrupt.
"""

import csv as _csv
import json as _json
import os as _os
import tempfile as _tempfile

from ._refshape import (  # noqa: F401  (re-exported)
    Command,
    Error,
    InputError,
    Law,
    RunError,
    Scenario,
    Tick,
    __version__,
    column_schema,
    data_dir,
    git_revision,
    metric_schema,
)
from . import _refshape

__all__ = [
    "Command", "Error", "InputError", "Law", "Result", "RunError", "RunFolder", "Scenario", "SweepFolder",
    "Tick", "column_schema", "data_dir", "metric_schema", "open_run", "open_sweep", "run", "sweep",
]


def _units():
    return {m["name"]: m["unit"] for m in metric_schema()}


def _flatten_metrics(obj, prefix=""):
    """metrics.json as summary.csv names its columns: vectors as NAME_x/_y/_z, objects as A.B."""
    out = {}
    for key, value in obj.items():
        name = prefix + key
        if isinstance(value, dict):
            out.update(_flatten_metrics(value, name + "."))
        elif isinstance(value, list) and len(value) == 3:
            for axis, v in zip("xyz", value):
                out[name + "_" + axis] = _nan_if_none(v)
        else:
            out[name] = _nan_if_none(value)
    return out


def _nan_if_none(v):
    return float("nan") if v is None else v


def _scenario(scenario, overrides=None):
    if isinstance(scenario, Scenario):
        if overrides:
            scenario = scenario.copy()
            for key, value in dict(overrides).items():
                scenario[key] = value
        return scenario
    return Scenario(_os.fspath(scenario), overrides)


class Result:
    """One run: every timeseries.csv column as a numpy array (result["f_z"]: a read-only, zero-copy
    view of the record, one value per tick, not decimated), the metrics and their units, the folder."""

    def __init__(self, core):
        self._core = core
        self.metrics = _flatten_metrics(_json.loads(core.metrics_json))
        units = _units()
        self.units = {name: units.get(name, "") for name in self.metrics}

    columns = property(lambda self: self._core.columns, doc="the column names: timeseries.csv's, then x_*, tissue_depth, dome_compression")
    status = property(lambda self: self._core.status, doc="'ok' or 'diverged: <reason>'")
    ok = property(lambda self: self._core.ok)
    strategy = property(lambda self: self._core.strategy, doc="the strategy's name (python:module.Class for one in Python)")
    folder = property(lambda self: self._core.folder, doc="the run folder, or None for a run in memory")
    wall_time = property(lambda self: self._core.wall_time, doc="of the simulation [s]")
    simulated_time = property(lambda self: self._core.simulated_time)
    dt = property(lambda self: self._core.dt)
    joint_names = property(lambda self: self._core.joint_names)
    scenario_text = property(lambda self: self._core.scenario_text, doc="the resolved scenario")
    q = property(lambda self: self._core.q, doc="(ticks x joints) [rad], zero copy")
    q_ref = property(lambda self: self._core.q_ref)
    tau = property(lambda self: self._core.tau)

    def __getitem__(self, name):
        return self._core.column(name)

    def __contains__(self, name):
        return name in self._core.columns

    def metric(self, name):
        """(value, unit) of one metric."""
        return self.metrics[name], self.units.get(name, "")

    def dataframe(self):
        """Every column as a pandas DataFrame (a copy)."""
        import pandas
        return pandas.DataFrame({c: self[c] for c in self.columns})

    def __repr__(self):
        return "refshape.Result(%s, %s, %d ticks%s)" % (
            self.strategy, self.status, len(self["t"]), ", " + str(self.folder) if self.folder else "")


def run(scenario, overrides=None, strategy=None, out=None):
    """Runs a scenario (a Scenario, or a file with `overrides`) in memory, or also into the run
    folder `out` (refused before any work if it is not new, empty or an earlier run's folder).
    strategy: an object with step(tick) -> sd | Command, run in place of the scenario's strategy
    (python/README.md "Strategies in Python"). The GIL is released while the run goes on."""
    sc = _scenario(scenario, overrides)
    return Result(_refshape._run(sc, strategy, None if out is None else _os.fspath(out)))


def _read_table(path):
    """A CSV as a pandas DataFrame, or a numpy structured array without pandas."""
    try:
        import pandas
    except ImportError:
        import numpy as _np
        return _np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")
    return pandas.read_csv(path)


class RunFolder:
    """A run folder written by refshape, checked against its manifest first (InputError if not)."""

    def __init__(self, path):
        self.path = _os.fspath(path)
        _refshape._check_run_folder(self.path)
        with open(_os.path.join(self.path, "metrics.json"), encoding="utf-8") as f:
            self.metrics = _flatten_metrics(_json.load(f))
        units = _units()
        self.units = {name: units.get(name, "") for name in self.metrics}
        with open(_os.path.join(self.path, "manifest.json"), encoding="utf-8") as f:
            self.manifest = _json.load(f)
        with open(_os.path.join(self.path, "scenario.resolved.yaml"), encoding="utf-8") as f:
            self.scenario_text = f.read()
        columns_json = _os.path.join(self.path, "columns.json")
        self.column_info = None
        if _os.path.exists(columns_json):
            with open(columns_json, encoding="utf-8") as f:
                self.column_info = _json.load(f)["columns"]
        self._series = None

    @property
    def timeseries(self):
        """timeseries.csv as a dict of numpy arrays (column -> float64), read once."""
        if self._series is None:
            import numpy as _np
            path = _os.path.join(self.path, "timeseries.csv")
            with open(path, encoding="utf-8", newline="") as f:
                header = next(_csv.reader(f))
            data = _np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
            if data.size == 0:
                data = _np.zeros((0, len(header)))
            self._series = {name: data[:, i] for i, name in enumerate(header)}
        return self._series

    @property
    def columns(self):
        return list(self.timeseries)

    def __getitem__(self, name):
        return self.timeseries[name]

    def dataframe(self):
        import pandas
        return pandas.read_csv(_os.path.join(self.path, "timeseries.csv"))

    def __repr__(self):
        return "refshape.RunFolder(%r)" % self.path


def open_run(path):
    return RunFolder(path)


class SweepFolder:
    """A sweep folder: summary.csv and summary_stats.csv (pandas DataFrames, or numpy structured
    arrays without pandas), its runs by point index."""

    def __init__(self, path, returncode=None):
        self.path = _os.fspath(path)
        why = _refshape._sweep_folder_ownership(self.path)
        if why:
            raise InputError("%s: exists and %s" % (self.path, why))
        if not _os.path.exists(_os.path.join(self.path, "summary.csv")):
            raise InputError("%s: has no summary.csv (a sweep that has not run; run it with refshape.sweep)" % self.path)
        self.returncode = returncode

    @property
    def summary(self):
        return _read_table(_os.path.join(self.path, "summary.csv"))

    @property
    def summary_stats(self):
        """summary_stats.csv (sweeps with replicates); None without one."""
        path = _os.path.join(self.path, "summary_stats.csv")
        return _read_table(path) if _os.path.exists(path) else None

    def run(self, index):
        """The run folder of point `index` (checked)."""
        return RunFolder(_os.path.join(self.path, "runs", "%04d" % index))

    def __repr__(self):
        return "refshape.SweepFolder(%r)" % self.path


def open_sweep(path):
    return SweepFolder(path)


def _cli():
    """The refshape executable of this tree: <prefix>/bin/refshape or <build>/bin/refshape."""
    here = _os.path.dirname(_os.path.realpath(__file__))
    up = here
    for _ in range(6):
        candidate = _os.path.join(up, "bin", "refshape")
        if _os.access(candidate, _os.X_OK):
            return candidate
        up = _os.path.dirname(up)
    return ""


def sweep(spec, out, jobs=0, yes=False, runner="fork"):
    """Runs a sweep (scenarios/README.md "Sweeps") from a file or a dict (a relative `base` in a
    dict is relative to the working directory) into the folder `out`; resumes it if `out` holds
    the same sweep. jobs = 0: one per core. runner: "fork" (runs forked from this process, which
    loads the robot once) or "exec" (a `refshape run` process per point). The GIL is released.
    Returns the SweepFolder; its returncode is 0 if every run was ok, 1 if one failed or diverged."""
    if runner not in ("fork", "exec"):
        raise InputError("refshape.sweep: runner '%s' is not a runner; allowed: fork, exec" % runner)
    out = _os.fspath(out)
    exe = _cli()
    if runner == "exec" and not exe:
        raise RunError("refshape.sweep: runner 'exec' needs the refshape executable of this tree (bin/refshape "
                       "above the module); use runner='fork'")
    if isinstance(spec, dict):
        spec = dict(spec)
        if "base" in spec and not _os.path.isabs(str(spec["base"])):
            spec["base"] = _os.path.abspath(str(spec["base"]))
        with _tempfile.TemporaryDirectory(prefix="refshape-sweep-") as tmp:
            name = _os.path.basename(_os.path.normpath(out)) or "sweep"
            path = _os.path.join(tmp, name + ".yaml")
            with open(path, "w", encoding="utf-8") as f:
                _json.dump(spec, f)  # JSON is YAML's flow style
            rc = _refshape._sweep(path, out, int(jobs), bool(yes), runner, exe)
    else:
        rc = _refshape._sweep(_os.fspath(spec), out, int(jobs), bool(yes), runner, exe)
    return SweepFolder(out, rc)
