"""Hand-configuration expert (thesis eq. 5.14): ``log C(h_c)``.

``C`` is the kernel density over the demonstrated pre-grasp -> grasp configurations,
extrapolated past the grasp (:class:`mantra.grasp.contact_model.HandConfigurationModel`).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from pydantic import Field

from mantra import Params, hookimpl
from mantra.interfaces.expert import BaseExpert, ExpertContext, GraspBatch, validate_grasps


class HandConfigurationExpert(BaseExpert):
    """Soft expert: log-likelihood of the joint configuration under ``C(h_c)``.

    Parameters
    ----------
    weight : float, default 1.0
        Multiplies the log-value.
    """

    name: ClassVar[str] = "hand_configuration"
    hard: ClassVar[bool] = False

    class Params(Params):
        weight: float = Field(1.0, gt=0)

    def log_value(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        query = context.require("query", self.name)
        model = query.grasp_model.hand_configuration
        _, Q = validate_grasps(grasps, model.n_joints)
        return self.params.weight * model.log_density(Q)


@hookimpl
def mantra_register(registry):
    registry.add("expert", HandConfigurationExpert)
