"""Robustness tests of the `netcatch` program (issue 13): the commands no other test file ran.

Run by ctest (test/cli/CMakeLists.txt), one ctest per group of functions test_<group>_*:
    cli.usage            `netcatch` / `netcatch bench` / `netcatch envelope` without a subcommand: exit 2 + usage
    cli.batch_args       --trials 0, --jobs 0, negative values: exit 2 naming the option, nothing written
    cli.batch_jobs       synthetic-sensing batch: --jobs 1 and --jobs 2 give identical per-trial rows
    cli.pursuit_default  `netcatch run` with no scenario (what `bootstrap.sh run` runs): outputs and verdicts
    cli.envelope         `netcatch envelope build|validate`: exit codes, --out, summary.json, draws.csv, picture
    cli.bench            `netcatch bench net|shoot|pursuit --quick`: exit 0, figures printed and in --json
    cli.guards           size and time guards of `run` / `batch`: the estimate (trials x duration) and
                         the "a large batch" warning only far above the usual, progress lines without a
                         terminal, --timeout ending a run / a batch with status timeout, outputs written
    cli.faults           outputs that cannot be written (a read-only or full file system: a small
                         tmpfs mounted in a private mount namespace; a file in the way) and a net
                         shot that cannot be flown: exit 2 naming --out / --json / fire.net_scenario
                         and why, nothing left on the file system

By hand: NETCATCH_BIN=build/apps/netcatch python3 -m pytest test/cli/test_robust_cli.py -q
"""

import csv
import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

from cli_common import REPO, nc, netcatch_bin


def sets(*pairs):
    out = []
    for p in pairs:
        out += ["--set", p]
    return out


def explain(r):
    return f"exit {r.returncode}\n--- stdout:\n{r.stdout}\n--- stderr:\n{r.stderr}"


# ----------------------------------------------------------------------------------------------
# cli.usage
@pytest.mark.parametrize("args,words", [
    ([], ["Usage:", "net", "shoot", "envelope", "run", "batch", "bench"]),
    (["bench"], ["Usage:", "net", "shoot", "pursuit"]),
    (["envelope"], ["Usage:", "build", "validate"]),
], ids=["top", "bench", "envelope"])
def test_usage_without_subcommand_exits_2(tmp_path, args, words):
    r = nc(*args, cwd=tmp_path)
    assert r.returncode == 2, explain(r)
    assert "subcommand is required" in r.stderr, explain(r)
    for w in words:
        assert w in r.stderr, (w, explain(r))
    assert list(tmp_path.iterdir()) == [], "a usage error must write nothing"


def test_usage_help_exits_0(tmp_path):
    r = nc("--help", cwd=tmp_path)
    assert r.returncode == 0, explain(r)
    assert "Usage:" in r.stdout


def test_usage_unknown_subcommand_exits_2(tmp_path):
    r = nc("fly", cwd=tmp_path)
    assert r.returncode == 2, explain(r)
    assert "fly" in r.stderr


# ----------------------------------------------------------------------------------------------
# cli.batch_args: CLI11 checks these before anything runs.
@pytest.mark.parametrize("args,option", [
    (["--trials", "0"], "--trials"),
    (["--trials", "-3"], "--trials"),
    (["--trials", "many"], "--trials"),
    (["--jobs", "0"], "--jobs"),
    (["--jobs", "-1"], "--jobs"),
    (["--trials", "2", "--jobs", "1.5"], "--jobs"),
], ids=["trials0", "trials_negative", "trials_word", "jobs0", "jobs_negative", "jobs_fraction"])
def test_batch_args_rejected(tmp_path, args, option):
    out = tmp_path / "out" / "b"
    r = nc("batch", "paper_sim", *args, "--out", out)
    assert r.returncode == 2, explain(r)
    assert option in r.stderr, explain(r)
    assert not out.parent.exists(), "a rejected batch must write nothing"


# ----------------------------------------------------------------------------------------------
# cli.batch_jobs: the per-trial rows do not depend on the number of worker threads.
SHORT = sets("duration=8", 'modes.commands=["0 search", "1 surround", "4 capture"]')


