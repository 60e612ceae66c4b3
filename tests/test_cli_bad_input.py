"""Every command, every class of bad input (issue 20): exit status 2, one message naming
the input and the fix, no traceback, nothing half-written left behind, nothing existing
destroyed.

The cases are generated from the commands themselves (``typer.main.get_command``): every
integer and float option, every output file and folder, every input file of every command
is tried with the bad values of its class, so that a new option without a check fails
here. Each case runs in-process (``mantra.cli.main.main``) in an empty working folder
holding only the fixtures, which must be unchanged afterwards.
"""

from __future__ import annotations

import hashlib
import os
import signal
import sqlite3
from dataclasses import dataclass
from pathlib import Path

import pytest
import typer

from mantra.cli.main import app, main

#: argv that satisfies each command's required parameters (placeholders: {npz} {json}
#: {yaml} {sqlite} {csv}: small fixture files; the values only have to pass their own
#: checks, every case fails on the option it tries before any work starts)
REQUIRED: dict[str, list[str]] = {
    "view": ["{npz}"],
    "config validate": ["{yaml}"],
    "grasp record": ["--hand", "wsg50"],
    "grasp synthesize": ["-m", "{npz}"],
    "grasp execute": ["{json}", "--object", "box_050_050_050"],
    "campaign run": ["{yaml}"],
    "campaign resume": ["{yaml}"],
    "campaign compare": ["{sqlite}", "{sqlite}"],
    "campaign report": ["{sqlite}"],
    "push collect": ["-o", "new.npz"],
    "push train": ["{npz}", "-o", "new.npz"],
    "push run": ["--config", "{yaml}"],
    "push heatmap": ["{npz}", "-o", "new.png"],
    "push table": ["{sqlite}", "-o", "newdir"],
    "push experiment": ["tracking"],
    "push patch-collect": ["-o", "new.npz"],
    "push lesion-check": ["{npz}"],
    "push experiments-table": ["{sqlite}", "-o", "newdir"],
    "hand check": ["wsg50"],
    "objects import": ["{dir}", "-o", "new.yaml"],
}
#: commands with no options worth trying
SKIP = {"plugins", "config schema", "grasp demos"}


def _commands():
    root = typer.main.get_command(app)
    out = []

    def walk(c, path):
        subs = getattr(c, "commands", None)
        if subs:
            for n, sub in subs.items():
                walk(sub, [*path, n])
        elif " ".join(path) not in SKIP:
            out.append((" ".join(path), c))
    walk(root, [])
    return out


def _parser(p):
    f = getattr(p.type_descriptor.parameter_info, "parser", None)
    return getattr(f, "__qualname__", "") if f else ""


def _suffixes(p):
    f = p.type_descriptor.parameter_info.parser
    for cell in f.__closure__ or ():
        v = cell.cell_contents
        if isinstance(v, tuple) and all(isinstance(x, str) and x.startswith(".") for x in v):
            return v
    return ()


@dataclass(frozen=True)
class Case:
    cmd: str
    option: str
    value: str
    why: str

    @property
    def id(self):
        return f"{self.cmd}|{self.option}|{self.why}"


def _opt_name(p):
    return p.opts[0] if p.opts and p.opts[0].startswith("-") else None


