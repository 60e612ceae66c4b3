"""Open-loop straight pushing (thesis chapter 7), built on the backend's per-step pusher.

A closed-loop controller (MPPI, Alg. 14) drives the same primitives step by step:
:meth:`~mantra.interfaces.backend.SimulationBackend.place_pusher`, then one
:meth:`~mantra.interfaces.backend.SimulationBackend.move_pusher` per control step, reading
:meth:`~mantra.interfaces.backend.SimulationBackend.get_object_pose` in between, and
:meth:`~mantra.interfaces.backend.SimulationBackend.remove_pusher` at the end.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mantra.errors import ValidationError
from mantra.interfaces.backend import SimulationBackend


def push(backend: SimulationBackend, object_id: int, direction: Any, contact_point: Any,
         distance: float = 0.1, speed: float = 0.05, pusher_radius: float = 0.01,
         approach: float = 0.03, record_every: int = 4) -> np.ndarray:
    """Planar straight push of ``object_id`` on the table.

    A vertical cylinder (the pusher, radius ``pusher_radius``) starts ``approach`` m
    behind ``contact_point`` (world frame; its height sets the pusher's) along
    ``-direction`` and moves in a straight line along ``direction`` (projected on
    the table plane) for ``approach + distance`` m at ``speed`` m/s, then the pusher
    is removed.

    Parameters
    ----------
    backend : SimulationBackend
    object_id : int
    direction : array of shape (3,)
        Push direction (its horizontal part is used).
    contact_point : array of shape (3,)
        Where the pusher meets the object (world frame).
    distance, speed, pusher_radius, approach : float
        Push length after contact (m), pusher speed (m/s), pusher radius (m) and run-up
        before the contact point (m).
    record_every : int
        Record the object pose every this many steps.

    Returns
    -------
    array of shape (T, 7)
        Object poses, every ``record_every`` steps from the start of the push.
    """
    d = np.asarray(direction, dtype=float).reshape(-1)[:3].copy()
    c = np.asarray(contact_point, dtype=float).reshape(-1)
    if d.shape != (3,) or c.shape != (3,) or not np.all(np.isfinite(np.r_[d, c])):
        raise ValidationError("push direction and contact_point must be finite 3-vectors")
    d[2] = 0.0
    if np.linalg.norm(d) < 1e-9:
        raise ValidationError("push direction must have a non-zero horizontal part")
    if not (distance > 0 and speed > 0 and pusher_radius > 0):
        raise ValidationError("push distance, speed and pusher_radius must be > 0")
    d /= np.linalg.norm(d)
    height = max(2.0 * c[2], 0.02)
    start = np.r_[c[:2] - (approach + pusher_radius) * d[:2], height / 2 + 1e-3, 0, 0, 0, 1]
    pusher = backend.place_pusher(start, radius=pusher_radius, height=height)
    total = approach + distance
    n = max(1, int(math.ceil(total / speed / backend.timestep)))
    traj = [backend.get_object_pose(object_id)]
    try:
        for k in range(n):
            p = start.copy()
            p[:2] += (k + 1) / n * total * d[:2]
            backend.move_pusher(pusher, p)
            if (k + 1) % record_every == 0:
                traj.append(backend.get_object_pose(object_id))
    finally:
        backend.remove_pusher(pusher)
    traj.append(backend.get_object_pose(object_id))
    return np.asarray(traj)
