"""Atomic outputs of the `netcatch` program (issue 13, deliverable 6: "nothing lost, nothing written
on error"): a run killed at any moment leaves its --out folder either absent, or as it was before the
run, or complete; never a truncated file, or an old status beside new data, passing as complete.

Run by ctest (test/cli/CMakeLists.txt), one ctest per group of functions test_<group>_*:
    cli.atomic   SIGKILL / SIGTERM of `netcatch net` and `netcatch run` while they work and write, a
                 re-run into an existing folder killed as it starts writing, a re-run replacing the
                 folder whole, a foreign folder refused, disk full (a file-size limit), --out under a
                 file, the temporary folders of killed runs cleaned up

The outputs are written to "<out>.incomplete-<pid>-<k>" beside --out and moved into place whole
(core/include/netcatch/core/output.h, StagedDir).

How a folder is judged (consistent()): its status file (stats.json / summary.json) exists only when
every other output is whole and belongs to the same run: corners.csv has stats.json's `outputs` rows,
its times follow config.resolved.yaml's duration and output.rate_hz, nodes.npz is a readable archive
with as many samples. A folder without its status file is incomplete (never taken for a result).

By hand: NETCATCH_BIN=build/apps/netcatch python3 -m pytest test/cli/test_atomic_cli.py -q
"""

import json
import os
import signal
import subprocess
import time
import zipfile
from pathlib import Path

import pytest
import yaml

from cli_common import netcatch_bin

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent


def sets(*pairs):
    out = []
    for p in pairs:
        out += ["--set", p]
    return out


def net_argv(out, *pairs):
    return [netcatch_bin(), "net", *sets("solver.method=explicit", "output.nodes=true", *pairs), "--quiet",
            "--out", str(out)]


def read_corners(path):
    lines = path.read_text().splitlines()
    return lines[0], [[float(x) for x in ln.split(",")] for ln in lines[1:]]


def net_folder_state(out):
    """'absent', 'incomplete' (no stats.json) or 'complete'; asserts a complete folder is whole."""
    if not out.exists():
        return "absent"
    if not (out / "stats.json").exists():
        return "incomplete"
    stats = json.loads((out / "stats.json").read_text())  # a truncated JSON fails here
    cfg = yaml.safe_load((out / "config.resolved.yaml").read_text())
    header, rows = read_corners(out / "corners.csv")
    assert header.startswith("t,c0_x"), header
    assert all(len(r) == 13 for r in rows), "a corners.csv row is cut short"
    assert len(rows) == stats["outputs"], f"corners.csv has {len(rows)} rows, stats.json says {stats['outputs']}"
    if stats["status"]["status"] == "complete":
        dt = 1.0 / cfg["output"]["rate_hz"]
        assert rows[-1][0] == pytest.approx(cfg["duration"], abs=dt), \
            f"corners.csv ends at t = {rows[-1][0]}, config.resolved.yaml's duration is {cfg['duration']}"
    if cfg["output"]["nodes"]:
        with zipfile.ZipFile(out / "nodes.npz") as z:  # a truncated archive fails here
            assert z.testzip() is None
            t = z.read("t.npy")
        assert (len(t) - 128) // 8 == stats["outputs"], "nodes.npz holds another run's samples"
    return "complete"


def leftovers(parent, name):
    return sorted(p.name for p in parent.iterdir() if p.name.startswith(name + ".incomplete-"))


def snapshot(folder):
    """(name, size, mtime_ns) of every entry of folder and its parent: any write changes it."""
    out = []
    for d in (folder.parent, folder):
        if d.exists():
            for p in sorted(d.iterdir()):
                try:
                    st = p.stat()
                    out.append((str(p), st.st_size, st.st_mtime_ns))
                except FileNotFoundError:
                    out.append((str(p), -1, -1))
    return out


