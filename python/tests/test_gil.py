"""run() and sweep() release the GIL: a Python thread keeps going while they run."""
import os
import threading
import time

import refshape
from conftest import SHORT, WOOD


def _count_while(fn):
    stop = threading.Event()
    ticks = [0]

    def spin():
        while not stop.is_set():
            ticks[0] += 1
            time.sleep(0.001)

    th = threading.Thread(target=spin)
    th.start()
    time.sleep(0.05)
    before = ticks[0]
    start = time.monotonic()
    fn()
    took = time.monotonic() - start
    during = ticks[0] - before
    stop.set()
    th.join()
    return during, took


def test_run_releases_the_gil():
    during, took = _count_while(lambda: refshape.run(WOOD, dict(SHORT, duration=1.5)))
    # Holding the GIL for the whole run would leave the thread at 0 (or 1) iterations.
    assert took > 0.1
    assert during >= 10, (during, took)


def test_sweep_releases_the_gil(tmpdir_path):
    spec = {"base": WOOD, "set": dict(SHORT, duration=1.0), "axes": [{"key": "strategy.shaper.k", "values": [20, 50]}]}
    out = os.path.join(tmpdir_path, "s")
    during, took = _count_while(lambda: refshape.sweep(spec, out=out, jobs=1))
    assert took > 0.1
    assert during >= 10, (during, took)