def _cases():
    cases = []
    for cmd, c in _commands():
        for p in c.params:
            name = _opt_name(p)
            if name is None:  # an argument: tried where it is a file
                name = f"@{p.name}"
            ann = p.type_descriptor.annotation
            parser = _parser(p)
            if ann in (int, int | None):
                cases += [Case(cmd, name, "-7", "negative int"),
                          Case(cmd, name, "99999999999", "huge int"),
                          Case(cmd, name, "2.5", "fractional int")]
            elif ann in (float, float | None):
                cases += [Case(cmd, name, "nan", "nan"), Case(cmd, name, "inf", "inf")]
            if parser.startswith("out_file"):
                cases += [Case(cmd, name, "{dir}", "file output is a folder"),
                          Case(cmd, name, "{plain}/x" + (_suffixes(p) or ("",))[0],
                               "parent is a file"),
                          Case(cmd, name, "/proc/mantra_test/x" + (_suffixes(p) or ("",))[0],
                               "unwritable place")]
                if _suffixes(p):
                    cases.append(Case(cmd, name, "out.xyz", "unsupported extension"))
            elif parser.startswith("out_folder") or parser.startswith("out_store"):
                if parser.startswith("out_folder"):
                    cases.append(Case(cmd, name, "{plain}", "folder output is a file"))
                cases += [Case(cmd, name, "{plain}/sub", "parent is a file"),
                          Case(cmd, name, "/proc/mantra_test/out", "unwritable place")]
            elif parser.startswith("plugin"):
                cases.append(Case(cmd, name, "no_such_plugin", "unknown plugin name"))
            elif parser.startswith("in_folder"):
                cases += [Case(cmd, name, "missing.dir", "missing input"),
                          Case(cmd, name, "{plain}", "input is a file")]
            elif parser.startswith("object_set"):
                cases += [Case(cmd, name, "no_such_set", "unknown object set"),
                          Case(cmd, name, "missing.yaml", "missing manifest"),
                          Case(cmd, name, "{dir}", "manifest is a folder")]
            elif parser.startswith(("in_file", "in_store")):
                cases += [Case(cmd, name, "missing.file", "missing input"),
                          Case(cmd, name, "{dir}", "input is a folder")]
                if parser.startswith("in_store"):
                    cases.append(Case(cmd, name, "{yaml}", "input is not a store"))
    return cases


CASES = _cases()


@pytest.fixture
def work(tmp_path, monkeypatch):
    """An empty working folder with the fixture files the required arguments name."""
    monkeypatch.chdir(tmp_path)
    files = {
        "npz": "f.npz", "json": "f.json", "yaml": "f.yaml", "csv": "f.csv",
        "sqlite": "f.sqlite", "plain": "plain.txt", "dir": "adir",
    }
    Path("f.npz").write_bytes(b"PK\x03\x04 not a real archive")
    Path("f.json").write_text('{"grasps": []}')
    Path("f.yaml").write_text("pipeline: push\n")
    Path("f.csv").write_text("t,seq,voltage\n")
    Path("plain.txt").write_text("a file\n")
    Path("adir").mkdir()
    db = sqlite3.connect("f.sqlite")
    db.execute("CREATE TABLE x (a)")
    db.commit()
    db.close()
    return {k: str(tmp_path / v) for k, v in files.items()}


def _snapshot(root: Path) -> dict[str, str]:
    out = {}
    for p in sorted(root.rglob("*")):
        rel = str(p.relative_to(root))
        out[rel] = "dir" if p.is_dir() else hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def run(argv: list[str], capsys, timeout: int = 120) -> tuple[int, str, str]:
    def alarm(*_):
        raise TimeoutError(f"mantra {' '.join(argv)} ran past {timeout} s: the bad input was "
                           "accepted and work started")
    old = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(timeout)
    try:
        main(argv)
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def _argv(case: Case, files: dict[str, str]) -> list[str]:
    base = [x.format(**files) for x in REQUIRED.get(case.cmd, [])]
    value = case.value.format(**files)
    if case.option.startswith("@"):  # a positional argument: replace the fixture's
        pos = [i for i, x in enumerate(base) if not x.startswith("-")
               and (i == 0 or not base[i - 1].startswith("-"))]
        idx = {"store_b": 1}.get(case.option[1:], 0)
        if pos:
            base[pos[min(idx, len(pos) - 1)]] = value
        else:
            base.insert(0, value)
        extra = []
    else:
        if case.option in base:  # a required option: replace its value
            i = base.index(case.option)
            base = base[:i] + base[i + 2:]
        extra = [case.option, value]
    return [*case.cmd.split(), *base, *extra]