def test_batch_jobs_1_and_2_identical_rows(tmp_path):
    rows = {}
    for jobs in (1, 2):
        out = tmp_path / f"j{jobs}"
        r = nc("batch", "paper_sim", *SHORT, "--set", "sensing.model=synthetic", "--trials", 4, "--jobs", jobs,
               "--seed", 70, "--out", out, "--quiet")
        assert r.returncode == 0, explain(r)
        s = json.loads((out / "summary.json").read_text())
        assert len(s["per_trial"]) == 4
        rows[jobs] = s["per_trial"]  # (wall times are not in the rows: everything must be equal)
        summary = {k: v for k, v in s.items() if k != "per_trial" and "wall" not in k and "seconds" not in k}
        rows[f"summary{jobs}"] = summary
    assert rows[1] == rows[2], "per-trial rows differ between --jobs 1 and --jobs 2"
    assert rows["summary1"] == rows["summary2"]
    # the rows are not trivially equal: trials differ from each other (seeds 70..73 draw other noise)
    assert len({json.dumps(r, sort_keys=True) for r in rows[1]}) > 1
    assert [r["seed"] for r in rows[1]] == [70, 71, 72, 73]


# ----------------------------------------------------------------------------------------------
# cli.pursuit_default: the main job of `bash apps/bootstrap.sh run`.
def test_pursuit_default_run(tmp_path):
    out = tmp_path / "pd"
    r = nc("run", "--out", out, "--no-plots")
    assert r.returncode == 0, explain(r)
    assert "pursuit_default" in r.stdout
    s = json.loads((out / "summary.json").read_text())
    resolved = (out / "config.resolved.yaml").read_text()
    assert s["status"]["status"] == "complete", s["status"]
    assert s["scorer"] == "full_net"
    assert int((out / "seed.txt").read_text()) == s["seed"]
    assert f"seed: {s['seed']}" in resolved
    assert s["shots_fired"] == len(s["shots"]) >= 1, "the default trial fires (auto-fire from the envelope table)"
    assert s["verdict"] in ("captured", "grazed", "missed")
    order = {"captured": 0, "grazed": 1, "missed": 2}
    assert s["verdict"] == min((shot["verdict"] for shot in s["shots"]), key=order.get), \
        "the run's verdict is its best shot's"
    for shot in s["shots"]:
        assert shot["scorer"] == "full_net" and shot["t_verdict"] > shot["t_fire"]
    for f in ("pursuers.csv", "target.csv", "estimates.csv", "events.csv", "log.npz"):
        assert (out / f).stat().st_size > 0, f
    with open(out / "events.csv") as f:
        kinds = {row[2] for row in csv.reader(f) if len(row) > 2}
    assert {"fire", "verdict"} <= kinds, kinds


# ----------------------------------------------------------------------------------------------
# cli.envelope
# A table of one node of the default grid (shooter at rest, no wind): 0.2 s of CPU, 35 KB.
ONE_NODE = ("table.shooter_vx=[0]", "table.shooter_vy=[0]", "table.shooter_vz=[0]", "table.wind_x=[0]")


