#!/usr/bin/env python3
"""Config fuzzer of the `netcatch` program (issue 13, deliverable 1).

Every subcommand that reads a config (net, shoot, envelope build, envelope validate, run, batch,
vision eval, vision dataset) is run on mutated inputs: wrong types, quoted numbers, out-of-range
and non-finite values, huge sizes, unknown keys, malformed YAML, missing / unreadable / directory
config files, missing includes, bad command-line options. `envelope replay` reads a validation
folder instead: each case copies a baseline folder (2 draws) and mutates its config.resolved.yaml
(as above), a cell, column or the bytes of draws.csv, summary.json (table_hash), the folder itself,
or --draw. Each case must end with

    exit 0 or 3   (complete / non-complete status: outputs written), or
    exit 2        (bad input): the message on stderr names a config key or the option / file at
                  fault, and nothing exists at --out,

and never with a crash (a signal, exit 1 = internal error, any other code) or a hang (no exit
within --case-timeout s). Mutations start from a cheap baseline per command (a short shot, a
one-node table, two validation draws, ...) so a valid mutation also finishes fast; `shoot` runs with
--no-plots (its shot.png is apps/plot_net.py, no input handling of netcatch's: ~1.5 s of a valid case's
~2 s; 125 shoot cases 35.6 -> 15.0 s wall, 28 -> 12 s CPU, at contact.frequency 20000, load 7.5).
`envelope validate` runs with --no-plots too (its envelope.png, apps/plot_envelope.py, is ~1.5 s of CPU
of a valid case's ~2 s).

    python3 test/fuzz/fuzz_cli.py --bin build/apps/netcatch --cases 10000 --seed 1 --jobs 2

prints a table of outcomes by command and exit code and the failures (each with the command line
that reruns just that case: --seed S --only INDEX, its argv and its config), writes --report FILE
(JSON) when asked, and exits 1 if any case failed. Each case's result is appended to --jsonl FILE
(default with --report: the report's name with .jsonl) as it ends, and a progress line (cases ended,
failures, wall, CPU, time to go) goes to stderr every --progress-every s; SIGTERM / SIGINT kills the
running cases and reports those that ended (exit 3 if none failed: an incomplete run is no pass);
--summarize FILE.jsonl prints the table of a run's jsonl, finished or not. The same seed and --commands give the same cases:
case i does not depend on --cases; case i is the next case of the (i mod L)-th command of the list
(L commands), drawn from that command's own seeded stream, so a command's cases stay the same when
the list changes (their indices move). --cases-file FILE reruns listed cases instead (e.g.
test/fuzz/regressions.json, every earlier failure: ctest fuzz.regressions). ctest runs 1,000 cases of the 8 config commands (fuzz.cli, label
fuzz; the first 200 of them in the sanitizer tree, label sanitize too) and 200 of `envelope replay`
(fuzz.replay, label fuzz) (test/cli/CMakeLists.txt); the default list has all 9.
"""

import argparse
import json
import math
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import yaml

# A run stopped by SIGTERM / SIGINT (e.g. a time limit) kills the running cases and reports the cases
# that ended: STOP is set, RUNNING holds the live child processes.
STOP = threading.Event()
RUNNING = set()
RUNNING_LOCK = threading.Lock()

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "data"

