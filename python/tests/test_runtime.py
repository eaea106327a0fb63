"""The GIL is released during computations, and repeated calls do not grow memory."""

import math
import threading
import time

import numpy as np

import locomech


def _rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096


def _ticks_during(call):
    """How often the main thread ran Python code while `call` ran in another thread."""
    started = threading.Event()
    out = {}

    def worker():
        started.set()
        out["result"] = call()

    t = threading.Thread(target=worker)
    t.start()
    started.wait()
    ticks = 0
    while t.is_alive():
        ticks += 1
    t.join()
    return ticks, out["result"]


def test_gil_released_in_batches():
    s = locomech.Snake()
    # enough gaits that the call lasts several switch intervals (2000 took 16 ms once each
    # cycle became a spectral quadrature)
    n = 20000
    b = np.linspace(0.2, 1.0, n)
    t0 = time.perf_counter()
    s.gaits(b, b, math.pi / 2)
    elapsed = time.perf_counter() - t0
    ticks, (d, e) = _ticks_during(lambda: s.gaits(b, b, math.pi / 2))
    assert all(x is None for x in e)
    # with the GIL held the main thread would get at most a few switch intervals (5 ms each)
    # of the call; released, it spins freely throughout
    assert elapsed > 0.02
    assert ticks > 10_000, (ticks, elapsed)


def test_gil_released_in_single_calls():
    b = locomech.Beanie()
    ticks, r = _ticks_during(lambda: b.sweep(np.linspace(0.8, 1.6, 4), t_end=300.0))
    assert ticks > 10_000
    assert np.isfinite(r["mean_J_LT"]).all()


def test_threads_run_concurrently():
    s = locomech.Snake()
    results = [None] * 4

    def work(k):
        results[k] = s.gait(amplitude=[0.3 + 0.1 * k] * 2, phase=math.pi / 2, samples=0)["displacement"]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in range(4):
        np.testing.assert_array_equal(
            results[k], s.gait(amplitude=[0.3 + 0.1 * k] * 2, phase=math.pi / 2, samples=0)["displacement"]
        )


def test_no_memory_growth_over_ten_thousand_calls():
    s = locomech.Snake()
    p = locomech.Platform()

    def calls(n):
        for k in range(n):
            a = 0.1 + 1e-5 * k
            s.connection([a, -a])
            s.dA([a, -a])
            p.connection([a, -0.5])
            try:
                s.connection([a, a])
            except locomech.SingularShapeError:
                pass
            if k % 10 == 0:
                s.gait(amplitude=[0.5, 0.5], phase=1.0, samples=20)
                s.gaits([0.5, math.nan], [0.5, 0.5], 1.0)

    calls(1000)
    before = _rss_bytes()
    calls(10_000)
    grown = _rss_bytes() - before
    assert grown < 8 << 20, f"resident memory grew by {grown / 2**20:.1f} MiB over 10^4 calls"
