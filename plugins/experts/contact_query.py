"""Contact query expert (thesis eq. 5.17): ``sum_i log Q_i(fk_i(h))``.

For every link with a query density ``Q_i`` (fitted on the object by Alg. 6), the log
query density of the link's world pose under the grasp; links without a contact model
contribute nothing. This is the main term of the product of experts (eq. 5.21).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from pydantic import Field

from mantra import Params, hookimpl
from mantra.errors import ValidationError
from mantra.interfaces.expert import BaseExpert, ExpertContext, GraspBatch, validate_grasps


class ContactQueryExpert(BaseExpert):
    """Soft expert: product of the contact query densities of eq. 5.17 (in logs).

    Parameters
    ----------
    weight : float, default 1.0
        Multiplies the log-value (the exponent of this expert in the product).
    floor : float, default -1e4
        Lowest log-density a link can contribute, so a far-off link gives a very low but
        finite value that annealing can still climb from (a KDE underflows to -inf).
    """

    name: ClassVar[str] = "contact_query"
    hard: ClassVar[bool] = False

    class Params(Params):
        weight: float = Field(1.0, gt=0)
        floor: float = Field(-1.0e4, lt=0)

    def log_value(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        hand = context.require("hand", self.name)
        query = context.require("query", self.name)
        validate_grasps(grasps, len(hand.joint_names))
        poses = grasps.world_link_poses(hand)
        names = list(hand.link_names)
        total = np.zeros(len(grasps))
        for ln in query.densities:
            # in the link's query frame (QueryModel.frames): the same for every density
            lq = query.log_density(ln, poses[:, names.index(ln)])
            if not np.all(np.isfinite(lq) | (lq == -np.inf)):
                # NaN or +inf is a broken density, not a score: never floor it silently
                what = "NaN" if np.any(np.isnan(lq)) else "+inf"
                raise ValidationError(
                    f"contact_query: the query density of link {ln!r} returned {what} "
                    f"log-likelihoods for {int(np.sum(~np.isfinite(lq) & (lq != -np.inf)))} "
                    f"of {len(lq)} grasps; the object model is degenerate (check the cloud: "
                    "finite, not all one point or one line)")
            # -inf is a legitimate underflow (a KDE far from every kernel): floored
            total += np.maximum(lq, self.params.floor)
        return self.params.weight * total


@hookimpl
def mantra_register(registry):
    registry.add("expert", ContactQueryExpert)