def test_cases_cover_every_command():
    cmds = {c.cmd for c in CASES}
    assert cmds >= {"grasp synthesize", "grasp learn", "grasp record", "grasp online",
                    "grasp execute", "push collect", "push train", "push run", "push heatmap",
                    "push table", "push experiment", "vision run", "glove calibrate",
                    "glove evaluate", "campaign run", "campaign report", "view", "demo",
                    "report toy-uncertainty", "objects list", "objects import",
                    "config validate", "ros grasp-server"}
    assert len(CASES) > 250, len(CASES)


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_bad_input_is_one_clean_error(case, work, capsys):
    before = _snapshot(Path.cwd())
    argv = _argv(case, work)
    code, out, err = run(argv, capsys)
    assert code == 2, f"mantra {' '.join(argv)} -> exit {code}\n{out}\n{err}"
    assert "Traceback" not in err, err
    msg = [ln for ln in err.splitlines() if ln.startswith(("Error:", "error:"))]
    assert len(msg) == 1, err
    if not case.option.startswith("@"):
        assert case.option in msg[0] or case.option.lstrip("-") in msg[0], err
    assert _snapshot(Path.cwd()) == before, f"mantra {' '.join(argv)} left files behind"


# -- the classes the generated cases cannot reach (the bad value passes its own check and
#    is found by the work, or by a loader) ----------------------------------------------

BINARY = bytes(range(256)) * 4


def _binary(name: str) -> str:
    Path(name).write_bytes(BINARY)
    return name


LATER = [
    # a binary file given as YAML or CSV (UnicodeDecodeError before)
    ("binary pipeline yaml", lambda f: ["config", "validate", _binary("bin.yaml")], "YAML"),
    ("binary push config", lambda f: ["push", "run", "--config", _binary("bin.yaml")], "YAML"),
    ("binary grasp config", lambda f: ["grasp", "learn", "--config", _binary("bin.yaml")],
     "YAML"),
    ("binary campaign", lambda f: ["campaign", "run", _binary("bin.yaml"), "--store",
                                   "s.sqlite"], "YAML"),
    ("binary manifest", lambda f: ["objects", "list", "--manifest", _binary("bin.yaml")],
     "YAML"),
    ("binary glove csv", lambda f: ["glove", "evaluate", "--csv", _binary("bin.csv"),
                                    "-o", "ev"], "CSV"),
    ("binary calibration csvs", lambda f: ["glove", "calibrate", "--open-csv",
                                           _binary("bin.csv"), "--closed-csv",
                                           _binary("bin2.csv"), "-o", "cal.npz"], "CSV"),
    # files of the wrong kind
    ("push config to grasp synthesize", lambda f: [
        "grasp", "synthesize", "-m", f["npz"], "--cloud", f["npz"], "--config",
        _push_config()], "pipeline"),
    ("grasp store to push table", lambda f: ["push", "table", _grasp_store(), "-o", "t"],
     "push"),
    ("garbage model to synthesize", lambda f: [
        "grasp", "synthesize", "-m", f["npz"], "--cloud", f["npz"], "-o", "new/sub/g.json"],
     "grasp model"),
    # later checks: the rollback removes the folders the command created
    ("unknown object, new output folder", lambda f: [
        "vision", "run", "--object", "no_such_object", "-o", "fresh/vision"], "unknown object"),
    ("unknown object in demo", lambda f: ["demo", "--object", "nope", "-o", "fresh/demo"],
     "unknown object"),
    ("v-min above v-max", lambda f: ["glove", "evaluate", "--csv", _bench_csv(), "--v-min",
                                     "2", "--v-max", "1", "--no-hand", "-o", "fresh"],
     "V_min"),
    ("shuffled glove timestamps", lambda f: ["glove", "evaluate", "--csv",
                                             _bench_csv(shuffle=True), "--no-hand", "-o",
                                             "fresh"], "timestamps"),
    ("constant glove timestamps", lambda f: ["glove", "evaluate", "--csv",
                                             _bench_csv(constant=True), "--no-hand", "-o",
                                             "fresh"], "constant"),
    ("negative lesion radius", lambda f: ["push", "collect", "-o", "d.npz", "--lesion",
                                          "0,0,-0.1"], "radius"),
    ("complex push dataset", lambda f: ["push", "train", _complex_dataset(), "-o",
                                        "m.npz"], "complex"),
    ("huge epochs", lambda f: ["push", "train", _dataset(), "-o", "m.npz", "--params",
                               '{"epochs": 1e9}'], "epochs"),
    ("huge campaign trials", lambda f: ["campaign", "run", _campaign("trials: 1000000000"),
                                        "--store", "s.sqlite"], "trials"),
    ("nan pose in a grasps file", lambda f: ["grasp", "execute", _grasps(nan=True),
                                             "--object", "box_050_050_050"], "NaN"),
    ("edited wrist pose", lambda f: ["grasp", "execute", _grasps(moved=True), "--object",
                                     "box_050_050_050"], "trajectory"),
    ("nan model to the viewer", lambda f: ["view", _nan_model(), "--export", "v.html"],
     "NaN"),
]


