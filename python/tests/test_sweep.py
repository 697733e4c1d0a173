"""Sweeps from a dict or a file, read back as DataFrames or numpy structured arrays."""
import builtins
import os

import pytest

import refshape
from conftest import SHORT, WOOD


def _spec(**extra):
    spec = {"base": WOOD, "set": SHORT, "axes": [{"key": "strategy.shaper.k", "values": [20, 50]}]}
    spec.update(extra)
    return spec


def test_a_sweep_from_a_dict_gives_its_summary_as_a_dataframe(tmpdir_path):
    out = os.path.join(tmpdir_path, "k")
    s = refshape.sweep(_spec(replicates=2), out=out, jobs=2)
    assert s.returncode == 0
    df = s.summary
    assert len(df) == 4 and "peak_force_true_sensors" in df.columns
    assert sorted(set(df["strategy.shaper.k"])) == [20, 50]
    stats = s.summary_stats
    assert stats is not None and len(stats) > 0
    run0 = s.run(0)
    assert run0.metrics["status"] == "ok"
    # Run again on the same folder: resumed, nothing recomputed, the same summary.
    again = refshape.sweep(_spec(replicates=2), out=out, jobs=2)
    assert again.summary.equals(df)


def test_without_pandas_the_tables_are_numpy_structured_arrays(tmpdir_path, monkeypatch):
    out = os.path.join(tmpdir_path, "k")
    refshape.sweep(_spec(), out=out, jobs=1)
    real_import = builtins.__import__

    def no_pandas(name, *args, **kwargs):
        if name == "pandas" or name.startswith("pandas."):
            raise ImportError("no pandas")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pandas)
    table = refshape.open_sweep(out).summary
    assert table.dtype.names is not None and "peak_force_true_sensors" in table.dtype.names
    assert len(table) == 2


def test_a_bad_sweep_is_an_input_error_and_writes_nothing(tmpdir_path):
    out = os.path.join(tmpdir_path, "bad")
    with pytest.raises(refshape.InputError, match="strategy.shaper.k"):
        refshape.sweep(_spec(axes=[{"key": "strategy.shaper.k", "values": [-1, 20]}]), out=out)
    assert not os.path.exists(out) or os.listdir(out) == []
    with pytest.raises(refshape.InputError, match="runner"):
        refshape.sweep(_spec(), out=out, runner="thread")


def test_a_folder_that_is_not_a_sweep_is_refused(tmpdir_path):
    with open(os.path.join(tmpdir_path, "x.txt"), "w", encoding="utf-8") as fh:
        fh.write("x")
    with pytest.raises(refshape.InputError):
        refshape.open_sweep(tmpdir_path)
