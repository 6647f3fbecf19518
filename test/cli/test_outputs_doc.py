"""OUTPUTS.md against the files the CLI writes (issue 14, "zero undocumented coded columns"; label `regression`).

Run by ctest (test/cli/CMakeLists.txt):
    cli.outputs_doc   runs net, net calibrate (30 shots), shoot, run (decision states on, long enough to fire),
                      batch, shoot map, envelope build, envelope validate and vision eval (when built) at small
                      sizes, then parses OUTPUTS.md
                      (one `### `netcatch CMD`...: `FILE`` section per file, a table whose first cell names
                      the columns) and the written files (CSV headers, JSON top-level keys and the keys of
                      the rows of JSON lists of objects, npz array names) and fails when
                      - a written file has no section (config.resolved.yaml, calibrated.yaml, seed.txt and
                        pictures aside),
                      - a written column or key is not in its file's table,
                      - a documented name is written by none of the section's commands (stale docs), unless
                        its meaning starts with "only with".
                      The parser is checked on a planted table too (test_outputs_doc_parser_*).

By hand: NETCATCH_BIN=build/apps/netcatch python3 -m pytest test/cli/test_outputs_doc.py -q
"""

import csv
import itertools
import json
import re
import zipfile

import pytest

from cli_common import REPO, nc

DOC = REPO / "OUTPUTS.md"
NOT_DOCUMENTED_HERE = {"config.resolved.yaml", "seed.txt", "calibrated.yaml"}  # configs: every key of a run

# The commands the test runs: (section command, argv after `netcatch`, output folder name). Small sizes;
# the run is long enough for pursuit_default to fire (summary.json shots[] rows).
COMMANDS = [
    ("net", ["net", "--quiet", "--set", "duration=0.3"], "net"),
    ("net calibrate", ["net", "calibrate", "MEASURED", "--quiet"], "calibrate"),
    ("shoot", ["shoot", "--quiet", "--no-plots"], "shoot"),
    ("run", ["run", "--quiet", "--no-plots", "--set", "duration=20", "--set", "output.decision_states=true"], "run"),
    ("batch", ["batch", "--quiet", "--trials", "2", "--jobs", "1", "--set", "duration=2"], "batch"),
    ("shoot map", ["shoot", "map", "--quiet", "--no-plots", "--range", "4:4:1", "--offset", "0:0.3:2",
                   "--perturb", "1"], "map"),
    ("envelope validate", ["envelope", "validate", "--quiet", "--set", "validation.draws=6"], "validate"),
    # A single file: --out FILE (its section names it TABLE.json).
    # (one node of the default grid, 0.2 s of CPU: the same file layout as the 135-node table)
    ("envelope build", ["envelope", "build", "--quiet", "--set", "table.shooter_vx=[0]", "--set", "table.shooter_vy=[0]",
                        "--set", "table.shooter_vz=[0]", "--set", "table.wind_x=[0]"], "build/TABLE.json"),
    ("vision eval", ["vision", "eval", "--quiet", "--set", "scenes.sequences=1", "--set", "scenes.frames=2",
                     "--set", "eval.example_frames=0"], "vision"),
]


def expand(token):
    """`c{0,1}_{x,y}` -> c0_x, c0_y, c1_x, c1_y (braces hold comma-separated words)."""
    parts = re.split(r"(\{[^}]*\})", token)
    choices = [p[1:-1].split(",") if p.startswith("{") else [p] for p in parts]
    return ["".join(c) for c in itertools.product(*choices)]


def parse_doc(text):
    """{(command, file): {name: conditional}} for every `### ...: `FILE`` section of OUTPUTS.md.

    A section heading names its commands as `netcatch CMD` in backticks, then `: `FILE``. Every table
    row's first cell lists names in backticks (each expanded by expand()); a row whose last cell starts
    with "only with" is conditional (not required to be written)."""
    sections, current = {}, None
    for line in text.splitlines():
        h = re.match(r"^###\s+(.*):\s+`([^`]+)`\s*$", line)
        if h:
            cmds = re.findall(r"`netcatch ([^`]+)`", h.group(1))
            if not cmds:
                raise ValueError(f"OUTPUTS.md: heading names no `netcatch CMD`: {line}")
            current = {}
            for c in cmds:
                if (c, h.group(2)) in sections:
                    raise ValueError(f"OUTPUTS.md: {c}: {h.group(2)} documented twice")
                sections[(c, h.group(2))] = current
            continue
        if line.startswith("#"):
            current = None
            continue
        if current is None or not line.startswith("|"):
            continue
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
        if not cells or set(cells[0]) <= set("-: ") or cells[0] in ("column", "key"):
            continue
        names = re.findall(r"`([^`]+)`", cells[0])
        if not names:
            raise ValueError(f"OUTPUTS.md: a row names nothing in backticks: {line}")
        conditional = cells[-1].lower().startswith("only with")
        for n in names:
            for e in expand(n):
                current[e] = conditional
    return sections


def json_names(obj):
    """Top-level keys, and key[].sub for the keys of a list of objects (an empty list: the key itself)."""
    names = set()
    for k, v in obj.items():
        if isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for x in v:
                names.update(f"{k}[].{s}" for s in x)
        else:
            names.add(k)
    return names


