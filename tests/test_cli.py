import json

from helpers import run_cli


def test_plugins_lists_builtins_with_distribution_and_version():
    r = run_cli("plugins", "--json")
    assert r.returncode == 0, r.stderr
    rows = json.loads(r.stdout)["components"]
    row = next(x for x in rows if x["name"] == "axis_alignment")
    assert row["kind"] == "expert" and row["distribution"] == "mantra" and row["version"]
    r = run_cli("plugins")
    assert "axis_alignment" in r.stdout


def test_unknown_command_exit_2():
    r = run_cli("frobnicate")
    assert r.returncode == 2


def test_unknown_bench_is_a_one_line_error():
    r = run_cli("bench", "no_such_bench", "--json")
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert "unknown benchmark 'no_such_bench'" in r.stderr
