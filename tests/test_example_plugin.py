"""The third-party path: a separately packaged plugin is discovered and usable."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from helpers import run_cli, run_python

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "mantra-example-plugin"


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    target = tmp_path_factory.mktemp("site")
    r = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "--no-build-isolation",
         "--no-index", "-q", "--target", str(target), str(EXAMPLE)],
        capture_output=True, text=True, timeout=300,
    )
    assert r.returncode == 0, r.stderr
    return str(target)


def test_discovered_and_listed(installed):
    r = run_cli("plugins", "--json", extra_path=[installed])
    assert r.returncode == 0, r.stderr
    rows = json.loads(r.stdout)["components"]
    (row,) = [x for x in rows if x["name"] == "min_height"]
    assert row["kind"] == "expert"
    assert row["distribution"] == "mantra-example-plugin" and row["version"] == "0.2.0"
    # and it is absent without the package
    r = run_cli("plugins", "--json")
    assert "min_height" not in r.stdout


def test_usable_in_a_config_and_from_python(installed):
    code = """
import numpy as np, mantra
from mantra.interfaces.expert import GraspBatch, ExpertContext
doc = {"pipeline": "grasp", "hand": {"name": "h"},
       "experts": [{"name": "min_height", "params": {"min_z": 0.05}}]}
try:
    mantra.load_pipeline(doc)
except mantra.ConfigError as e:
    bad = [p for p in e.problems if p.startswith("experts")]
    assert not bad, bad
ex = mantra.registry.create("expert", "min_height", {"min_z": 0.05})
w = np.array([[0, 0, 0.2, 0, 0, 0, 1], [0, 0, 0.0, 0, 0, 0, 1]], float)
v = ex.log_value(GraspBatch(w, np.zeros((2, 1))), ExpertContext())
print(v.tolist())
"""
    r = run_python(code, [installed])
    assert r.returncode == 0, r.stderr
    hi, lo = json.loads(r.stdout)
    assert hi > -1e-6 and lo < -5
