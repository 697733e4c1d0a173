"""Scenario, run, Result, run folders and errors."""
import json
import os

import numpy as np
import pytest

import refshape
from conftest import SHORT, WOOD


def test_scenario_overrides_get_set_and_text():
    sc = refshape.Scenario(WOOD, {"strategy.shaper.k": 20, "strategy.type": "stop"})
    assert sc["strategy.shaper.k"] == [20.0, 20.0, 20.0] or sc["strategy.shaper.k"] == 20
    assert sc["strategy.type"] == "stop"
    assert sc["duration"] == 6.0
    sc["duration"] = 1.5
    assert sc["duration"] == 1.5
    assert "duration: 1.5" in sc.text
    assert sc.overrides[-1] == "duration=1.5"
    # Overrides as the CLI's --set strings give the same resolved text.
    same = refshape.Scenario(WOOD, ["strategy.shaper.k=20", "strategy.type=stop", "duration=1.5"])
    assert same.text == sc.text


def test_bad_input_is_a_value_error_with_the_cli_message():
    sc = refshape.Scenario(WOOD)
    with pytest.raises(refshape.InputError) as e:
        sc["strategy.shaper.k"] = -2
    assert isinstance(e.value, ValueError) and isinstance(e.value, refshape.Error)
    msg = str(e.value)
    assert "strategy.shaper.k" in msg and "-2" in msg and "allowed" in msg  # as `run --set` says it
    assert "\n" not in msg
    assert sc["strategy.shaper.k"] != -2  # nothing changed
    with pytest.raises(ValueError, match="strategy.typo"):
        refshape.Scenario(WOOD, {"strategy.typo": 1})
    with pytest.raises(refshape.InputError, match="no_such.yaml"):
        refshape.Scenario("no_such.yaml")
    with pytest.raises(refshape.InputError, match="not a key"):
        sc["strategy.nothing"]


def test_run_in_memory_columns_are_zero_copy_views_of_the_record():
    r = refshape.run(WOOD, SHORT)
    assert r.ok and r.folder is None and r.strategy == "shaper"
    header = [c["name"] for c in refshape.column_schema(r.joint_names)]
    assert r.columns[:len(header)] == header  # every timeseries.csv column, in its order
    n = len(r["t"])
    assert n == round(0.6 / r.dt)
    f = r["f_y"]
    assert f.dtype == np.float64 and not f.flags.owndata and not f.flags.writeable
    assert f.base is not None
    assert r["latched"].dtype == np.bool_ and r["latched"].any()
    assert r.q.shape == (n, len(r.joint_names))
    np.testing.assert_array_equal(r.q[:, 0], r["q_" + r.joint_names[0]])
    # The view keeps the record alive after the Result is gone.
    t = r["t"]
    del r, f
    assert t[-1] == pytest.approx(0.6 - 0.001)


def test_metrics_have_every_schema_name_and_unit():
    r = refshape.run(WOOD, SHORT)
    names = [m["name"] for m in refshape.metric_schema()]
    missing = [n for n in names if n not in r.metrics]
    assert not missing
    assert r.units["peak_force_true_sensors"] == "N"
    value, unit = r.metric("t_detect")
    assert unit == "s" and 0.0 < value < 0.6
    assert r.metrics["peak_force_true_sensors"] > 0.5


def test_run_into_a_folder_and_open_it(tmpdir_path):
    out = os.path.join(tmpdir_path, "run")
    r = refshape.run(WOOD, SHORT, out=out)
    assert r.folder == out or str(r.folder) == out
    folder = refshape.open_run(out)
    assert folder.metrics["peak_force_true_sensors"] == pytest.approx(r.metrics["peak_force_true_sensors"], rel=1e-9)
    np.testing.assert_allclose(folder["f_y"], r["f_y"], rtol=1e-9, atol=1e-12)  # %.10g in the CSV
    assert folder.manifest["inputs"]["scenario"]["path"].endswith("wood_contact.yaml")
    assert "refshape.run" in folder.manifest["command_line"]
    # Every input is digested: the robot's profile, URDF and each mesh file it names.
    inputs = folder.manifest["inputs"]
    meshes = [k for k in inputs if k.startswith("mesh:")]
    assert "robot_profile" in inputs and "urdf" in inputs and len(meshes) >= 10
    for key in meshes:
        assert os.path.getsize(inputs[key]["path"]) == inputs[key]["bytes"]
    # A damaged folder is refused, naming the file.
    with open(os.path.join(out, "metrics.json"), "a", encoding="utf-8") as fh:
        fh.write(" ")
    with pytest.raises(refshape.InputError, match="metrics.json"):
        refshape.open_run(out)


def test_an_output_that_is_not_a_run_folder_is_refused_before_the_run(tmpdir_path):
    with open(os.path.join(tmpdir_path, "notes.txt"), "w", encoding="utf-8") as fh:
        fh.write("mine\n")
    with pytest.raises(refshape.InputError, match="not a refshape run folder"):
        refshape.run(WOOD, SHORT, out=tmpdir_path)
    assert os.listdir(tmpdir_path) == ["notes.txt"]


def test_the_law_stepped_by_hand_is_eqs_3_to_5():
    sc = refshape.Scenario(WOOD, {"strategy.shaper.fth": 0.5, "strategy.shaper.k": 50, "strategy.shaper.ko": 50})
    law = refshape.Law(sc)
    assert law.name == "shaper"
    sn = np.array([0.1, 0.2, 0.3])
    f = np.array([0.0, 2.0, 0.0])  # 2 N along +y from the first sample
    dt = 0.001
    sd = law.step(0.0, sn, f)
    assert law.detected and law.t_detect == 0.0
    np.testing.assert_array_equal(sd, sn)  # the detection sample integrates nothing
    for i in range(1, 11):
        sd = law.step(i * dt, sn, f)
    st = law.state
    # x_y = sn_y + 10 dt F / k; z_y = 10 dt ko |F|; If = quintic(z / delta); sd = sn + If (x - sn)
    assert st["x"][1] == pytest.approx(0.2 + 10 * dt * 2.0 / 50, abs=1e-15)
    z = 10 * dt * 50 * 2.0
    assert st["z"][1] == pytest.approx(z, rel=1e-12)
    if_ = z ** 3 * (10 - 15 * z + 6 * z * z)
    assert sd[1] == pytest.approx(0.2 + if_ * (st["x"][1] - 0.2), abs=1e-15)
    assert sd[0] == 0.1 and sd[2] == 0.3  # no force on x and z: the nominal
    with pytest.raises(refshape.InputError, match="torque-level"):
        refshape.Law(refshape.Scenario(WOOD, {"strategy.type": "float"}))
    stop = refshape.Law(refshape.Scenario(WOOD, {"strategy.type": "stop"}))
    stop.step(0.0, sn, f)
    np.testing.assert_array_equal(stop.step(0.5, sn + 1.0, f), sn)  # stop holds sd(tc)
    assert stop.state is None
