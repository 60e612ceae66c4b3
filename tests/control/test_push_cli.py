"""`mantra push collect|train|run|table` and the `push` campaign trial, on tiny budgets."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from helpers import run_cli
from mantra.interfaces.forward_model import TransitionDataset

TINY_MPPI = {"n_samples": 8, "horizon": 2, "decay_steps": 1}


def _tiny_config(tmp_path, model_file, **task):
    cfg = {"pipeline": "push", "world": {"backend": "pybullet", "push_length": 0.05},
           "model_file": str(model_file), "mppi": TINY_MPPI,
           "task": {"start": [-0.1, 0.0, 0.0], "goal": [0.1, 0.0, 0.0], "max_pushes": 2, **task},
           "output": {"dir": str(tmp_path / "run"), "heat_map_resolution": 3, "viewer": True}}
    path = tmp_path / "push.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


@pytest.mark.sim
@pytest.mark.slow
def test_cli_collect_train_run(tmp_path):
    data, model = tmp_path / "data.npz", tmp_path / "gp.npz"
    r = run_cli("push", "collect", "-n", "12", "--reset-every", "4", "-o", str(data))
    assert r.returncode == 0, r.stderr
    ds = TransitionDataset.load(data)
    assert ds.n == 12 and ds.angle_dims == (2,)
    r = run_cli("push", "train", str(data), "--model", "gp", "--params", '{"max_iter": 5}',
                "-o", str(model))
    assert r.returncode == 0, r.stderr
    cfg = _tiny_config(tmp_path, model)
    r = run_cli("push", "run", "--config", str(cfg), "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    traj = json.loads((tmp_path / "run" / "trajectory.json").read_text())
    assert traj["model"] == "gp" and traj["backend"] == "pybullet"
    assert len(traj["states"]) == len(traj["controls"]) + 1 == out["n_pushes"] + 1
    assert np.isfinite(traj["costs"]).all() and traj["costs"][0] == pytest.approx(1.5 * 0.2**2,
                                                                                rel=0.05)
    assert (tmp_path / "run" / "trajectory.png").stat().st_size > 10_000
    assert "viewer.html" in out["files"]["viewer"]
    # bad input: one line, exit 2
    r = run_cli("push", "run", "--config", str(cfg), "--model-file", str(tmp_path / "none.npz"))
    assert r.returncode == 2 and "does not exist" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.sim
@pytest.mark.slow
def test_push_campaign_trial_and_table(tmp_path):
    from mantra.control.push_collection import collect_pushes
    from mantra.control.push_pipeline import train
    from mantra.control.push_world import PushWorld
    from mantra.eval.campaign import load_campaign, run_campaign
    from mantra.eval.push_campaign import push_table

    world = PushWorld(backend="pybullet", push_length=0.05)
    try:
        ds = collect_pushes(world, 12, reset_every=4, seed=1)
    finally:
        world.close()
    model = train(ds, "gp", {"max_iter": 5}).save(tmp_path / "gp.npz")
    spec = load_campaign({
        "campaign": "tiny_push", "trial": "push",
        "methods": [{"name": "MPPI-GP", "params": {"model_file": str(model)}},
                    # eq. 7.8's softmax with a temperature in place of the PI2 reading of h
                    {"name": "MPPI-GP-lambda", "params": {
                        "model_file": str(model), "mppi": {"h": None, "temperature": 1e-3}}}],
        "conditions": [{"name": "pose1", "params": {"start": [-0.1, 0.0, 0.0],
                                                    "goal": [0.1, 0.0, 0.0]}}],
        "objects": ["box_070_070_070"], "trials": 2, "seed": 5,
        "executor": {"name": "local", "params": {"workers": 1}},
        "settings": {"world": {"push_length": 0.05}, "mppi": TINY_MPPI,
                     "task": {"max_pushes": 2}}})
    s = run_campaign(spec, tmp_path / "store.sqlite", progress=False)
    assert s.ran == 4 and s.failed == 0
    data = push_table(tmp_path / "store.sqlite", tmp_path / "table")
    row, row_lambda = data["rows"]
    assert row_lambda["method"] == "MPPI-GP-lambda" and row_lambda["trials"] == 2
    # the same seeds, other weights: another first push
    from mantra.eval.store import ResultStore

    st = ResultStore(tmp_path / "store.sqlite")
    try:
        by = {(r.method, r.trial): r.metrics for r in st.records()}
    finally:
        st.close()
    assert by[("MPPI-GP", 0)]["controls"][0] != by[("MPPI-GP-lambda", 0)]["controls"][0]
    for r in (row, row_lambda):
        e = r["position_error"]
        assert e["lo"] <= e["mean"] <= e["hi"] and 0 <= e["mean"] <= 0.2 + 1e-9
        assert 0 <= r["orientation_error"]["mean"] <= np.pi
        assert r["reached_pose"]["mean"] <= r["reached_position"]["mean"]
    assert row["model"] == "gp" and row["trials"] == 2
    ci = row["initial_cost"]
    assert ci["lo"] <= ci["mean"] <= ci["hi"] and ci["mean"] == pytest.approx(0.06, rel=0.05)
    assert 1 <= row["n_pushes"]["mean"] <= 2
    assert row["thesis"] == {"initial_cost": 0.764, "final_cost": 0.255, "n_pushes": 12}
    assert data["code"][0]["commit"]
    md = (tmp_path / "table" / "table7_1.md").read_text()
    assert "| MPPI-GP | pose1 | 2 |" in md and "| MPPI-GP-lambda | pose1 | 2 |" in md
    assert "Orientation error (deg)" in md and "10 degrees" in md
    assert (tmp_path / "table" / "fig7_2_pose1.png").is_file()


def test_pose_errors():
    from mantra.eval.push_campaign import pose_errors

    states = [[0.0, 0.0, 3.0], [0.29, 0.0, 3.1], [0.25, 0.0, -3.1]]
    e = pose_errors(states, [0.3, 0.0, 3.1], tol=0.03, tol_angle=0.2)
    assert e["position_error"] == pytest.approx(0.05)
    assert e["orientation_error"] == pytest.approx(2 * np.pi - 6.2)  # wrapped across pi
    assert e["reached_position"] == 1.0 and e["reached_pose"] == 0.0  # came close, left
    e = pose_errors(states[:2], [0.3, 0.0, 3.1], tol=0.03, tol_angle=0.2)
    assert e["reached_pose"] == 1.0
    assert pose_errors(states[:2], [0.3, 0.0, 1.5], 0.03, 0.2)["reached_pose"] == 0.0


def test_push_trial_without_a_model_file_is_a_clear_error():
    from mantra.errors import ValidationError
    from mantra.eval.campaign import TrialKey, TrialTask
    from mantra.eval.push_campaign import push_trial

    task = TrialTask(TrialKey("m", "c", "box_070_070_070", 0), 0, {}, {}, {}, "x")
    with pytest.raises(ValidationError, match="model_file"):
        push_trial(task)


def test_cli_heatmap_names_what_it_maps(tmp_path):
    """`mantra push heatmap --quantity`: the pose's summed sd (MPPI's sigma) or the
    position's alone, each named as what it is; an unknown quantity is one clear error."""
    from mantra.control.push_data import random_pushes

    data, model = tmp_path / "d.npz", tmp_path / "m.npz"
    random_pushes(40, seed=0).save(data)
    r = run_cli("push", "train", str(data), "--model", "emdn", "--params",
                '{"n_members": 2, "hidden": [8], "epochs": 2}', "-o", str(model))
    assert r.returncode == 0, r.stderr
    vals = {}
    for q in ("pose", "position"):
        out = tmp_path / f"{q}.png"
        r = run_cli("push", "heatmap", str(model), "--quantity", q, "--resolution", "3",
                    "--actions", "2", "-o", str(out))
        assert r.returncode == 0, r.stderr
        assert out.stat().st_size > 0
        vals[q] = float(r.stdout.split(" min ")[1].split(",")[0])
    assert "position sd (m)" in r.stdout
    assert vals["position"] < vals["pose"]  # theta's variance is left out
    r = run_cli("push", "heatmap", str(model), "--quantity", "speed", "-o",
                str(tmp_path / "x.png"))
    assert r.returncode == 2 and "--quantity must be 'pose' or 'position'" in r.stderr
