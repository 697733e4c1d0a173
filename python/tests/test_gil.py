"""run() and sweep() release the GIL: a Python thread runs while they do.

Shown without any rate or time threshold, so that a loaded host cannot fail it. The switch interval
is made longer than the test: the interpreter then never takes the GIL from the thread holding it,
and a probe thread can run only when the caller gives the GIL up. The caller sets a flag just before
the module's call and clears it just after, with nothing between that could release the GIL (the
module's functions are called directly, not through the wrappers, whose file I/O would). So the
probe sees the flag set only if the call itself released the GIL: held for the whole call, it never
does, however long the test; released, it does as soon as the OS schedules the probe during a call.
The calls are repeated until it has; the 60 s guard is reached only if the GIL is held."""
import json
import os
import sys
import threading
import time

import refshape
from refshape import _refshape
from conftest import SHORT, WOOD

GUARD_SECONDS = 60.0  # only a GIL held through the calls gets here


def _seen_during(call):
    """Repeats call(i) for i = 0, 1, ... until a probe thread has run while a call was under way,
    or GUARD_SECONDS passed. Returns (how many times the probe ran during the calls, the calls)."""
    state = {"in_call": False, "seen": 0, "stop": False}

    def probe():
        while not state["stop"]:
            if state["in_call"]:
                state["seen"] += 1
            time.sleep(0.001)  # gives the GIL up; taking it back needs the caller to release it

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    th = threading.Thread(target=probe)
    try:
        th.start()
        start = time.monotonic()
        calls = 0
        while state["seen"] == 0 and time.monotonic() - start < GUARD_SECONDS:
            state["in_call"] = True
            call(calls)
            state["in_call"] = False
            calls += 1
    finally:
        state["in_call"] = False
        state["stop"] = True
        th.join()
        sys.setswitchinterval(interval)
    return state["seen"], calls


def test_run_releases_the_gil():
    sc = refshape.Scenario(WOOD, dict(SHORT, duration=1.5))
    seen, calls = _seen_during(lambda i: _refshape._run(sc, None, None))
    assert seen > 0, "no Python thread ran during %d runs" % calls


def test_sweep_releases_the_gil(tmpdir_path):
    spec = {"base": WOOD, "set": dict(SHORT, duration=1.0), "axes": [{"key": "strategy.shaper.k", "values": [20, 50]}]}
    path = os.path.join(tmpdir_path, "s.yaml")
    with open(path, "w", encoding="utf-8") as f:
        json.dump(spec, f)
    seen, calls = _seen_during(
        lambda i: _refshape._sweep(path, os.path.join(tmpdir_path, "s%d" % i), 1, False, "fork", refshape._cli()))
    assert seen > 0, "no Python thread ran during %d sweeps" % calls


def test_a_call_holding_the_gil_is_seen_as_such():
    """The check can fail: a C call that keeps the GIL (a large factorial) is never seen."""
    global GUARD_SECONDS
    guard, GUARD_SECONDS = GUARD_SECONDS, 1.0
    try:
        import math
        seen, calls = _seen_during(lambda i: math.factorial(20000))
    finally:
        GUARD_SECONDS = guard
    assert seen == 0 and calls > 0, (seen, calls)