def written_names(path):
    """The column / key / array names a file holds, or None for a file this test does not read."""
    if path.suffix == ".csv":
        with open(path, newline="") as f:
            return set(next(csv.reader(f)))
    if path.suffix == ".json":
        return json_names(json.loads(path.read_text()))
    if path.suffix == ".npz":
        with zipfile.ZipFile(path) as z:
            return {n[:-4] if n.endswith(".npy") else n for n in z.namelist()}
    return None


def check(sections, outputs):
    """The list of problems: outputs is {command: folder}."""
    problems, seen = [], {}
    for cmd, folder in outputs.items():
        for p in sorted(folder.iterdir()):
            if p.is_dir() or p.name in NOT_DOCUMENTED_HERE or p.suffix == ".png":
                continue
            names = written_names(p)
            if names is None:
                problems.append(f"{cmd}: {p.name}: a written file this test cannot read (document and read it)")
                continue
            doc = sections.get((cmd, p.name))
            if doc is None:
                problems.append(f"{cmd}: {p.name} is written but has no `### `netcatch {cmd}`: `{p.name}`` section")
                continue
            if cmd == "run" and p.name == "log.npz":
                # table.column for every column of the run's CSV tables.
                for n in sorted(names):
                    table, _, column = n.partition(".")
                    if column not in sections.get((cmd, table + ".csv"), {}):
                        problems.append(f"{cmd}: log.npz array {n}: `{column}` not in `{table}.csv`'s table")
                continue
            seen.setdefault((cmd, p.name), set()).update(names)
            for n in sorted(names - set(doc)):
                problems.append(f"{cmd}: {p.name}: `{n}` is written but not documented")
    for (cmd, name), doc in sections.items():
        if cmd not in outputs or not doc:
            continue
        written = set().union(*(seen.get(key, set()) for key, d in sections.items() if d is doc))
        for n in sorted(k for k, cond in doc.items() if not cond and k not in written):
            problems.append(f"{cmd}: {name}: `{n}` is documented but written by none of its commands")
    return problems


def test_outputs_doc_parser_planted(tmp_path):
    # A planted document and folder: each kind of problem is reported, and a correct pair passes.
    doc = parse_doc("### `netcatch a`, `netcatch b`: `x.csv`\n\n| column | unit | meaning |\n|---|---|---|\n"
                    "| `t`, `c{0,1}_{x,y}` | s, m | ... |\n| `late` | - | only with --late: ... |\n"
                    "### `netcatch a`: `s.json`\n| key | unit | meaning |\n|---|---|---|\n| `k`, `rows[].v` | - | ... |\n")
    assert doc[("a", "x.csv")] == {"t": False, "c0_x": False, "c0_y": False, "c1_x": False, "c1_y": False,
                                   "late": True}
    assert doc[("b", "x.csv")] is doc[("a", "x.csv")]
    d = tmp_path / "a"
    d.mkdir()
    (d / "x.csv").write_text("t,c0_x,c0_y,c1_x,c1_y\n0,1,2,3,4\n")
    (d / "s.json").write_text(json.dumps({"k": 1, "rows": [{"v": 1}]}))
    assert check(doc, {"a": d}) == []
    (d / "x.csv").write_text("t,c0_x,c0_y,c1_x,c1_y,extra\n")
    assert any("`extra` is written but not documented" in p for p in check(doc, {"a": d}))
    (d / "x.csv").write_text("t,c0_x,c0_y,c1_x\n")
    assert any("`c1_y` is documented but written by none" in p for p in check(doc, {"a": d}))
    (d / "x.csv").write_text("t,c0_x,c0_y,c1_x,c1_y\n")
    (d / "s.json").write_text(json.dumps({"k": 1, "rows": [{"v": 1, "w": 2}]}))
    assert any("`rows[].w` is written" in p for p in check(doc, {"a": d}))
    (d / "s.json").write_text(json.dumps({"k": 1, "rows": [{"v": 1}]}))
    (d / "new.csv").write_text("t\n")
    assert any("new.csv is written but has no" in p for p in check(doc, {"a": d}))


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    base = tmp_path_factory.mktemp("outputs_doc")
    vision_built = nc("vision", "eval", "--help", timeout=60).returncode == 0
    out = {}
    for cmd, argv, name in COMMANDS:
        if cmd.startswith("vision") and not vision_built:
            continue
        if "MEASURED" in argv:
            # The shipped example measurement with a small shot budget (the fit stops early: same keys).
            meas = base / "measured.yaml"
            meas.write_text((REPO / "data/calibration/measured_example.yaml").read_text()
                            .replace("max_shots: 400", "max_shots: 30"))
            argv = [str(meas) if a == "MEASURED" else a for a in argv]
        if name.endswith(".json"):
            (base / name).parent.mkdir()
        r = nc(*argv, "--out", base / name)
        # calibrate exits 3 when its shot budget ends the fit (outputs written, converged false).
        ok = (0, 3) if cmd == "net calibrate" else (0,)
        assert r.returncode in ok, f"netcatch {' '.join(argv)}: exit {r.returncode}\n{r.stderr}"
        out[cmd] = (base / name).parent if name.endswith(".json") else base / name
    return out


def test_outputs_doc_every_written_column(outputs):
    sections = parse_doc(DOC.read_text())
    problems = check(sections, outputs)
    assert not problems, "OUTPUTS.md and the written files disagree:\n  " + "\n  ".join(problems)
    # The run fired: the shots[] rows of summary.json were checked, not an empty list.
    assert json.loads((outputs["run"] / "summary.json").read_text())["shots"], "the run fired no shot"
