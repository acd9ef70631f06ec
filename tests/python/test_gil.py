"""The GIL is released while the heavy calls run: checked from inside, not by timing.

A second Python thread counts while the main thread is inside one call. Holding the GIL,
the call would stop it for the whole call (it could only run in the few switch intervals
around the call: at most ~2 ms of counting at a 1 ms switch interval); released, it counts
for most of the call. Both sides are measured in the same process, so a loaded machine
slows them alike: the threshold (5 % of the counting rate) stays far from both outcomes."""
import sys
import threading
import time

import numpy as np

import roughscan


class Counter:
    def __init__(self):
        self.count = 0
        self.stop = False
        self.thread = threading.Thread(target=self.run, daemon=True)

    def run(self):
        while not self.stop:
            self.count += 1


def counting_during(call):
    """(iterations the second thread made during `call`, the call's duration, its rate alone)."""
    old = sys.getswitchinterval()
    sys.setswitchinterval(0.001)
    c = Counter()
    c.thread.start()
    try:
        # Its rate alone, while this thread sleeps (sleeping releases the GIL).
        c0 = c.count
        time.sleep(0.2)
        rate = (c.count - c0) / 0.2
        c0, t0 = c.count, time.perf_counter()
        call()
        counted, seconds = c.count - c0, time.perf_counter() - t0
    finally:
        c.stop = True
        c.thread.join()
        sys.setswitchinterval(old)
    return counted, seconds, rate


def test_analyze_releases_the_gil():
    n = 1_000_000
    x = np.arange(n) * 1e-3
    z = np.cumsum(np.random.default_rng(3).normal(0.0, 1e-4, n))
    scales = [0.01, 0.02, 0.03, 0.05, 0.075, 0.1, 0.14, 0.18]
    # One call takes about 15-35 ms on an idle machine: eight in a row make the probe long
    # enough to tell (the GIL is taken back only for the moments between calls).
    def calls():
        for _ in range(8):
            roughscan.analyze(x, z, scales_m=scales)

    counted, seconds, rate = counting_during(calls)
    assert seconds > 0.05, "the call is too short to tell"
    assert counted > 0.05 * rate * seconds, (counted, seconds, rate)


def test_the_check_sees_a_call_that_holds_the_gil():
    # The same probe on numpy's sort, which keeps the GIL for object arrays: the counter
    # must (nearly) stop, or the probe above could not fail. The counter still runs for a
    # few switch intervals around the call (93,000 counts, about 4 ms, in one CI run), so
    # the sort is made long enough (about 1 s) for that to stay well below the 5 %.
    a = np.random.default_rng(4).random(1_000_000).astype(object)
    counted, seconds, rate = counting_during(lambda: np.sort(a))
    assert seconds > 0.05, "the call is too short to tell"
    assert counted < 0.05 * rate * seconds, (counted, seconds, rate)
