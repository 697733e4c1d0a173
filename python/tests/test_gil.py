"""run() and sweep() release the GIL: a Python thread keeps going while they run."""
import os
import threading
import time

import refshape
from conftest import SHORT, WOOD


MIN_SECONDS = 0.3  # the calls are repeated until this long, on a fast host too


def _count_while(fn):
    """Calls fn(i) for i = 0, 1, ... until MIN_SECONDS have passed, while a Python thread counts
    1 ms sleeps. Returns (the thread's count during the calls, their seconds, the number of calls)."""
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
    calls = 0
    while time.monotonic() - start < MIN_SECONDS:
        fn(calls)
        calls += 1
    took = time.monotonic() - start
    during = ticks[0] - before
    stop.set()
    th.join()
    return during, took, calls


# Holding the GIL for a whole call would leave the thread about one iteration per call (the
# interpreter hands it over between calls); released, it counts about one per 1-2 ms throughout (asked: one per 10 ms, for a loaded host).
def _assert_thread_ran(during, took, calls):
    assert during >= max(3 * calls, 0.1 * took / 0.001), (during, took, calls)


def test_run_releases_the_gil():
    _assert_thread_ran(*_count_while(lambda i: refshape.run(WOOD, dict(SHORT, duration=1.5))))


def test_sweep_releases_the_gil(tmpdir_path):
    spec = {"base": WOOD, "set": dict(SHORT, duration=1.0), "axes": [{"key": "strategy.shaper.k", "values": [20, 50]}]}
    _assert_thread_ran(*_count_while(
        lambda i: refshape.sweep(spec, out=os.path.join(tmpdir_path, "s%d" % i), jobs=1)))
