"""Conformance checks of ``backend`` components (simulation engines).

Checks of the simulator contract apply to :class:`SimulationBackend` subclasses; a
backend of another family (a compute executor) passes them without being exercised.
Each check builds the scene it needs from the built-in object set (no test fixtures):
a 5 cm box on the table and the per-step pusher of the interface
(``place_pusher`` / ``move_pusher`` / ``get_pusher_pose`` / ``remove_pusher``).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from mantra.control.push import push
from mantra.errors import BackendError, MantraError, ValidationError
from mantra.interfaces.backend import ObjectSpec, SimulationBackend
from mantra.objects import get_object
from mantra.testing.checks import register_check

_BOX = "box_050_050_050"


def _sim(cls: type) -> bool:
    return issubclass(cls, SimulationBackend)


def _scene(cls: type):
    b = cls()
    b.reset()
    spec = get_object(_BOX)
    # tilted and dropped from 5 cm: contacts, bouncing and friction all take part
    oid = b.load_object(spec.model_copy(update={"pose": [0.01, 0.0, 0.08, 0.1, 0.2, 0.0, 1.0]}))
    return b, oid


def _snapshot(b, oid) -> np.ndarray:
    return np.asarray(b.get_object_pose(oid), dtype=float)


def _actions(b, oid) -> None:
    b.step(60)
    traj = push(b, oid, [1.0, 0.0, 0.0], _snapshot(b, oid)[:3] + [-0.025, 0, 0], distance=0.03,
                speed=0.1)
    assert np.all(np.isfinite(traj))
    b.step(30)


@register_check("backend")
def check_backend_deterministic_stepping(cls: type) -> None:
    """Two fresh backends given the same actions reach bit-identical states."""
    if not _sim(cls):
        return
    runs = []
    for _ in range(2):
        b, oid = _scene(cls)
        _actions(b, oid)
        runs.append(_snapshot(b, oid))
        b.close()
    assert np.array_equal(runs[0], runs[1]), (
        f"same actions gave different object poses: {runs[0]} vs {runs[1]}"
    )


@register_check("backend")
def check_backend_state_round_trip(cls: type) -> None:
    """``set_state(get_state())`` restores poses exactly, and a restored state
    determines the future (same steps after two restores -> identical states)."""
    if not _sim(cls):
        return
    b, oid = _scene(cls)
    b.step(20)
    s = b.get_state()
    p0 = _snapshot(b, oid)
    b.step(50)
    assert not np.array_equal(_snapshot(b, oid), p0), "the object should have moved"
    b.set_state(s)
    assert np.array_equal(_snapshot(b, oid), p0), "set_state did not restore the object pose"
    futures = []
    for _ in range(2):
        b.set_state(s)
        b.step(50)
        futures.append(_snapshot(b, oid))
    assert np.array_equal(futures[0], futures[1]), (
        f"steps after the same restore differ: {futures[0]} vs {futures[1]}"
    )
    b.close()


@register_check("backend")
def check_backend_rejects_nan(cls: type) -> None:
    """NaN poses are refused with a mantra error (nothing reaches the engine)."""
    if not _sim(cls):
        return
    b, oid = _scene(cls)
    bad = [np.nan, 0, 0, 0, 0, 0, 1]
    for call in (lambda: b.set_object_pose(oid, bad),
                 lambda: push(b, oid, [np.nan, 0, 0], [0, 0, 0.02])):
        try:
            call()
        except MantraError:
            pass
        else:
            raise AssertionError("a NaN input was accepted")
    assert np.all(np.isfinite(_snapshot(b, oid)))
    b.close()


@register_check("backend")
def check_backend_missing_file_error(cls: type) -> None:
    """A missing object file or one without collision geometry -> BackendError."""
    if not _sim(cls):
        return
    b = cls()
    b.reset()
    with tempfile.TemporaryDirectory() as d:
        no_col = Path(d) / "visual_only.urdf"
        no_col.write_text(
            '<robot name="v"><link name="v"><visual><geometry><box size="0.05 0.05 0.05"/>'
            "</geometry></visual></link></robot>"
        )
        for path, needle in ((Path(d) / "missing.urdf", "does not exist"),
                             (Path(d) / "missing.obj", "does not exist"),
                             (no_col, "collision")):
            try:
                b.load_object(ObjectSpec(id="bad", path=str(path)))
            except BackendError as exc:
                assert needle in str(exc), f"unclear error for {path.name}: {exc}"
            else:
                raise AssertionError(f"loading {path.name} did not raise BackendError")
    assert b.object_ids == []
    b.close()


@register_check("backend")
def check_backend_reset_forgets_history(cls: type) -> None:
    """After ``reset()`` a backend behaves like a fresh one (campaign workers reuse one
    backend for many trials; results must not depend on which trials came before)."""
    if not _sim(cls):
        return
    b, oid = _scene(cls)
    _actions(b, oid)
    fresh = _snapshot(b, oid)
    b.close()
    b2, oid2 = _scene(cls)
    b2.step(123)  # some unrelated history ...
    b2.reset()  # ... forgotten
    spec = get_object(_BOX)
    oid2 = b2.load_object(spec.model_copy(update={"pose": [0.01, 0.0, 0.08, 0.1, 0.2, 0.0, 1.0]}))
    _actions(b2, oid2)
    assert np.array_equal(_snapshot(b2, oid2), fresh), "results depend on history before reset()"
    b2.close()


def _resting_box(cls: type):
    b = cls()
    b.reset()
    return b, b.load_object(get_object(_BOX))


def _pusher_start(b, oid) -> np.ndarray:
    """A 1 cm pusher 1 cm behind the box's -x face, at half its height."""
    p = _snapshot(b, oid)
    return np.array([p[0] - 0.025 - 0.02, p[1], 0.021, 0.0, 0.0, 0.0, 1.0])