def test_envelope_build_and_validate(tmp_path):
    table = tmp_path / "tables" / "t.json"
    # One node of the default grid (the axes are not in the hash): the command's plumbing, not the table
    # (the shipped table's rebuild is envelope_table_test's).
    r = nc("envelope", "build", *sets(*ONE_NODE), "--out", table, "--quiet")
    assert r.returncode == 0, explain(r)
    t = json.loads(table.read_text())
    shipped = json.loads((REPO / "data" / "envelope" / "default.json").read_text())
    # the default build is the shipped table (byte-reproducible builds are tested in envelope_table_test)
    assert t.keys() == shipped.keys()
    assert t["hash"] == shipped["hash"]

    out = tmp_path / "val"
    r = nc("envelope", "validate", *sets("validation.draws=24", "seed=2", f"validation.table={table}"),
           "--out", out)
    assert r.returncode == 0, explain(r)
    assert "accuracy" in r.stdout
    s = json.loads((out / "summary.json").read_text())
    names = [v["name"] for v in s["variants"]] if isinstance(s.get("variants"), list) else list(s["variants"])
    assert {"static", "tof"} <= set(names), names
    with open(out / "draws.csv") as f:
        rows = list(csv.reader(f))
    assert len(rows) == 1 + 24, "draws.csv: a header and one row per draw"
    head = rows[0]
    assert "truth" in head and "fire_static" in head
    truths = {int(float(r[head.index("truth")])) for r in rows[1:]}
    assert truths <= {0, 1, 2}
    assert (out / "config.resolved.yaml").is_file()
    try:
        import matplotlib  # noqa: F401
        assert (out / "envelope.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", "the picture is drawn"
    except ImportError:
        pass


def test_envelope_bad_input_exits_2(tmp_path):
    out = tmp_path / "val"
    r = nc("envelope", "validate", *sets("validation.draws=-1"), "--out", out)
    assert r.returncode == 2 and "validation.draws" in r.stderr, explain(r)
    assert not out.exists()
    r = nc("envelope", "validate", *sets("validation.table=/nonexistent/t.json"), "--out", out)
    assert r.returncode == 2 and "validation.table" in r.stderr, explain(r)
    assert not out.exists()
    # The validation config's mesh key is `target_mesh` (not shoot's target.mesh): the message names
    # the key the user wrote (the fuzzer found it named target.mesh).
    r = nc("envelope", "validate", *sets("target_mesh=meshes/no_such.obj"), "--out", out)
    assert r.returncode == 2 and "target_mesh: meshes/no_such.obj" in r.stderr, explain(r)
    assert not out.exists()
    r = nc("envelope", "build", *sets("bogus=1"), "--out", tmp_path / "t.json")
    assert r.returncode == 2 and "bogus" in r.stderr, explain(r)
    assert not (tmp_path / "t.json").exists()
    (tmp_path / "afile").write_text("keep\n")
    r = nc("envelope", "validate", *sets("validation.draws=4"), "--out", tmp_path / "afile")
    assert r.returncode == 2 and "--out" in r.stderr, explain(r)
    assert (tmp_path / "afile").read_text() == "keep\n"
    r = nc("envelope", "build", "--out", tmp_path)
    assert r.returncode == 2 and "--out" in r.stderr, explain(r)


def test_envelope_from_runs_bad_input_exits_2(tmp_path):
    # validate --from-runs (issue 10): a folder without decision logs, a log of another table, a
    # grid that does not cover the states: exit 2 naming the file / key, nothing written.
    runs = tmp_path / "runs"
    r = nc("batch", "paper_sim", "--trials", "1", "--quiet", "--out", runs,
           *sets("duration=5", 'modes.commands=["0 search", "1 surround", "3 capture"]', "scorer.kind=envelope",
                 "output.decision_states=true"))
    assert r.returncode == 0, explain(r)
    for f in ("decisions.json", "decisions.csv", "decision_paths.csv"):
        assert (runs / f).stat().st_size > 0, f
    out = tmp_path / "val"
    (tmp_path / "empty").mkdir()
    r = nc("envelope", "validate", "--from-runs", tmp_path / "empty", "--out", out)
    assert r.returncode == 2 and "decisions.json" in r.stderr, explain(r)
    assert not out.exists()
    other = tmp_path / "other"
    other.mkdir()
    for f in ("decisions.csv", "decision_paths.csv"):
        (other / f).write_text((runs / f).read_text())
    meta = json.loads((runs / "decisions.json").read_text())
    meta["table_hash"] = "0000000000000000"
    (other / "decisions.json").write_text(json.dumps(meta))
    r = nc("envelope", "validate", "--from-runs", other, "--out", out)
    assert r.returncode == 2 and "table_hash" in r.stderr, explain(r)
    assert not out.exists()
    # Every state far outside the grid (shooter velocity 50 m/s along the heading).
    far = tmp_path / "far"
    far.mkdir()
    (far / "decisions.json").write_text((runs / "decisions.json").read_text())
    (far / "decision_paths.csv").write_text((runs / "decision_paths.csv").read_text())
    with open(runs / "decisions.csv") as f:
        rows = list(csv.reader(f))
    k = rows[0].index("level_vx")
    for row in rows[1:]:
        row[k] = "50"
    with open(far / "decisions.csv", "w", newline="") as f:
        csv.writer(f).writerows(rows)
    r = nc("envelope", "validate", "--from-runs", far, "--out", out)
    assert r.returncode == 2 and "validation.table" in r.stderr and "shooter_vx" in r.stderr, explain(r)
    assert not out.exists()


# ----------------------------------------------------------------------------------------------
# cli.bench: smoke runs of the benchmark modes (figures printed, never asserted on speed).
def test_bench_net_quick(tmp_path):
    j = tmp_path / "net.json"
    r = nc("bench", "net", "--quick", "--only", "explicit-se@1.0", "--only", "adams@1e-3,v1e-3", "--json", j)
    assert r.returncode == 0, explain(r)
    d = json.loads(j.read_text())
    labels = [m["label"] for m in d["integrators"]]
    assert labels == ["explicit-se@1.0", "adams@1e-3,v1e-3"], labels
    for m in d["integrators"]:
        assert m["status"] == "complete" and m["wall_s"] > 0 and m["stats"]["steps"] > 0
        assert 0 <= m["corner_err_m"] < 0.05, m["corner_err_m"]
    assert d["rhs_us"] > 0 and d["jacobian_us"] > 0


def test_bench_shoot_quick(tmp_path):
    j = tmp_path / "shoot.json"
    r = nc("bench", "shoot", "--quick", "--json", j)
    assert r.returncode == 0, explain(r)
    d = json.loads(j.read_text())
    free = d["free_shot"]
    assert free["wall_per_simulated_s"] > 0 and free["cpu_per_simulated_s"] > 0
    assert len(d["load_average_before"]) == 3 and len(d["load_average_after"]) == 3
    variant = d["cases"][0]["variant"]
    cases = {c["case"]: c for c in d["cases"] if c["variant"] == variant}
    assert len(cases) >= 4, list(cases)
    for c in cases.values():
        assert c["wall_per_simulated_s"] > 0 and c["cpu_per_simulated_s"] > 0 and c["simulated_s"] > 0
        # the ratios are the per-simulated-second costs over the free shot's, as printed
        assert abs(c["ratio_wall"] - c["wall_per_simulated_s"] / free["wall_per_simulated_s"]) <= 1e-9 * c["ratio_wall"]
        assert abs(c["ratio_cpu"] - c["cpu_per_simulated_s"] / free["cpu_per_simulated_s"]) <= 1e-9 * c["ratio_cpu"]
        assert c["outcome"] in ("captured", "grazed", "missed")
    assert cases["far (culled)"]["outcome"] == "missed" and cases["far (culled)"]["queries"] == 0
    assert cases["centred capture"]["outcome"] == "captured", "the centred case captures"
    # each case is what its name says on the default net (the graze's point moved with the air net)
    assert cases["near miss"]["outcome"] == "missed" and cases["near miss"]["queries"] > 0, cases["near miss"]
    assert cases["edge graze"]["outcome"] == "grazed", cases["edge graze"]
    assert cases["centred capture, stop at verdict"]["simulated_s"] < cases["centred capture"]["simulated_s"]
    q = {x["variant"]: x for x in d["query"]}
    assert q[variant]["us_per_query"] > 0 and q[variant]["states"] > 0
    # --query-only: the query replay alone, the same recorded states
    j2 = tmp_path / "query.json"
    r = nc("bench", "shoot", "--quick", "--query-only", "--json", j2)
    assert r.returncode == 0, explain(r)
    d2 = json.loads(j2.read_text())
    assert "cases" not in d2 and "free_shot" not in d2, sorted(d2)
    q2 = {x["variant"]: x for x in d2["query"]}
    assert q2[variant]["states"] == q[variant]["states"] and q2[variant]["us_per_query"] > 0


def test_bench_pursuit_quick(tmp_path):
    j = tmp_path / "pursuit.json"
    r = nc("bench", "pursuit", "--quick", "--trials", 2, "--json", j)
    assert r.returncode == 0, explain(r)
    d = json.loads(j.read_text())
    assert d["paper_sim"]["real_time_factor"] > 0
    assert d["paper_field_batch"]["trials"] == 2
    assert 0 <= d["paper_field_batch"]["capture_rate"] <= 1


# ----------------------------------------------------------------------------------------------
# cli.faults
# The command runs inside a private mount namespace (unshare) where a tmpfs with `opts` is mounted
# on `mnt`: read-only ("ro") or tiny ("size=16k", full after a few files). The listing of `mnt`
# after the command is printed from inside the namespace (the mount ends with it).
IN_TMPFS = r"""
dir="$1"; opts="$2"; shift 2
mount -t tmpfs -o "$opts" tmpfs "$dir" || exit 97
"$@"; rc=$?
echo "@@listing"; ls -A "$dir"
exit $rc
"""


def in_tmpfs(tmp_path, opts, *args):
    """(exit code, stderr, the tmpfs's entries after the run) of `netcatch args` with --out etc. under
    tmp_path/mnt, a tmpfs mounted with opts. Skips where mount namespaces are not available."""
    if shutil.which("unshare") is None:
        pytest.skip("unshare (util-linux) not found")
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    ns = ["unshare", "--mount"] if os.geteuid() == 0 else ["unshare", "--user", "--map-root-user", "--mount"]
    r = subprocess.run([*ns, "sh", "-c", IN_TMPFS, "sh", str(mnt), opts, netcatch_bin(), *map(str, args)],
                       capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=600, cwd=tmp_path)
    if r.returncode == 97 or "@@listing" not in r.stdout:
        pytest.skip(f"cannot mount a tmpfs in a private mount namespace here: {r.stderr.strip()}")
    listing = r.stdout.split("@@listing\n", 1)[1].split()
    assert list(mnt.iterdir()) == [], "the tmpfs was not private: the command wrote on the real folder"
    return r.returncode, r.stderr, listing


# Each writing command, its output under mnt/, and a tmpfs size its outputs do not fit in.
WRITERS = {
    "net": (["net", *sets("solver.method=explicit", "output.nodes=true", "duration=0.2"), "--quiet",
             "--out", "mnt/shot"], "16k"),
    "run": (["run", *sets("duration=3"), "--quiet", "--no-plots", "--out", "mnt/run"], "16k"),
    "batch": (["batch", "--trials", "2", *sets("duration=3"), "--quiet", "--out", "mnt/batch"], "4k"),
    # one node of the default grid (35 KB, 0.2 s of CPU against 45 nodes' ~11 s in air): the write faults, not the table
    "envelope_build": (["envelope", "build", *sets(*ONE_NODE), "--quiet", "--out", "mnt/table.json"], "16k"),
}


@pytest.mark.parametrize("cmd", list(WRITERS))
def test_faults_read_only_file_system(tmp_path, cmd):
    argv, _ = WRITERS[cmd]
    rc, err, listing = in_tmpfs(tmp_path, "ro", *argv)
    assert rc == 2, f"exit {rc}: {err}"
    assert "--out" in err and "Read-only file system" in err and "nothing written" in err, err
    assert listing == [], f"left on the read-only file system: {listing}"


@pytest.mark.parametrize("cmd", list(WRITERS))
def test_faults_full_file_system(tmp_path, cmd):
    argv, size = WRITERS[cmd]
    rc, err, listing = in_tmpfs(tmp_path, f"size={size}", *argv)
    assert rc == 2, f"exit {rc}: {err}"
    assert "--out" in err and "No space left on device" in err and "nothing written" in err, err
    assert listing == [], f"a full disk left {listing}: a cut folder or temporary file"


@pytest.mark.parametrize("args,opt", [
    (["run", "--quiet", "--no-plots", "--out"], "--out"),
    (["batch", "--trials", "1", "--quiet", "--out"], "--out"),
    (["envelope", "build", "--quiet", "--out"], "--out"),
    (["bench", "pursuit", "--quick", "--trials", "1", "--json"], "--json"),
    (["bench", "net", "--quick", "--only", "explicit", "--json"], "--json"),
], ids=["run", "batch", "envelope_build", "bench_pursuit", "bench_net"])
def test_faults_a_file_in_the_way(tmp_path, args, opt):
    """The output's folder is a regular file: exit 2 naming the option before any work; the file
    unchanged and nothing else written."""
    (tmp_path / "afile").write_text("keep me\n")
    r = nc(*args, tmp_path / "afile" / "out", cwd=tmp_path)
    assert r.returncode == 2, explain(r)
    assert opt in r.stderr and "afile" in r.stderr and "not a folder" in r.stderr, explain(r)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]
    assert (tmp_path / "afile").read_text() == "keep me\n"