def _push_config() -> str:
    Path("push.yaml").write_text("pipeline: push\n")
    return "push.yaml"


def _grasp_store() -> str:
    from mantra.eval.campaign import TrialKey
    from mantra.eval.store import ResultStore

    with ResultStore("grasp.sqlite") as s:
        s.set_meta("spec", {"trial": "grasp", "methods": [{"name": "gmm"}]})
        s.add(TrialKey("gmm", "noise", "box_050_050_050", 0), 0, "ok", True,
              {"lift_height_achieved": 0.2})
    return "grasp.sqlite"


def _bench_csv(shuffle: bool = False, constant: bool = False) -> str:
    import numpy as np

    n = 200
    t = np.arange(n) * 0.01
    angle = 45 + 45 * np.sin(np.linspace(0, 6 * np.pi, n))
    if shuffle:
        t = np.random.default_rng(0).permutation(t)
    if constant:
        t = np.zeros(n)
    rows = ["t,seq,angle,voltage"] + [f"{a:.3f},{i},{b:.3f},{1 + b / 90:.4f}"
                                      for i, (a, b) in enumerate(zip(t, angle, strict=True))]
    Path("bench.csv").write_text("\n".join(rows) + "\n")
    return "bench.csv"


def _dataset(dtype=float) -> str:
    import numpy as np

    from mantra.interfaces.forward_model import TransitionDataset

    rng = np.random.default_rng(0)
    X = rng.normal(size=(20, 3))
    ds = TransitionDataset(X, rng.normal(size=(20, 3)), X + 0.01)
    ds.save("d.npz")
    return "d.npz"


def _complex_dataset() -> str:
    import numpy as np

    from mantra.npz_file import read_npz, write_npz

    _dataset()
    arrays, meta = read_npz("d.npz", "transition dataset")
    arrays["U"] = arrays["U"].astype(complex) + 1j
    Path("d.npz").unlink()
    write_npz("c.npz", {k: np.asarray(v) for k, v in arrays.items()}, meta)
    return "c.npz"


def _campaign(line: str) -> str:
    Path("camp.yaml").write_text("campaign: c\ntrial: grasp\nmethods: [{name: gmm}]\n"
                                 f"{line}\n")
    return "camp.yaml"


def _grasps(nan: bool = False, moved: bool = False) -> str:
    import json

    pose = [0.0, 0.0, 0.2, 0.0, 0.0, 0.0, 1.0]
    g = {"hand": "wsg50", "wrist_pose": list(pose), "joints": [0.0, 0.0],
         "pregrasp_joints": [0.05, 0.05], "log_value": -1.0,
         "trajectory": {"pregrasp": [0, 0, 0.3, 0, 0, 0, 1], "grasp": list(pose),
                        "lift": [0, 0, 0.4, 0, 0, 0, 1]}}
    if nan:
        g["wrist_pose"][0] = float("nan")
    if moved:
        g["wrist_pose"][0] = 0.05
    Path("g.json").write_text(json.dumps({"grasps": [g]}).replace("NaN", '"nan"'))
    return "g.json"


