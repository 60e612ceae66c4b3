"""Conformance checks of ``backend`` components (simulation engines).

Checks of the simulator contract apply to :class:`SimulationBackend` subclasses; a
backend of another family (a compute executor) passes them without being exercised.
Each check builds the scene it needs from the built-in object set (no test fixtures):
a 5 cm box on the table and, as a stand-in hand, a free-floating box pusher.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from mantra.errors import BackendError, MantraError
from mantra.testing.checks import register_check

_BOX = "box_050_050_050"


def _sim(cls: type) -> bool:
    from mantra.interfaces.backend import SimulationBackend

    return issubclass(cls, SimulationBackend)


def _scene(cls: type):
    from mantra.objects import get_object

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
    traj = b.push(oid, [1.0, 0.0, 0.0], _snapshot(b, oid)[:3] + [-0.025, 0, 0], distance=0.03,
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
                 lambda: b.push(oid, [np.nan, 0, 0], [0, 0, 0.02])):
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
    from mantra.interfaces.backend import ObjectSpec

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
    from mantra.objects import get_object

    spec = get_object(_BOX)
    oid2 = b2.load_object(spec.model_copy(update={"pose": [0.01, 0.0, 0.08, 0.1, 0.2, 0.0, 1.0]}))
    _actions(b2, oid2)
    assert np.array_equal(_snapshot(b2, oid2), fresh), "results depend on history before reset()"
    b2.close()