@pytest.mark.parametrize("cmd", ["run", "batch"])
def test_faults_envelope_shot_that_cannot_fly(tmp_path, cmd):
    """The net the envelope is built from cannot be flown (BDF-KLU allowed 5 steps per output
    interval gives up with CV_TOO_MUCH_WORK): exit 2 naming fire.net_scenario and CVODE's flag,
    no output (it was exit 1, an internal error)."""
    net = tmp_path / "net.yaml"
    net.write_text("solver:\n  method: bdf-klu\n  max_num_steps: 5\n")
    extra = ["--trials", "2"] if cmd == "batch" else ["--no-plots"]
    r = nc(cmd, *extra, *sets("fire.table=none", f"fire.net_scenario={net}"), "--out", tmp_path / "out",
           cwd=tmp_path)
    assert r.returncode == 2, explain(r)
    assert "fire.net_scenario" in r.stderr and "CV_TOO_MUCH_WORK" in r.stderr, explain(r)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["net.yaml"]


# ----------------------------------------------------------------------------------------------
# cli.guards
def test_guards_small_batch_estimates_without_warning(tmp_path):
    r = nc("batch", "--trials", 2, *sets("duration=2"), "--out", tmp_path / "b", cwd=tmp_path)
    assert r.returncode == 0, explain(r)
    assert "estimate: about" in r.stdout, explain(r)
    assert "a large" not in r.stderr, "the guard warned about a 2-trial batch"


