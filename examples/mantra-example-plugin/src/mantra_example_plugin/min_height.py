"""A soft expert keeping the wrist above a minimum height."""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from pydantic import Field

from mantra import Params, hookimpl
from mantra.interfaces.expert import BaseExpert, ExpertContext, GraspBatch, validate_grasps


class MinHeightExpert(BaseExpert):
    """Soft expert: ``log E = -softplus((min_z - z) / scale)`` for wrist height ``z``.

    Close to 1 when the wrist is well above ``min_z``, decaying smoothly below it.
    """

    name: ClassVar[str] = "min_height"

    class Params(Params):
        min_z: float = 0.02
        scale: float = Field(0.005, gt=0)

    def log_value(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        W, _ = validate_grasps(grasps, what=f"grasps scored by {self.name!r}")  # no NaN
        z = W[:, 2]
        t = (self.params.min_z - z) / self.params.scale
        return -np.logaddexp(0.0, t)


@hookimpl
def mantra_register(registry):
    registry.add("expert", MinHeightExpert)
