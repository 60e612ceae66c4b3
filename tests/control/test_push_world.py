"""The backend push world (section 7.2.1), its data collection and the push pipeline config."""

from __future__ import annotations

import numpy as np
import pytest

from mantra.config import load_pipeline
from mantra.errors import ConfigError, ValidationError
from mantra.interfaces.forward_model import TransitionDataset
from mantra.plugins.forward_models.physics import PhysicsForwardModel


@pytest.fixture(scope="module")
def world():
    from mantra.control.push_world import PushWorld

    w = PushWorld(backend="pybullet", push_length=0.05)
    yield w
    w.close()


def _object_frame_change(x0, x1):
    c, s = np.cos(x0[2]), np.sin(x0[2])
    d = x1[:2] - x0[:2]
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])


@pytest.mark.sim
def test_centred_push_moves_the_box_along_the_push_direction(world):
    for theta, u in ((0.0, [1.0, 0.0, 0.5]), (0.7, [0.0, -1.0, 0.5]), (-2.0, [-1.0, 0.0, 0.5])):
        x0 = world.reset([0.05, -0.05, theta])
        x1 = world.push(u)
        d = _object_frame_change(x0, x1)
        assert d @ np.asarray(u[:2]) > 0.03  # ~5 cm push
        assert abs(d @ np.array([-u[1], u[0]])) < 0.005  # no sideways drift
        assert abs(np.remainder(x1[2] - x0[2] + np.pi, 2 * np.pi) - np.pi) < 0.05


@pytest.mark.sim
def test_sapien_push_world_agrees_in_direction():
    from mantra.control.push_world import PushWorld

    w = PushWorld(backend="sapien", push_length=0.05)
    try:
        x0 = w.reset([0.0, 0.0, 0.0])
        x1 = w.push([1.0, 0.0, 0.5])
        assert x1[0] - x0[0] > 0.03 and abs(x1[1] - x0[1]) < 0.005
        w.reset([0.0, 0.0, 0.0])
        assert w.push([1.0, 0.0, 0.1])[2] < -0.1  # near the +y corner: clockwise
    finally:
        w.close()


@pytest.mark.sim
def test_off_centre_push_rotates_the_box_as_the_physics_model_predicts(world):
    model = PhysicsForwardModel(box_size=list(world.size), push_distance=0.05,
                                calibrate=False, n_rollouts=2)
    model.fit(TransitionDataset(np.zeros((2, 3)), np.full((2, 3), 0.5), np.zeros((2, 3)),
                                angle_dims=(2,)))
    for u in ([1.0, 0.0, 0.15], [1.0, 0.0, 0.85], [0.0, 1.0, 0.2], [0.3, -1.0, 0.8]):
        x0 = world.reset([0.0, 0.0, 0.4])
        x1 = world.push(u)
        turned = np.remainder(x1[2] - x0[2] + np.pi, 2 * np.pi) - np.pi
        predicted = model.predict(x0, np.asarray(u))[0][2]
        assert abs(turned) > 0.05 and abs(predicted) > 0.005
        assert np.sign(turned) == np.sign(predicted), (u, turned, predicted)


@pytest.mark.sim
def test_bad_actions_and_states_are_clear_errors(world):
    with pytest.raises(ValidationError, match="finite"):
        world.push([np.nan, 0.0, 0.5])
    with pytest.raises(ValidationError, match="out of range"):
        world.push([2.0, 0.0, 0.5])
    with pytest.raises(ValidationError, match="a in"):
        world.push([1.0, 0.0, 1.5])
    with pytest.raises(ValidationError, match=r"\[px, py, a\]"):
        world.push([1.0, 0.0])
    with pytest.raises(ValidationError, match="off the table"):
        world.reset([0.9, 0.0, 0.0])
    x = world.reset([0.0, 0.0, 0.0])
    np.testing.assert_allclose(world.push([0.0, 0.0, 0.5]), x)  # zero direction: no push