def test_guards_large_batch_warns_shows_progress_and_stops_at_its_timeout(tmp_path):
    # 20,000 trials x 40 s: ~800,000 simulated seconds, far above the usual; --timeout 12 ends it.
    out = tmp_path / "b"
    r = nc("batch", "--trials", 20000, "--timeout", 12, "--out", out, cwd=tmp_path)
    assert r.returncode == 3, explain(r)
    assert "netcatch batch: a large batch: 20000 trials x 40 s simulated: about" in r.stderr, explain(r)
    assert "--timeout S limits the wall time" in r.stderr, explain(r)
    # Without a terminal: a progress line once the batch has run 10 s (cli_util.h ProgressBar).
    assert "  trials: " in r.stderr and "s to go" in r.stderr, explain(r)
    s = json.loads((out / "summary.json").read_text())
    rows = s["per_trial"]
    assert len(rows) == 20000 == s["trials"]
    done = [x for x in rows if x["status"] == "complete"]
    skipped = [x for x in rows if x["status"] == "timeout" and x["message"].startswith("not started")]
    assert done and skipped, "the batch neither ran some trials nor stopped before the rest"
    assert s["valid_trials"] == len(done) and s["failed_trials"] == 20000 - len(done)
    assert s["failed_by_status"]["timeout"] == 20000 - len(done)
    assert all(x["status"] in ("complete", "timeout") for x in rows)


