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


def outcomes(rows: list[dict], method: str, condition: str) -> dict[tuple[str, int], bool]:
    """``{(object, trial): success}`` of one (method, condition) cell of :func:`store_rows`
    (an empty cell is an error: a misspelt name would pass silently)."""
    out = {(r["object"], r["trial"]): bool(r["success"]) for r in rows
           if r["method"] == method and r["condition"] == condition}
    assert out, (method, condition)
    return out


def rate_cell(o: dict[tuple[str, int], bool]) -> str:
    """"rate% [CI]" as the results READMEs print a cell (the rate over objects and its 95 %
    interval, ``mantra.eval.stats.summarise_rates``)."""
    from mantra.eval.stats import summarise_rates

    per: dict[str, list[bool]] = {}
    for (obj, _), v in o.items():
        per.setdefault(obj, []).append(v)
    s = summarise_rates(per)
    return f"{100 * s.mean:.1f}% [{100 * s.ci[0]:.1f}, {100 * s.ci[1]:.1f}]"


def object_ci(rows: list[dict]) -> str:
    """"[lo, hi]": the 95 % interval over objects of the success of ``rows``."""
    cell = rate_cell({(r["object"], i): bool(r["success"]) for i, r in enumerate(rows)})
    return cell[cell.index("["):]


def sign_p(won: int, lost: int) -> float:
    """Two-sided sign test of ``won`` against ``lost`` paired trials (1 with no pairs)."""
    from scipy.stats import binomtest

    return binomtest(won, won + lost).pvalue if won + lost else 1.0


def held(r: dict, slip: bool) -> bool:
    """A store row lifted and held, and with ``slip`` at most 1 cm of slip (issue 25)."""
    return bool(r["success"]) and (not slip or r["metrics"]["slip"] <= 0.01)


def paired_cell(new: dict, old: dict, keys, slip: bool) -> str:
    """"won / lost (p = ...)" of the rows ``new`` against ``old`` (both keyed alike) over
    ``keys``, counting :func:`held`, as the results tables print a paired comparison."""
    w = sum(held(new[k], slip) and not held(old[k], slip) for k in keys)
    lo = sum(held(old[k], slip) and not held(new[k], slip) for k in keys)
    return f"{w} / {lo} (p = {sign_p(w, lo):.2g})"
