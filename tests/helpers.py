"""Helpers for tests that need a fresh interpreter (plugin discovery, CLI)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run_python(code: str, extra_path: list[str] | None = None, env: dict | None = None,
               timeout: float = 120) -> subprocess.CompletedProcess:
    e = dict(os.environ)
    if extra_path:
        e["PYTHONPATH"] = os.pathsep.join(extra_path + [e.get("PYTHONPATH", "")])
    e.update(env or {})
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=e, timeout=timeout)


def run_cli(*args: str, extra_path: list[str] | None = None, env: dict | None = None,
            timeout: float = 300) -> subprocess.CompletedProcess:
    code = "import sys; from mantra.cli.main import main; sys.argv[0]='mantra'; main()"
    e = dict(os.environ)
    if extra_path:
        e["PYTHONPATH"] = os.pathsep.join(extra_path + [e.get("PYTHONPATH", "")])
    e.update(env or {})
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True,
                          text=True, env=e, timeout=timeout)


def make_fake_distribution(root: Path, dist: str, version: str, entry_points: dict[str, str],
                           modules: dict[str, str], requires: list[str] | None = None) -> None:
    """Write an installed-looking distribution (dist-info + modules) under ``root``."""
    root.mkdir(parents=True, exist_ok=True)
    for mod, src in modules.items():
        (root / f"{mod}.py").write_text(src)
    di = root / f"{dist.replace('-', '_')}-{version}.dist-info"
    di.mkdir()
    meta = f"Metadata-Version: 2.1\nName: {dist}\nVersion: {version}\n"
    for r in requires or []:
        meta += f"Requires-Dist: {r}\n"
    (di / "METADATA").write_text(meta)
    eps = "[mantra.plugins]\n" + "".join(f"{k} = {v}\n" for k, v in entry_points.items())
    (di / "entry_points.txt").write_text(eps)


def load_script(name: str):
    """Import ``scripts/<name>.py`` as a module (scripts are not a package)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


#: a small Alg. 8 queue and the experts of the online-synthesis tests
ONLINE_CFG = {"n_query_samples": 60, "samples_per_link": 6, "queue_size": 20}
ONLINE_EXPERTS = ["contact_query", "hand_configuration",
                  {"name": "collision", "params": {"table_height": 0.0}}]


def store_rows(path: Path) -> list[dict]:
    """The successfully run trials of a committed result store, read without writing to
    it (``immutable``): method, condition, object, trial, success, metrics (parsed),
    code (the commit) and dirty."""
    import json
    import sqlite3

    con = sqlite3.connect(f"file:{path}?mode=ro&immutable=1", uri=True)
    try:
        out = [dict(zip(("method", "condition", "object", "trial", "success", "metrics",
                         "code", "dirty"), r, strict=True))
               for r in con.execute("select method, condition, object, trial, success, "
                                    "metrics, code_commit, code_dirty from trials "
                                    "where status = 'ok'")]
    finally:
        con.close()
    for r in out:
        r["metrics"] = json.loads(r["metrics"])
    return out


def agrees(value: float, printed: str) -> bool:
    """Whether ``value`` rounds to the figure ``printed`` ("0.010", "6e-13", "+25.0", "34"):
    within half a unit of its last printed digit."""
    s = printed.strip().lstrip("+")
    mantissa, _, exp = s.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return abs(value - float(s)) <= 0.5 * 10.0 ** (int(exp or 0) - decimals) * (1 + 1e-9)


def markdown_table(text: str, header: str) -> list[list[str]]:
    """The body rows of the first Markdown table whose header line starts with ``header``,
    each a list of its stripped cells (the ``**`` of bold figures removed)."""
    lines = text.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith(header))
    rows = []
    for ln in lines[start + 2:]:
        if not ln.startswith("|"):
            break
        rows.append([c.strip().replace("**", "") for c in ln.strip().strip("|").split("|")])
    return rows