def test_guards_run_timeout_ends_the_run_with_outputs(tmp_path):
    # 200,000 s of surround without a capture command (no shot ends the trial; ~200 s at the loop's
    # ~1,000x real time on one core) cut at 3 s; no CSV or NPZ logs (3 s of the loop is ~3,000 s of
    # logs, a few hundred MB of text).
    out = tmp_path / "run"
    r = nc("run", *sets("duration=200000", 'modes.commands=["0 surround"]', "output.csv=false", "output.npz=false"),
           "--timeout", 3, "--no-plots", "--out", out, cwd=tmp_path)
    assert r.returncode == 3, explain(r)
    assert "a large run: 200000 s simulated" in r.stderr, explain(r)
    s = json.loads((out / "summary.json").read_text())
    assert s["status"]["status"] == "timeout", s["status"]
    assert "--timeout 3" in s["status"]["message"], s["status"]
    assert 0 < s["status"]["t_reached"] < 200000
    assert (out / "events.csv").is_file() and (out / "config.resolved.yaml").is_file()


@pytest.mark.parametrize("cmd", ["run", "batch"])
def test_guards_negative_timeout_rejected(tmp_path, cmd):
    r = nc(cmd, "--timeout", -1, "--out", tmp_path / "o", cwd=tmp_path)
    assert r.returncode == 2, explain(r)
    assert "--timeout" in r.stderr, explain(r)
    assert list(tmp_path.iterdir()) == []