# Per command: the argv prefix, the default config file, cheap baseline overrides (applied before
# the mutation so that valid mutations stay fast), extra arguments, and what --out names.
COMMANDS = {
    "net": dict(argv=["net"], config="scenarios/net_default.yaml", out="dir",
                base=["duration=0.01", "output.rate_hz=200"], extra=["--quiet"]),
    "shoot": dict(argv=["shoot"], config="scenarios/shoot_default.yaml", out="dir",
                  base=["duration=0.01", "output.rate_hz=200"], extra=["--quiet", "--no-plots"]),
    "envelope_build": dict(argv=["envelope", "build"], config="scenarios/envelope_default.yaml", out="file",
                           base=["table.shooter_vx=[0]", "table.shooter_vy=[0]", "table.shooter_vz=[0]",
                                 "duration=0.3"], extra=["--quiet"]),
    "envelope_validate": dict(argv=["envelope", "validate"], config="scenarios/envelope_validate.yaml", out="dir",
                              base=["validation.draws=2", "validation.window=0.3"], extra=["--quiet", "--no-plots"]),
    "run": dict(argv=["run"], config="scenarios/pursuit_default.yaml", out="dir",
                base=["duration=0.5"], extra=["--quiet", "--no-plots"]),
    "batch": dict(argv=["batch"], config="scenarios/pursuit_default.yaml", out="dir",
                  base=["duration=0.5"], extra=["--quiet", "--trials", "2", "--jobs", "2"]),
    # The folder `envelope replay` reads: envelope_validate's baseline run once (replay_base);
    # `config` names the file whose keys are mutated.
    "envelope_replay": dict(argv=["envelope", "replay"], config="config.resolved.yaml", out="dir", folder=True,
                            base=[], extra=["--quiet", "--no-plots"]),
    "vision_eval": dict(argv=["vision", "eval"], config="scenarios/vision_wide.yaml", out="dir",
                        base=["scenes.sequences=1", "scenes.frames=2", "eval.example_frames=0"], extra=["--quiet"]),
    "vision_dataset": dict(argv=["vision", "dataset"], config="scenarios/vision_wide.yaml", out="dir",
                           base=["scenes.sequences=1", "scenes.frames=2"], extra=["--quiet", "--frames", "2"]),
}

# Values by kind of mutation. Sizes are the dangerous ones: each must be refused (exit 2), or
# run to completion / to a status (exit 0 / 3) within the case timeout.
WRONG_TYPES = ["abc", "'1.5'", "\"20\"", "!!str 3", "[1, 2]", "{a: 1}", "true", "null", "~", "''", "[]",
               "[1, 'x', 3]", "0x1F", "1_000", "--1", "1e", "[[1]]"]
NUMBERS = ["0", "-1", "-0.0", "1e-300", "-1e-300", "1e300", "-1e300", "1e18", "2147483648", "-2147483649",
           "9223372036854775808", "0.5", "7", "3.0", "1e-9"]
NON_FINITE = [".nan", ".inf", "-.inf", ".NaN", "+.inf"]
HUGE = ["1000", "100000", "1e6", "1e9", "4294967296", "65536", "50000"]
TYPO_SUFFIX = ["s", "_", "x"]


def flatten(node, prefix=""):
    """Dotted key -> value of a nested mapping (lists are leaves)."""
    out = {}
    if isinstance(node, dict):
        for k, v in node.items():
            key = f"{prefix}.{k}" if prefix else str(k)
            if isinstance(v, dict) and v:
                out.update(flatten(v, key))
            else:
                out[key] = v
    return out


