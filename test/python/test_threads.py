"""The GIL is released while integrating, and Ctrl-C stops a long run with KeyboardInterrupt."""
import _thread
import threading
import time

import numpy as np
import pytest

import netcatch
from conftest import small_config

# About 10 s of integration if left to finish (4e6 steps of a 104-node net); only the first
# fraction of a second of it ever runs here.
LONG = small_config(ns=10, duration=1.0, solver={"fixed_step": 2.5e-7}, output={"rate_hz": 200})
# About 0.5-1 s.
MEDIUM = small_config(ns=10, duration=0.1, solver={"fixed_step": 2.5e-7}, output={"rate_hz": 1000})


def count_while_alive(thread):
    """Counts in this thread until `thread` ends; returns (count, seconds since its start)."""
    n = 0
    start = time.perf_counter()
    thread.start()  # waits until the thread runs: with a GIL-holding call, until the call returns
    while thread.is_alive():
        n += 1
    return n, time.perf_counter() - start


def test_gil_is_released_during_the_run():
    # Baseline: how fast this loop counts while another thread merely sleeps.
    base_n, base_s = count_while_alive(threading.Thread(target=time.sleep, args=(0.2,)))
    rate = base_n / base_s

    box = {}
    worker = threading.Thread(target=lambda: box.update(r=netcatch.net_shot(MEDIUM)))
    n, s = count_while_alive(worker)
    r = box["r"]
    assert r["status"]["status"] == "complete"
    assert r["wall_seconds"] > 0.1, "the run must be long enough to tell"
    # Holding the GIL for the whole run would leave the counter at a few ms worth of counting.
    assert n > 0.2 * rate * r["wall_seconds"], (n, rate, s, r["wall_seconds"])
    assert n > 0.2 * rate * s, (n, rate, s, r["wall_seconds"])


def test_two_shots_in_parallel_threads_match_a_serial_shot():
    cfg = small_config(ns=8, duration=0.05)
    serial = netcatch.net_shot(cfg)
    out = [None, None]

    def run(i):
        out[i] = netcatch.net_shot(cfg)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for o in out:
        assert np.array_equal(o["nodes"], serial["nodes"])


def test_ctrl_c_stops_a_long_run():
    timer = threading.Timer(0.3, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            netcatch.net_shot(LONG)
    finally:
        timer.cancel()
    elapsed = time.perf_counter() - start
    assert elapsed < 3.0, elapsed
    # The module is still usable afterwards.
    r = netcatch.net_shot(small_config(ns=7, duration=0.01))
    assert r["status"]["status"] == "complete"