def _step_pusher(b, oid, pusher, start, n: int, speed: float = 0.1) -> list[np.ndarray]:
    """Closed-loop style: one ``move_pusher`` per step along +x, object read each step."""
    poses = []
    for k in range(n):
        target = start.copy()
        target[0] += (k + 1) * speed * b.timestep
        b.move_pusher(pusher, target)
        poses.append(_snapshot(b, oid))
    return poses


@register_check("backend")
def check_backend_pusher_primitives(cls: type) -> None:
    """The per-step pusher: ``place_pusher`` adds a body, each ``move_pusher`` is one
    simulation step that drives it towards its target, it pushes the box along +x,
    ``get_pusher_pose`` follows the target and ``remove_pusher`` takes it away."""
    if not _sim(cls):
        return
    b, oid = _resting_box(cls)
    p0 = _snapshot(b, oid)
    n_meshes = len(b.scene_meshes())
    start = _pusher_start(b, oid)
    pusher = b.place_pusher(start, radius=0.01, height=0.04)
    assert len(b.scene_meshes()) == n_meshes + 1, "place_pusher added no body to the scene"
    steps0 = b.n_steps
    n = int(round(0.6 / b.timestep))  # 6 cm at 10 cm/s: 1 cm run-up, 5 cm of pushing
    poses = _step_pusher(b, oid, pusher, start, n)
    assert b.n_steps == steps0 + n, f"{n} move_pusher calls took {b.n_steps - steps0} steps"
    target = start.copy()
    target[0] += n * 0.1 * b.timestep
    lag = np.linalg.norm(b.get_pusher_pose(pusher)[:3] - target[:3])
    assert lag < 0.005, f"the pusher is {lag:.4f} m from its target"
    moved = poses[-1][:3] - p0[:3]
    assert 0.02 < moved[0] < 0.07, f"the box moved {moved} (expected ~5 cm along +x)"
    assert abs(moved[1]) < 0.02, f"the box drifted sideways: {moved}"
    assert np.all(np.diff([q[0] for q in poses]) > -1e-4), "the box moved backwards"
    b.remove_pusher(pusher)
    assert len(b.scene_meshes()) == n_meshes, "remove_pusher left the pusher in the scene"
    b.close()


@register_check("backend")
def check_backend_pusher_rejects_bad_input(cls: type) -> None:
    """NaN pusher poses and non-positive sizes raise ValidationError; an unknown or
    removed pusher raises BackendError; nothing reaches the engine."""
    if not _sim(cls):
        return
    b, oid = _resting_box(cls)
    start = _pusher_start(b, oid)
    nan = start.copy()
    nan[0] = np.nan
    for call in (lambda: b.place_pusher(nan), lambda: b.place_pusher(start, radius=0.0),
                 lambda: b.place_pusher(start, height=-0.01)):
        try:
            call()
        except ValidationError:
            pass
        else:
            raise AssertionError("place_pusher accepted a bad pose or size")
    pusher = b.place_pusher(start)
    steps = b.n_steps
    try:
        b.move_pusher(pusher, nan)
    except ValidationError:
        pass
    else:
        raise AssertionError("move_pusher accepted a NaN pose")
    assert b.n_steps == steps, "a rejected move_pusher still stepped the simulation"
    b.remove_pusher(pusher)
    for call in (lambda: b.move_pusher(pusher, start), lambda: b.get_pusher_pose(pusher),
                 lambda: b.remove_pusher(pusher), lambda: b.move_pusher(10_000, start)):
        try:
            call()
        except BackendError:
            pass
        else:
            raise AssertionError("a removed or unknown pusher was accepted")
    assert np.all(np.isfinite(_snapshot(b, oid)))
    b.close()


@register_check("backend")
def check_backend_pusher_state_round_trip(cls: type) -> None:
    """With a pusher in the scene, a restored snapshot determines the future: the same
    pusher moves after two restores give bit-identical object poses (what sampling
    controllers such as MPPI need to roll out from one state)."""
    if not _sim(cls):
        return
    b, oid = _resting_box(cls)
    start = _pusher_start(b, oid)
    pusher = b.place_pusher(start)
    _step_pusher(b, oid, pusher, start, 30)
    s = b.get_state()
    at_snapshot = _snapshot(b, oid)
    here = start.copy()
    here[0] += 30 * 0.1 * b.timestep
    futures = []
    for _ in range(2):
        b.set_state(s)
        futures.append(_step_pusher(b, oid, pusher, here, 60)[-1])
    assert np.array_equal(futures[0], futures[1]), (
        f"pusher moves after the same restore differ: {futures[0]} vs {futures[1]}"
    )
    assert futures[0][0] > at_snapshot[0] + 0.005, "the pusher did not push after a restore"
    b.close()