def replay_base(bin_, work):
    """The validation folder `envelope replay` cases start from (envelope_validate's baseline)."""
    spec = COMMANDS["envelope_validate"]
    out = work / "replay_base"
    cmd = [bin_, *spec["argv"], str(DATA / spec["config"])]
    for s in spec["base"]:
        cmd += ["--set", s]
    cmd += [*spec["extra"], "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=600)
    if r.returncode != 0:
        raise SystemExit(f"fuzz_cli: the replay baseline failed (exit {r.returncode}):\n{' '.join(cmd)}\n{r.stderr}")
    return out


def resolved_keys(bin_, name, spec, work):
    """The command's every key (from one baseline run's resolved config)."""
    if spec.get("folder"):
        return flatten(yaml.safe_load((replay_base(bin_, work) / spec["config"]).read_text()))
    out = work / f"baseline_{name}" / ("t.json" if spec["out"] == "file" else "o")
    out.parent.mkdir(parents=True, exist_ok=True)
    cmd = [bin_, *spec["argv"], str(DATA / spec["config"])]
    for s in spec["base"]:
        cmd += ["--set", s]
    cmd += [*spec["extra"], "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=600)
    if r.returncode not in (0, 3):
        raise SystemExit(f"fuzz_cli: the baseline of {name} failed (exit {r.returncode}):\n{' '.join(cmd)}\n{r.stderr}")
    if spec["out"] == "file":
        cfg = yaml.safe_load(json.loads(out.read_text())["config"])
    else:
        cfg = yaml.safe_load((out / "config.resolved.yaml").read_text())
    return flatten(cfg)


def yaml_text(key, value_text):
    """A nested YAML snippet setting dotted key to the raw YAML value text."""
    parts = key.split(".")
    lines = []
    for depth, p in enumerate(parts[:-1]):
        lines.append("  " * depth + p + ":")
    lines.append("  " * (len(parts) - 1) + f"{parts[-1]}: {value_text}")
    return "\n".join(lines) + "\n"


def mutate(rng, keys, spec):
    """One case: (description, how, payload). how: set | yaml | file | args."""
    key = rng.choice(sorted(keys))
    kind = rng.choices(["wrong_type", "number", "non_finite", "huge", "unknown_key", "malformed_yaml",
                        "missing_file", "directory_config", "missing_include", "bad_option", "multi",
                        "empty_file", "binary_file", "deep_unknown", "section_value"],
                       weights=[14, 14, 8, 10, 8, 7, 3, 2, 3, 4, 10, 2, 2, 3, 3])[0]
    via = rng.choice(["set", "yaml"])
    if kind == "wrong_type":
        return kind, via, [(key, rng.choice(WRONG_TYPES))]
    if kind == "number":
        return kind, via, [(key, rng.choice(NUMBERS))]
    if kind == "non_finite":
        v = rng.choice(NON_FINITE)
        if isinstance(keys[key], list) and keys[key]:
            n = len(keys[key])
            lst = [str(x) for x in keys[key]]
            lst[rng.randrange(n)] = v
            v = "[" + ", ".join(lst) + "]"
        return kind, via, [(key, v)]
    if kind == "huge":
        return kind, via, [(key, rng.choice(HUGE))]
    if kind == "unknown_key":
        parts = key.split(".")
        parts[-1] = parts[-1] + rng.choice(TYPO_SUFFIX)
        return kind, via, [(".".join(parts), "1")]
    if kind == "deep_unknown":
        return kind, via, [(key + ".sub", "1")]
    if kind == "section_value":
        section = key.split(".")[0]
        if section == key:
            return kind, via, [(key, "{x: 1}")]
        return kind, via, [(section, rng.choice(["5", "[1, 2]", "abc"]))]
    if kind == "multi":
        picks = rng.sample(sorted(keys), k=min(3, len(keys)))
        pool = WRONG_TYPES + NUMBERS + NON_FINITE + HUGE
        return kind, via, [(k, rng.choice(pool)) for k in picks]
    if kind == "malformed_yaml":
        texts = ["net: [a, b\n", "a:\n  b: 1\n   c: 2\n", "- a\n- b\n", "key: 'unterminated\n", "a: b: c\n",
                 "\tnet: 1\n", "{", "includes: 5\n", "includes: [[1]]\n", "a: &x 1\nb: *y\n", ": :\n",
                 "includes: [{a: 1}]\n"]
        return kind, "file", rng.choice(texts)
    if kind == "empty_file":
        return kind, "file", ""
    if kind == "binary_file":
        return kind, "file", bytes(rng.randrange(256) for _ in range(64)).decode("latin-1")
    if kind == "missing_file":
        return kind, "path", "/nonexistent/netcatch_fuzz.yaml"
    if kind == "directory_config":
        return kind, "path", "DIR"
    if kind == "missing_include":
        return kind, "file", "includes: [no_such_file_fuzz.yaml]\n"
    # bad_option
    opts = [["--set"], ["--set", "=1"], ["--set", "a..b=1"], ["--set", key], ["--no-such-option"],
            ["--out"], ["--seed", "x"], ["--trials", "0"], ["--jobs", "-2"], ["--frames", "-1"],
            ["--set", key + "=[1, 2"], ["--set", "." + key + "=1"]]
    return kind, "args", rng.choice(opts)


# envelope replay: what a case does to the folder besides its config (mutate_replay).
DRAWS_CELLS = ["abc", "", "nan", "inf", "-inf", "1e400", "-1", "3", "2.5", "1e300", "-1e300", "0x10", "1,2", "\"1\""]
DRAW_ARGS = ["-1", "2", "1000000000", "9223372036854775808", "x", "", "0.5", "1e3", "--quiet"]
DRAW_COLUMNS = ["draw", "x_S", "y_S", "z_S", "vx_S", "vy_S", "vz_S", "yaw", "shooter_vx", "shooter_vy", "shooter_vz",
                "wind_x", "axis_pitch_deg", "truth", "first_contact_time", "twin_truth", "cross_time", "cross_radius",
                "source", "trial", "pursuer", "t_run", "path_end"]


def mutate_replay(rng, keys, spec):
    """One `envelope replay` case: (kind, how, payload); how: set (config.resolved.yaml keys) | file
    (config.resolved.yaml replaced) | draws | summary | folder | draw_arg."""
    where = rng.choices(["config", "draws", "summary", "folder", "draw_arg"], weights=[40, 35, 10, 5, 10])[0]
    if where == "config":
        kind, how, payload = mutate(rng, keys, spec)
        if how == "yaml":
            how = "set"  # one way in: the key's value in config.resolved.yaml
        if how == "path":
            return kind, "folder", "config_missing" if payload != "DIR" else "config_is_dir"
        if how == "args":
            return "bad_option", "draw_arg", rng.choice(DRAW_ARGS)
        return kind, how, payload
    if where == "draws":
        kind = rng.choice(["cell", "cell", "cell", "drop_column", "truncate", "empty", "missing", "header_only",
                           "extra_field", "swap_rows", "binary"])
        if kind == "cell":
            return kind, "draws", (rng.randrange(2), rng.choice(DRAW_COLUMNS), rng.choice(DRAWS_CELLS))
        if kind == "drop_column":
            return kind, "draws", rng.choice(DRAW_COLUMNS)
        if kind == "truncate":
            return kind, "draws", rng.random()
        if kind == "binary":
            return kind, "draws", bytes(rng.randrange(256) for _ in range(64)).decode("latin-1")
        return kind, "draws", None
    if where == "summary":
        return rng.choice([("summary_malformed", "summary", "{\"table_hash\": "),
                           ("summary_hash", "summary", {"table_hash": "0123456789abcdef"}),
                           ("summary_hash_type", "summary", {"table_hash": 12}),
                           ("summary_list", "summary", []),
                           ("summary_missing", "summary", None)])
    if where == "folder":
        kind = rng.choice(["folder_missing", "folder_is_file", "folder_empty"])
        return kind, "folder", kind
    return "draw_arg", "draw_arg", rng.choice(DRAW_ARGS)


def replay_folder(base, d, kind, how, payload):
    """The case's folder: a copy of the baseline with the mutation applied. Returns (folder, what
    an exit-2 message may name, the --draw argument)."""
    folder = d / "val"
    shutil.copytree(base, folder)
    cfg, draws, summary = folder / "config.resolved.yaml", folder / "draws.csv", folder / "summary.json"
    draw = "1"
    if how == "set":
        # Each mutated key's value in the resolved config: the raw YAML text of the value.
        tree = yaml.safe_load(cfg.read_text())
        raw = {}
        for n, (key, value) in enumerate(payload):
            node = tree
            parts = key.split(".")
            for p in parts[:-1]:
                if not isinstance(node.get(p), dict):
                    node[p] = {}
                node = node[p]
            node[parts[-1]] = f"FUZZVALUE{n}"
            raw[f"FUZZVALUE{n}"] = value
        text = yaml.safe_dump(tree, sort_keys=False)
        for mark, value in raw.items():
            text = text.replace(mark, value)
        cfg.write_text(text)
        names = [k for k, _ in payload]
        if kind == "deep_unknown":
            names += [k[: -len(".sub")] for k, _ in payload]
        return folder, names, draw
    if how == "file":
        cfg.write_text(payload, encoding="latin-1")
        return folder, ["config.resolved.yaml", "includes"], draw
    if how == "draws":
        lines = draws.read_text().splitlines()
        head = lines[0].split(",")
        names = ["draws.csv", "--draw"]
        if kind == "cell":
            row, col, value = payload
            cells = lines[1 + row].split(",")
            cells[head.index(col)] = value
            lines[1 + row] = ",".join(cells)
            draw, names = str(row), names + [col]
        elif kind == "drop_column":
            k = head.index(payload)
            lines = [",".join(c for j, c in enumerate(line.split(",")) if j != k) for line in lines]
            names.append(payload)
        elif kind == "header_only":
            lines = lines[:1]
        elif kind == "extra_field":
            lines[2] += ",7"
        elif kind == "swap_rows":
            lines[1], lines[2] = lines[2], lines[1]
        if kind == "truncate":
            raw = draws.read_bytes()
            draws.write_bytes(raw[: int(payload * len(raw))])
        elif kind == "binary":
            draws.write_text(payload, encoding="latin-1")
        elif kind == "empty":
            draws.write_text("")
        elif kind == "missing":
            draws.unlink()
        else:
            draws.write_text("\n".join(lines) + "\n")
        return folder, names, draw
    if how == "summary":
        if payload is None:
            summary.unlink()
        else:
            summary.write_text(payload if isinstance(payload, str) else json.dumps(payload))
        return folder, ["summary.json", "table_hash", "validation.table"], draw
    if how == "draw_arg":
        return folder, ["--draw"], payload
    # how == "folder": payload says what
    if payload in ("folder_missing", "folder_is_file", "folder_empty"):
        shutil.rmtree(folder)
    if payload == "folder_is_file":
        folder.write_text("not a folder\n")
    elif payload == "folder_empty":
        folder.mkdir()
    elif payload in ("config_missing", "config_is_dir"):
        cfg.unlink()
        if payload == "config_is_dir":
            cfg.mkdir()
    return folder, ["FOLDER", "config.resolved.yaml", "val"], draw


def run_case(bin_, name, spec, case, work, idx, timeout):
    kind, how, payload = case
    d = work / f"c{idx}"
    d.mkdir()
    out = d / "out" / ("t.json" if spec["out"] == "file" else "o")
    config = str(DATA / spec["config"])
    args = []
    keys_named = []
    if how == "set":
        for k, v in payload:
            args += ["--set", f"{k}={v}"]
            keys_named.append(k)
    elif how == "yaml":
        text = f"includes: [{json.dumps(config)}]\n"
        for k, v in payload:
            text += yaml_text(k, v)
            keys_named.append(k)
        p = d / "case.yaml"
        p.write_text(text)
        config = str(p)
    if kind == "deep_unknown":
        # KEY.sub under a KEY that holds a value: the fault is KEY's value (a mapping where a number
        # or a list belongs), so the message names KEY, the deepest key that exists.
        keys_named += [k[: -len(".sub")] for k, _ in payload]
    if how == "file":
        p = d / "case.yaml"
        p.write_text(payload, encoding="latin-1")
        config = str(p)
        keys_named = ["case.yaml", "includes"]
    elif how == "path":
        if payload == "DIR":
            (d / "a_dir.yaml").mkdir()
            config = str(d / "a_dir.yaml")
            keys_named = ["a_dir.yaml"]
        else:
            config = payload
            keys_named = [Path(payload).name]
    if spec.get("folder"):
        # envelope replay: the mutation is in the folder (or --draw), not in a config argument.
        folder, keys_named, draw = replay_folder(work / "replay_base", d, kind, how, payload)
        cmd = [bin_, *spec["argv"], str(folder), "--draw", draw, *spec["extra"], "--out", str(out)]
        config = str(folder / "config.resolved.yaml")
        if how == "set":
            how = "yaml"  # a key's value in a YAML file: the verdict below wants that key named
        elif how != "file":
            how = "folder"
    else:
        cmd = [bin_, *spec["argv"], config]
        # The baseline goes first so the mutation (a --set of the same key, or the file) wins.
        base_sets = sum((["--set", s] for s in spec["base"] if s.split("=")[0] not in keys_named), [])
        cmd += base_sets + args
        extra = list(spec["extra"])
        if how == "args":
            extra = list(payload) + extra
            keys_named = [a.split("=")[0].lstrip(".") for a in payload if not a.startswith("--")] + \
                         [a for a in payload if a.startswith("--")]
        cmd += extra + ["--out", str(out)]
    t0 = time.monotonic()
    if STOP.is_set():
        shutil.rmtree(d, ignore_errors=True)
        return None
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True,
                            errors="replace", cwd=d)
    with RUNNING_LOCK:
        RUNNING.add(proc)
    try:
        _, err = proc.communicate(timeout=timeout)
        rc = proc.returncode
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
        rc = "hang"
    finally:
        with RUNNING_LOCK:
            RUNNING.discard(proc)
    wall = time.monotonic() - t0
    if STOP.is_set() and (rc == "hang" or (isinstance(rc, int) and rc < 0)):
        shutil.rmtree(d, ignore_errors=True)
        return None  # killed by the stop, not by itself: the case did not end
    verdict = "ok"
    why = ""
    if rc == "hang":
        verdict, why = "hang", f"no exit within {timeout} s"
    elif rc < 0:
        verdict, why = "crash", f"killed by signal {-rc} ({signal.Signals(-rc).name})"
    elif rc == 2:
        named = any(k and k in err for k in keys_named)
        if out.exists() or out.parent.exists():
            verdict, why = "wrote_on_bad_input", f"{out.parent} exists after exit 2"
        elif how in ("set", "yaml") and not named:
            # A mutated key refused: the message must name that key (dotted path), nothing less.
            verdict, why = "unnamed", f"exit 2 without naming the key {' / '.join(keys_named)}"
        elif not named and not ("config error" in err or "--" in err):
            verdict, why = "unnamed", "exit 2 without naming the option / file"
    elif rc not in (0, 3):
        verdict, why = "crash", f"exit {rc}"
    named_exact = rc == 2 and any(k and k in err for k in keys_named)
    config_text = Path(config).read_text(encoding="latin-1") if how in ("yaml", "file") else ""
    shutil.rmtree(d, ignore_errors=True)
    return dict(index=idx, command=name, kind=kind, how=how, payload=payload if how != "file" else payload[:80], rc=rc,
                config_text=config_text,
                verdict=verdict, why=why, stderr=err[-400:], wall=wall, named_exact=named_exact,
                argv=" ".join(f"'{a}'" if " " in a or "[" in a or "{" in a else a for a in cmd))


def outcome(r):
    """The table column of one case: exit0 / exit2 / exit3, or what went wrong."""
    if r["rc"] == "hang":
        return "hang"
    if isinstance(r["rc"], int) and r["rc"] < 0:
        return "signal"
    if r["rc"] in (0, 2, 3):
        return f"exit{r['rc']}"
    return "exit1" if r["rc"] == 1 else "exit_other"


COLUMNS = ["exit0", "exit2", "exit3", "exit1", "exit_other", "signal", "hang", "failed"]


def print_report(results, seed, jobs, case_timeout, wall, names, cases_file, bin_, planned=None, cpu=None,
                 short="stopped early"):
    """The table of outcomes by command and exit code, and the failures; returns (counts, totals, failures)."""
    counts = {}
    for r in results:
        c = counts.setdefault(r["command"], dict({"cases": 0}, **{k: 0 for k in COLUMNS}))
        c["cases"] += 1
        c[outcome(r)] += 1
        if r["verdict"] != "ok":
            c["failed"] += 1
    failures = [r for r in results if r["verdict"] != "ok"]
    slowest = max(results, key=lambda r: r["wall"]) if results else None
    ended = f"{len(results)} cases" + (f" ended of {planned} planned ({short})" if planned not in (None, len(results))
                                       else "")
    print(f"fuzz_cli: {ended}, seed {seed}, {jobs} jobs, case timeout {case_timeout:g} s, "
          f"{wall:.1f} s wall" + (f", {cpu[0]:.1f} s user + {cpu[1]:.1f} s sys CPU (the cases)" if cpu else "")
          + f"; load average {os.getloadavg()[0]:.2f}"
          + (f"; slowest case #{slowest['index']} ({slowest['command']}, {slowest['kind']}) {slowest['wall']:.2f} s"
             if slowest else ""))
    print(f"  {'command':18s} {'cases':>6s} " + " ".join(f"{k:>10s}" for k in COLUMNS))
    totals = dict({"cases": 0}, **{k: 0 for k in COLUMNS})
    for n, c in counts.items():
        print(f"  {n:18s} {c['cases']:6d} " + " ".join(f"{c[k]:10d}" for k in COLUMNS))
        for k in totals:
            totals[k] += c[k]
    print(f"  {'total':18s} {totals['cases']:6d} " + " ".join(f"{totals[k]:10d}" for k in COLUMNS))
    print("  (failed = a signal, a hang, exit 1 or any other code, or an exit 2 that wrote to --out or did not "
          "name the key)")
    by = {}
    for r in failures:
        by.setdefault(r["verdict"], []).append(r)
    me = os.path.relpath(__file__)
    for v, rs in by.items():
        print(f"  {v}: {len(rs)}")
        for r in rs[:10]:
            print(f"    case #{r['index']} [{r['command']} {r['kind']}] {r['why']}: {r['how']} {r['payload']!r}\n"
                  f"      reproduce: python3 {me} --bin {bin_} "
                  + (f"--cases-file {cases_file} " if cases_file else f"--seed {seed} --commands {','.join(names)} ")
                  + f"--only {r['index']}\n      argv: {r['argv']}")
            if r["config_text"]:
                print("      config:\n" + "".join(f"        | {line}\n" for line in r["config_text"][:600].splitlines()))
            print(f"      stderr: {r['stderr'].strip()[-300:]}")
    return counts, totals, failures


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.environ.get("NETCATCH_BIN", str(REPO / "build" / "apps" / "netcatch")))
    ap.add_argument("--cases", type=int, default=int(os.environ.get("NETCATCH_FUZZ_CASES", "1000")),
                    help="number of cases (default $NETCATCH_FUZZ_CASES or 1000)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2, help="cases run at once (processes)")
    ap.add_argument("--case-timeout", type=float, default=120.0, help="s; a case still running is a hang")
    ap.add_argument("--commands", default=",".join(COMMANDS), help="comma-separated subset")
    ap.add_argument("--only", default="",
                    help="comma-separated case indices: rerun just these cases of the same --seed / --cases / "
                         "--commands (the reproducer the failure list prints)")
    ap.add_argument("--report", help="write every case and the counts as JSON here")
    ap.add_argument("--jsonl", help="append each case's result as one JSON line here as it ends (default with "
                                    "--report: the report's name with .jsonl), so a run cut short keeps what ended")
    ap.add_argument("--progress-every", type=float, default=60.0,
                    help="s between progress lines on stderr (counts so far, failures, time to go); 0 = none")
    ap.add_argument("--summarize", metavar="JSONL",
                    help="print the table and failures of the cases a (possibly unfinished) run's --jsonl holds, "
                         "and exit (1 if any failed); runs nothing")
    ap.add_argument("--cases-file",
                    help="run exactly the cases listed in this JSON file ({\"cases\": [{index, command, kind, how, "
                         "payload}, ...]}, e.g. test/fuzz/regressions.json: earlier failures) instead of drawing them")
    a = ap.parse_args()
    if a.summarize:
        lines = [ln for ln in Path(a.summarize).read_text().splitlines() if ln.strip()]
        head = json.loads(lines[0]) if lines else {}
        results = sorted((json.loads(ln) for ln in lines[1:]), key=lambda r: r["index"])
        last_t = max([r.get("t_end", 0.0) for r in results], default=0.0)
        _, _, failures = print_report(results, head.get("seed"), head.get("jobs"), head.get("case_timeout", 0),
                                      last_t, head.get("commands", []), head.get("cases_file"), head.get("bin"),
                                      planned=head.get("planned"), short="still running, or stopped")
        return 1 if failures else (3 if head.get("planned") != len(results) else 0)
    a.bin = str(Path(a.bin).resolve())
    if not Path(a.bin).is_file():
        raise SystemExit(f"fuzz_cli: {a.bin} not found (build netcatch or pass --bin)")
    names = [n for n in a.commands.split(",") if n]
    unknown = [n for n in names if n not in COMMANDS]
    if unknown:
        raise SystemExit(f"fuzz_cli: --commands: unknown {unknown} (known: {', '.join(COMMANDS)})")
    help_text = subprocess.run([a.bin, "--help"], capture_output=True, text=True).stdout
    if "vision" not in help_text:
        skipped = [n for n in names if n.startswith("vision")]
        names = [n for n in names if not n.startswith("vision")]
        if skipped:
            print(f"fuzz_cli: {a.bin} is built without render/: not fuzzed: {', '.join(skipped)}")
    only = {int(x) for x in a.only.split(",") if x.strip()}
    jsonl_path = a.jsonl or (str(Path(a.report).with_suffix(".jsonl")) if a.report else None)

    def stop(signum, _frame):
        # Kill the running cases; the cases that ended are reported as usual (marked stopped early).
        STOP.set()
        with RUNNING_LOCK:
            for proc in list(RUNNING):
                proc.kill()
        print(f"\nfuzz_cli: {signal.Signals(signum).name}: stopping, reporting the cases that ended", file=sys.stderr,
              flush=True)

    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, stop)
    t0 = time.monotonic()
    work = Path(tempfile.mkdtemp(prefix="netcatch-fuzz-"))
    results = []
    cases = []
    try:
        if a.cases_file:
            # Fixed cases (a regression list): as recorded, no draws, no baselines needed (but the
            # replay folder, which envelope_replay cases copy).
            listed = json.loads(Path(a.cases_file).read_text())["cases"]
            listed = [c for c in listed if c["command"] in names and (not only or c["index"] in only)]
            if any(COMMANDS[c["command"]].get("folder") for c in listed):
                replay_base(a.bin, work)
            cases = [(c["index"], c["command"], (c["kind"], c["how"], c["payload"])) for c in listed]
            if len({i for i, _, _ in cases}) != len(cases):
                raise SystemExit(f"fuzz_cli: {a.cases_file}: two cases with the same index")
        else:
            keys = {n: resolved_keys(a.bin, n, COMMANDS[n], work) for n in names}
            # Case i is the (i // len(names))-th draw of its command's own stream (seeded by the seed
            # and the command's name): the same for a given seed, command list and i, whatever
            # --cases or --only say (draws do not depend on results), and a command's cases stay
            # the same, in the same order, when the list changes (only the indices move).
            rngs = {n: random.Random(f"{a.seed}/{n}") for n in names}
            for i in range(max([a.cases - 1, *only]) + 1):
                n = names[i % len(names)]
                c = (mutate_replay if COMMANDS[n].get("folder") else mutate)(rngs[n], keys[n], COMMANDS[n])
                if (not only and i < a.cases) or i in only:
                    cases.append((i, n, c))
        jsonl = open(jsonl_path, "w") if jsonl_path else None
        if jsonl:
            # First line: the run; then one line per case as it ends (--summarize reads it back).
            jsonl.write(json.dumps({"seed": a.seed, "planned": len(cases), "jobs": a.jobs,
                                    "case_timeout": a.case_timeout, "commands": names, "cases_file": a.cases_file,
                                    "bin": a.bin, "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())})
                        + "\n")
            jsonl.flush()
        lock = threading.Lock()
        last_line = [time.monotonic()]
        failed = [0]

        def one(item):
            i, n, c = item
            res = run_case(a.bin, n, COMMANDS[n], c, work, i, a.case_timeout)
            if res is None:
                return
            res["t_end"] = time.monotonic() - t0
            with lock:
                results.append(res)
                failed[0] += res["verdict"] != "ok"
                if jsonl:
                    jsonl.write(json.dumps(res, default=str) + "\n")
                    jsonl.flush()
                k, now = len(results), time.monotonic()
                if sys.stderr.isatty() and k % 10 == 0:
                    print(f"\r  fuzz {k}/{len(cases)}, {failed[0]} failed", end="", file=sys.stderr, flush=True)
                elif not sys.stderr.isatty() and a.progress_every > 0 and now - last_line[0] >= a.progress_every:
                    last_line[0] = now
                    el = now - t0
                    ct = os.times()
                    print(f"  fuzz {k}/{len(cases)} cases ended, {failed[0]} failed, {el:.0f} s wall, "
                          f"{ct.children_user + ct.children_system:.0f} s CPU, about "
                          f"{el / k * (len(cases) - k):.0f} s to go", file=sys.stderr, flush=True)

        # Threads only wait on the child processes: --jobs netcatch processes run at once.
        with ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
            list(ex.map(one, cases))
        if jsonl:
            jsonl.close()
    finally:
        shutil.rmtree(work, ignore_errors=True)
    if sys.stderr.isatty():
        print(file=sys.stderr)
    wall = time.monotonic() - t0
    results.sort(key=lambda r: r["index"])
    ct = os.times()
    cpu = (ct.children_user, ct.children_system)
    counts, totals, failures = print_report(results, a.seed, a.jobs, a.case_timeout, wall, names, a.cases_file, a.bin,
                                            planned=len(cases), cpu=cpu)
    if jsonl_path:
        print(f"  each case's result: {jsonl_path} (python3 {os.path.relpath(__file__)} --summarize {jsonl_path})")
    if a.report:
        Path(a.report).write_text(json.dumps({"seed": a.seed, "cases": a.cases, "ended": len(results),
                                              "planned": len(cases), "stopped_early": STOP.is_set(),
                                              "wall_seconds": wall, "cpu_user_seconds": cpu[0],
                                              "cpu_sys_seconds": cpu[1], "counts": counts, "totals": totals,
                                              "failures": failures}, indent=1, default=str))
    if STOP.is_set():
        return 1 if failures else 3  # an incomplete run is not a pass
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
