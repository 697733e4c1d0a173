"""Strategies written in Python, in the same tick loop as the built-in ones."""
import os
import sys

import numpy as np
import pytest

import refshape
from conftest import SHORT, WOOD

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "examples"))
import shaper_in_python  # noqa: E402  (python/examples/)


def test_the_python_shaper_gives_the_cpp_shapers_run_to_1e_12():
    sc = refshape.Scenario(WOOD, dict(SHORT, **{"strategy.type": "shaper"}))
    ours = refshape.run(sc, strategy=shaper_in_python.PythonShaper(sc))
    theirs = refshape.run(sc)
    assert ours.ok and theirs.ok
    assert ours.strategy == "python:shaper_in_python.PythonShaper"
    assert theirs.metrics["t_detect"] < 0.6  # the contact is inside the cut
    worst, where = shaper_in_python.largest_difference(ours, theirs)
    assert worst <= 1e-12, where
    for name in ("t_detect", "peak_force_true_sensors", "disp_3d_from_detect", "latch_time"):
        assert ours.metrics[name] == pytest.approx(theirs.metrics[name], rel=1e-12, nan_ok=True)


class PythonFloat:
    """`float` (sim/tick_strategy.h) in Python: the gate |F_i| >= fth, then gravity compensation."""

    def __init__(self, fth):
        self.fth = fth
        self.detected = False

    def step(self, tick):
        if not self.detected and np.any(np.abs(tick.f) >= self.fth):
            self.detected = True
        if not self.detected:
            return tick.sn.copy()
        return refshape.Command(tick.s.copy(), detected=True, mode="gravity_compensation")


def test_a_torque_level_python_strategy_gives_the_cpp_float_run():
    sc = refshape.Scenario(WOOD, dict(SHORT, **{"strategy.type": "float"}))
    ours = refshape.run(sc, strategy=PythonFloat(sc["strategy.shaper.fth"]))
    theirs = refshape.run(sc)
    worst, where = shaper_in_python.largest_difference(ours, theirs)
    assert worst <= 1e-12, where
    assert ours.metrics["t_detect"] == theirs.metrics["t_detect"]


class Pushes:
    """An added torque only (a Command without mode change): the joint torque record shows it."""

    def __init__(self, n):
        self.extra = np.zeros(n)
        self.extra[0] = 0.5

    def step(self, tick):
        return refshape.Command(tick.sn.copy(), tau_extra=self.extra)


def test_tau_extra_reaches_the_controller():
    sc = refshape.Scenario(WOOD, dict(SHORT, **{"duration": 0.05}))
    base = refshape.run(sc, strategy=lambda_strategy(lambda tick: tick.sn.copy()))
    pushed = refshape.run(sc, strategy=Pushes(len(base.joint_names)))
    # tau = controller + tau_extra on the first tick (same state), then the states part.
    assert pushed.tau[0, 0] == pytest.approx(base.tau[0, 0] + 0.5, abs=1e-9)


class lambda_strategy:  # noqa: N801
    def __init__(self, f):
        self.step = f


def test_an_exception_in_step_is_raised_by_run_with_its_traceback():
    class Breaks:
        n = 0

        def step(self, tick):
            self.n += 1
            if tick.t >= 0.01:
                raise ZeroDivisionError("my strategy broke")
            return tick.sn.copy()

    b = Breaks()
    with pytest.raises(ZeroDivisionError, match="my strategy broke") as e:
        refshape.run(WOOD, SHORT, strategy=b)
    assert any(tb.name == "step" for tb in e.traceback)
    assert b.n == 11  # the run stopped at the failing tick


@pytest.mark.parametrize("bad, message", [
    (lambda tick: [0.0, 1.0], "3 numbers"),
    (lambda tick: "abc", "sequence"),
    (lambda tick: refshape.Command([0, 0, 0], mode="fly"), "fly"),
    (lambda tick: refshape.Command([0, 0, 0], tau_extra=[1.0]), "tau_extra"),
])
def test_a_bad_return_value_is_an_error_naming_what_is_allowed(bad, message):
    with pytest.raises((TypeError, ValueError), match=message):
        refshape.run(WOOD, SHORT, strategy=lambda_strategy(bad))


def test_an_object_without_step_is_refused():
    with pytest.raises(TypeError, match="step"):
        refshape.run(WOOD, SHORT, strategy=object())


def test_the_tick_arrays_are_read_only_and_reused():
    seen = []

    def step(tick):
        seen.append(tick.sn)
        with pytest.raises(ValueError):
            tick.sn[0] = 1.0
        return tick.sn.copy()

    refshape.run(WOOD, dict(SHORT, duration=0.003), strategy=lambda_strategy(step))
    assert len(seen) == 3 and seen[0] is seen[1]