# ----------------------------------------------------------------------------------------------
# cli.atomic
def test_atomic_complete_run_leaves_no_temporary(tmp_path):
    out = tmp_path / "shot"
    r = subprocess.run(net_argv(out, "duration=0.05", "output.rate_hz=200"), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert net_folder_state(out) == "complete"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["shot"], "a temporary folder was left beside --out"
    assert not [p.name for p in out.iterdir() if ".tmp-" in p.name], "a temporary file was left in --out"


def test_atomic_rerun_killed_as_it_writes(tmp_path):
    """A second run into the same folder is killed the moment anything on disk changes (its first
    write). Writing in place, the old stats.json would then sit beside a new config.resolved.yaml or a
    cut corners.csv: the check below fails. Staged, the folder is still the first run, whole."""
    out = tmp_path / "shot"
    r = subprocess.run(net_argv(out, "duration=0.05", "output.rate_hz=200"), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    first = (out / "corners.csv").read_text()
    states = []
    for attempt in range(3):
        before = snapshot(out)
        # ~2,000 outputs x 365 nodes: a 17 MB nodes.npz, so the write phase lasts a while.
        p = subprocess.Popen(net_argv(out, "duration=1.0", "output.rate_hz=2000"), stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE)
        t0 = time.monotonic()
        while p.poll() is None and snapshot(out) == before and time.monotonic() - t0 < 120:
            time.sleep(0.0005)
        p.kill()
        p.wait()
        assert p.returncode == -signal.SIGKILL, f"the run ended before the kill (exit {p.returncode})"
        state = net_folder_state(out)
        states.append(state)
        assert state == "complete", f"attempt {attempt}: the killed re-run left the folder {state}"
        assert (out / "corners.csv").read_text() == first, "the killed re-run changed the first run's corners.csv"
        for name in leftovers(tmp_path, "shot"):
            assert not (tmp_path / name / "stats.json").exists(), f"{name} holds a status file"
    assert states == ["complete"] * 3


@pytest.mark.parametrize("delay", [0.05, 0.15, 0.3, 0.6])
def test_atomic_net_killed_at_any_time(tmp_path, delay):
    """SIGTERM at a spread of moments of a fresh run (simulating, then writing a 36 MB nodes.npz):
    the folder is absent, or complete and whole; never a folder with a status file and cut data."""
    out = tmp_path / "shot"
    p = subprocess.Popen(net_argv(out, "duration=2.0", "output.rate_hz=2000"), stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    time.sleep(delay)
    p.send_signal(signal.SIGTERM)
    p.wait()
    state = net_folder_state(out)
    if p.returncode == -signal.SIGTERM:
        assert state == "absent", f"killed at {delay} s: the folder is {state}"
        for name in leftovers(tmp_path, "shot"):
            assert not (tmp_path / name / "stats.json").exists(), f"{name} holds a status file"
    else:
        assert p.returncode == 0 and state == "complete"


def test_atomic_run_killed_leaves_no_result(tmp_path):
    """`netcatch run` killed while it simulates: no summary.json anywhere under the final name.
    The run is long enough that no machine finishes it before the kill: 20,000 s of flight at the
    loop's ~1,000x real time on one core is about 20 s (60 s of flight, used before, ended within the
    1 s on CI's faster machine); the kill comes after 1 s, so the test costs ~1 s."""
    out = tmp_path / "run"
    p = subprocess.Popen([netcatch_bin(), "run", "--set", "duration=20000", "--quiet", "--no-plots", "--out",
                          str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    assert p.poll() is None, f"the run ended within 1 s (exit {p.returncode})"
    p.send_signal(signal.SIGKILL)
    p.wait()
    assert p.returncode == -signal.SIGKILL, f"the run ended before the kill (exit {p.returncode})"
    assert not out.exists(), f"{out} exists after the run was killed: {sorted(x.name for x in out.iterdir())}"


def test_atomic_refuses_a_foreign_folder(tmp_path):
    """A run replaces its --out folder whole: a folder that is not a netcatch output (not empty, no
    config.resolved.yaml) is refused before the run (exit 2 naming --out), and left as it was."""
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me\n")
    before = snapshot(out)
    r = subprocess.run(net_argv(out, "duration=0.01"), capture_output=True, text=True)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "--out" in r.stderr and str(out) in r.stderr and "config.resolved.yaml" in r.stderr, r.stderr
    assert snapshot(out) == before
    assert (out / "notes.txt").read_text() == "keep me\n"


def test_atomic_rerun_replaces_the_folder_whole(tmp_path):
    """A re-run without output.nodes into a folder that had nodes.npz: the old archive does not
    survive beside the new stats.json (it would be another run's data)."""
    out = tmp_path / "shot"
    r = subprocess.run(net_argv(out, "duration=0.05", "output.rate_hz=200"), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (out / "nodes.npz").exists()
    argv = [netcatch_bin(), "net", "--set", "solver.method=explicit", "--set", "output.nodes=false", "--set",
            "duration=0.02", "--set", "output.rate_hz=200", "--quiet", "--out", str(out)]
    r = subprocess.run(argv, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert not (out / "nodes.npz").exists(), "the previous run's nodes.npz survived the re-run"
    assert net_folder_state(out) == "complete"
    assert json.loads((out / "stats.json").read_text())["outputs"] == 5  # 0, 5, 10, 15, 20 ms
    assert sorted(p.name for p in tmp_path.iterdir()) == ["shot"]


def limit_file_size(nbytes):
    """A preexec_fn: files the child writes stop at nbytes (EFBIG, as a full disk gives ENOSPC)."""
    import resource

    def f():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails instead of killing
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, nbytes))
    return f


@pytest.mark.parametrize("existing", [False, True])
def test_atomic_disk_full_leaves_nothing(tmp_path, existing):
    """Disk full while writing (simulated: a 200 kB file-size limit, nodes.npz being ~360 kB): exit 2
    naming --out and the file that failed; the final folder absent (or the previous run, whole);
    no temporary folder left."""
    out = tmp_path / "shot"
    if existing:
        r = subprocess.run(net_argv(out, "duration=0.02", "output.rate_hz=200"), capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        first = (out / "corners.csv").read_text()
    r = subprocess.run(net_argv(out, "duration=0.2", "output.rate_hz=200"), capture_output=True, text=True,
                       preexec_fn=limit_file_size(200_000))
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "--out" in r.stderr and "nodes.npz" in r.stderr, r.stderr
    if existing:
        assert net_folder_state(out) == "complete"
        assert (out / "corners.csv").read_text() == first
    else:
        assert not out.exists()
    assert leftovers(tmp_path, "shot") == []


def test_atomic_parent_is_a_file(tmp_path):
    """--out under a regular file: exit 2 naming --out, nothing written."""
    (tmp_path / "afile").write_text("x\n")
    out = tmp_path / "afile" / "shot"
    r = subprocess.run(net_argv(out, "duration=0.01"), capture_output=True, text=True)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "--out" in r.stderr, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]
    assert (tmp_path / "afile").read_text() == "x\n"


def test_atomic_stale_temporary_removed(tmp_path):
    """A temporary folder of a killed run (its process gone) is removed by the next run into the
    same --out; one of a live process is left alone."""
    out = tmp_path / "shot"
    dead = subprocess.Popen(["true"])
    dead.wait()
    stale = tmp_path / f"shot.incomplete-{dead.pid}-0"
    stale.mkdir()
    (stale / "corners.csv").write_text("t\n")
    live = tmp_path / f"shot.incomplete-{os.getpid()}-0"
    live.mkdir()
    r = subprocess.run(net_argv(out, "duration=0.01"), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert not stale.exists(), "the dead run's temporary folder was kept"
    assert live.exists(), "a live process's temporary folder was removed"