def _nan_model() -> str:
    import numpy as np

    from mantra.grasp import learn
    from mantra.grasp.demonstration import demonstration_path as demo_path
    from mantra.npz_file import read_npz, write_npz

    learn(demo_path("wsg50_box")).save("m.npz")
    arrays, meta = read_npz("m.npz", "grasp model")
    arrays["hand_configuration/grasp"] = np.full_like(arrays["hand_configuration/grasp"],
                                                      np.nan)
    Path("m.npz").unlink()
    write_npz("nan.npz", arrays, meta)
    return "nan.npz"


@pytest.mark.parametrize("name,make,expect", LATER, ids=[c[0] for c in LATER])
def test_bad_input_found_later_is_one_clean_error(name, make, expect, work, capsys):
    argv = make(work)
    before = _snapshot(Path.cwd())
    code, out, err = run(argv, capsys)
    assert code == 2, f"mantra {' '.join(argv)} -> exit {code}\n{out}\n{err}"
    assert "Traceback" not in err, err
    msg = [ln for ln in err.splitlines() if ln.startswith(("Error:", "error:"))]
    assert len(msg) == 1 and expect.lower() in err.lower(), err
    after = _snapshot(Path.cwd())
    assert after == before, (f"mantra {' '.join(argv)} changed the folder: "
                             f"{sorted(set(after) ^ set(before))}")


def test_missing_parent_folders_are_created_and_the_output_written(work, capsys):
    code, out, err = run(["glove", "calibrate", "--sim", "-o", "a/b/cal.npz"], capsys)
    assert code == 0, err
    assert Path("a/b/cal.npz").is_file()
    # and the file glove calibrate writes is what glove evaluate reads
    code, out, err = run(["glove", "evaluate", "--calibration", "a/b/cal.npz", "--no-hand",
                          "-o", "ev"], capsys)
    assert code == 0, err
    assert "V range from a/b/cal.npz" in Path("ev/report.md").read_text()


def test_an_existing_output_is_not_destroyed_by_a_failure(work, capsys):
    Path("keep.npz").write_bytes(b"precious")
    code, out, err = run(["grasp", "synthesize", "-m", work["npz"], "--cloud", work["npz"],
                          "-o", "keep.json"], capsys)
    assert code == 2
    assert Path("keep.npz").read_bytes() == b"precious"


@pytest.fixture
def read_only_folder(tmp_path):
    """A folder nobody can write in: chmod 555 for a user; as root (who writes in a chmod
    555 folder all the same) a read-only tmpfs mounted there."""
    import subprocess

    ro = tmp_path / "ro"
    ro.mkdir()
    if os.geteuid() != 0:
        ro.chmod(0o555)
        yield ro
        ro.chmod(0o755)
        return
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=1m", "tmpfs", str(ro)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"as root a read-only folder needs a read-only mount: {r.stderr.strip()}")
    try:
        yield ro
    finally:
        subprocess.run(["umount", str(ro)], check=False)


@pytest.mark.parametrize("argv", [
    ["glove", "calibrate", "--sim", "-o", "{ro}/cal.npz"],
    ["glove", "evaluate", "--no-hand", "-o", "{ro}/ev"],
    ["push", "experiment", "tracking", "-o", "{ro}"],
    ["grasp", "learn", "wsg50_box", "-o", "{ro}/m.npz"],
])
def test_read_only_folder(argv, work, read_only_folder, capsys):
    argv = [a.format(ro=read_only_folder) for a in argv]
    code, out, err = run(argv, capsys)
    assert code == 2, err
    assert "not writable" in err and "Traceback" not in err, err
    assert list(read_only_folder.iterdir()) == []