@pytest.mark.sim
def test_collect_writes_a_valid_dataset(world, tmp_path):
    from mantra.control.push_collection import collect_pushes
    from mantra.control.push_data import lesion

    ds = collect_pushes(world, 8, reset_every=4, seed=3)
    path = ds.save(tmp_path / "pushes.npz")
    back = TransitionDataset.load(path)
    assert back.n == 8 and back.angle_dims == (2,) and back.dx == back.du == 3
    np.testing.assert_allclose(back.X, ds.X)
    # between resets the next push starts where the last one ended
    np.testing.assert_allclose(back.X[1:4], back.X_next[:3])
    assert np.all(np.abs(back.delta).max(axis=1) > 0.003)  # every push moved or turned it
    assert np.all(back.U[:, :2] >= -1) and np.all(back.U[:, 2] <= 1)
    kept = lesion(back, back.X[0, :2], 1e-6)
    assert kept.n == 7
    # same seed, same actions and reset poses
    again = collect_pushes(world, 8, reset_every=4, seed=3)
    np.testing.assert_array_equal(again.U, ds.U)
    np.testing.assert_allclose(again.X[0], ds.X[0], atol=1e-4)  # engine caches: ~1e-6 m


def _config(**over):
    cfg = {"pipeline": "push", "world": {"backend": "pybullet"},
           "task": {"start": [-0.1, 0.0, 0.0], "goal": [0.1, 0.0, 0.0]}}
    cfg.update(over)
    return cfg


def test_push_config_validates_and_names_every_bad_field():
    cfg = load_pipeline(_config())
    assert cfg.pipeline == "push" and cfg.mppi.n_samples == 150 and cfg.mppi.Q == [1.5, 1.5, 0.01]
    with pytest.raises(ConfigError) as e:
        load_pipeline(_config(task={"start": [0, 0], "tol": -1}, model={"name": "no_such_model"},
                              collect={"workspace": [1, 0, 0, 1]}))
    msg = str(e.value)
    for text in ("task.start", "task.tol", "collect.workspace", "no_such_model"):
        assert text in msg, msg
    with pytest.raises(ConfigError, match="mppi"):
        load_pipeline(_config(mppi={"u_min": [2, 2, 2]}))
    # a partial mppi section keeps Experiment 2's other values (control bounds...)
    part = load_pipeline(_config(mppi={"n_samples": 8}))
    assert part.mppi.n_samples == 8 and part.mppi.u_max == [1.0, 1.0, 1.0]


@pytest.mark.slow
def test_push_config_validate_cli_is_one_line_exit_2(tmp_path):
    from helpers import run_cli

    bad = tmp_path / "bad.yaml"
    bad.write_text("pipeline: push\nworld: {push_length: -1}\n")
    r = run_cli("config", "validate", str(bad))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "world.push_length" in r.stderr and len(r.stderr.strip().splitlines()) <= 2


def test_shipped_push_configs_validate():
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "configs"
    for name in ("push_experiment2.yaml", "push_table7_1_collect.yaml"):
        assert load_pipeline(root / name).pipeline == "push"


@pytest.mark.sim
def test_the_pushed_box_may_come_from_any_object_set(tmp_path):
    """``objects`` names the set of ``object``: an imported box is pushed like a built-in
    one (its frame is its rest pose's, so its extents are its footprint)."""
    pytest.importorskip("trimesh")
    from mesh_folders import make_box_folder

    from mantra.control.push_world import PushWorld
    from mantra.object_import import ImportOptions, import_folder

    res = import_folder(make_box_folder(tmp_path / "in", "mm"), tmp_path / "set.yaml",
                        ImportOptions(max_drops=4))
    w = PushWorld(object="box", objects=str(res.manifest))
    assert w.size == pytest.approx((0.08, 0.05), abs=1e-3) and w.height == pytest.approx(
        0.05, abs=1e-3)
    x0 = w.reset([0.0, 0.0, 0.0])
    x1 = w.push([1.0, 0.0, 0.5])  # a centred push along x
    assert _object_frame_change(x0, x1) @ np.array([1.0, 0.0]) > 0.03
    w.close()
