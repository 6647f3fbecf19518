"""netcatch.run and netcatch.batch: the pursuit loop from Python (same code as `netcatch run/batch`)."""
import threading
import time

import numpy as np
import pytest

import netcatch

SHORT = {"duration": 6.0, "modes.commands": ["0 search", "1 surround", "3 capture"]}


def test_run_returns_named_numpy_columns_and_summary():
    r = netcatch.run("paper_sim", SHORT, seed=3)
    s = r["summary"]
    assert s["status"]["status"] == "complete" and s["seed"] == 3
    assert s["scorer"] == "full_net"  # paper_sim's default
    P = r["tables"]["pursuers"]
    assert isinstance(P["px"], np.ndarray) and P["px"].dtype == np.float64
    assert set(np.unique(P["pursuer"]).astype(int)) == {0, 1, 2, 3}
    E = r["tables"]["estimates"]
    init = (E["estimator"] == 0) & (E["initialised"] == 1) & (E["t"] > 3)
    assert init.any() and np.nanmax(E["err_p"][init]) < 1.0  # STT on the paper_sim circle
    assert any(e["kind"] == "command" for e in r["events"])


def test_run_is_reproducible_and_seed_matters():
    a = netcatch.run("paper_sim", SHORT, seed=11)["tables"]["inputs"]
    b = netcatch.run("paper_sim", SHORT, seed=11)["tables"]["inputs"]
    c = netcatch.run("paper_sim", SHORT, seed=12)["tables"]["inputs"]
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
    assert not np.array_equal(a["gx"], c["gx"])


def test_run_bad_key_raises_config_error():
    with pytest.raises(netcatch.ConfigError) as e:
        netcatch.run("paper_sim", {"rates.physics_hz": 333})
    assert e.value.key == "rates.physics_hz"


def test_batch_summary():
    b = netcatch.batch("paper_sim", SHORT, trials=4, jobs=2, seed=20)
    assert b["trials"] == 4 and len(b["per_trial"]) == 4
    assert [row["seed"] for row in b["per_trial"]] == [20, 21, 22, 23]
    assert 0 <= b["ci_low"] <= b["capture_rate"] <= b["ci_high"] <= 1
    # Trial i is the run with seed base + i.
    one = netcatch.run("paper_sim", SHORT, seed=21)["summary"]
    assert b["per_trial"][1]["verdict"] == one["verdict"]


def test_gil_released_during_batch():
    # The loop itself, scored by the envelope: the GIL is released around the batch whatever scores it,
    # and paper_sim's full-net scorer (a contact shot per fired shot, ~3x dearer at the default
    # contact.frequency 20000) made this the costliest Python test: 8 trials took 61 s wall against
    # 3.5 s for these 16 (same run, load ~7; 0.1 s is the least the assertion below needs).
    box = {}
    ov = {"duration": 30.0, "scorer.kind": "envelope"}
    worker = threading.Thread(target=lambda: box.update(b=netcatch.batch("paper_sim", ov, trials=16, jobs=1)))
    n = 0
    start = time.perf_counter()
    worker.start()
    while worker.is_alive():
        n += 1
    secs = time.perf_counter() - start
    assert box["b"]["trials"] == 16 and box["b"]["scorer"] == "envelope"
    assert secs > 0.1, "the batch must be long enough to tell"
    assert n > 10000, "this thread must keep running while the batch runs"
