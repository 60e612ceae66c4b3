"""Soft principal-axis alignment expert (thesis section 5.2.4.3).

Returns a value close to one when an axis of the wrist frame is aligned with an axis
given by the user, e.g. the approach axis pointing down for grasps from the top. The
value is a von Mises-Fisher kernel of the angle between the two axes,
``E(h) = exp(kappa (cos(angle) - 1))`` in ``(0, 1]``; its log is returned.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from pydantic import Field, field_validator
from scipy.spatial.transform import Rotation

from mantra import Params, hookimpl
from mantra.interfaces.expert import BaseExpert, ExpertContext, GraspBatch, validate_grasps


def _unit3(v: list[float], what: str) -> list[float]:
    a = np.asarray(v, dtype=float)
    n = float(np.linalg.norm(a))
    if a.shape != (3,) or not np.isfinite(n) or n < 1e-9:
        raise ValueError(f"{what} must be a non-zero 3-vector")
    return [float(x) for x in a / n]


class AxisAlignmentExpert(BaseExpert):
    """Soft expert: wrist axis ``hand_axis`` aligned with world axis ``axis``.

    Parameters
    ----------
    axis : list of 3 floats, default [0, 0, -1]
        Target direction in the world frame (default: approach from the top).
    hand_axis : list of 3 floats, default [0, 0, 1]
        Axis of the wrist frame that should point along ``axis`` (the approach axis).
    concentration : float, default 4.0
        ``kappa`` of the von Mises-Fisher kernel; larger is stricter.
    """

    name: ClassVar[str] = "axis_alignment"
    hard: ClassVar[bool] = False

    class Params(Params):
        axis: list[float] = Field(default_factory=lambda: [0.0, 0.0, -1.0])
        hand_axis: list[float] = Field(default_factory=lambda: [0.0, 0.0, 1.0])
        concentration: float = Field(4.0, gt=0)

        @field_validator("axis", "hand_axis")
        @classmethod
        def _nonzero(cls, v: list[float]) -> list[float]:
            return _unit3(v, "axis")

    def log_value(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        W, _ = validate_grasps(grasps)  # shapes, NaN/inf in wrist poses or joints
        world_axes = Rotation.from_quat(W[:, 3:]).apply(np.asarray(self.params.hand_axis))
        cos = np.clip(world_axes @ np.asarray(self.params.axis), -1.0, 1.0)
        return self.params.concentration * (cos - 1.0)


@hookimpl
def mantra_register(registry):
    registry.add("expert", AxisAlignmentExpert)
