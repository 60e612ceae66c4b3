"""Collision expert (Kopicki et al. 2015; thesis eq. 5.19): ``W(h) = exp(-k * depth)``.

The depth of every hand link inside the object cloud (and below an optional support plane
``z = table_height``) is measured by :class:`mantra.geometry.hand_penetration.HandPenetration`
(a penetration-depth grid of the cloud by default, or KD-tree tests; see there). The
log-value is ``-k * sum_links max_depth(link)``: collisions are penalised exponentially by
the degree of penetration of any link, softly, so optimisation can push a hand out of the
object.
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field

from mantra import Params, hookimpl
from mantra.geometry.hand_penetration import HandPenetration
from mantra.interfaces.expert import BaseExpert, ExpertContext, GraspBatch, validate_grasps


class CollisionExpert(BaseExpert):
    """Soft expert penalising penetration of the object cloud (and table) by any link.

    Parameters
    ----------
    penalty : float, default 5000.0
        ``k`` in 1/m: a 1 mm penetration costs ``-5`` in log-value.
    method, n_per_link, resolution, band, n_neighbours, primitive_links, table_height
        How the depth is measured: the parameters of
        :class:`~mantra.geometry.hand_penetration.HandPenetration`, with its defaults.
    """

    name: ClassVar[str] = "collision"
    hard: ClassVar[bool] = False

    class Params(Params):
        penalty: float = Field(5000.0, gt=0)
        method: Literal["sdf", "points"] = "sdf"
        n_per_link: int = Field(256, ge=1)
        resolution: float = Field(0.003, gt=0)
        band: float = Field(0.04, gt=0)
        n_neighbours: int = Field(4, ge=1)
        primitive_links: Literal["contact", "all", "none"] = "contact"
        table_height: float | None = None

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        p = self.params
        self._measure = HandPenetration(
            method=p.method, n_per_link=p.n_per_link, resolution=p.resolution, band=p.band,
            n_neighbours=p.n_neighbours, primitive_links=p.primitive_links,
            table_height=p.table_height)

    def penetration(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        """Deepest penetration (m) of each link with geometry, ``(B, n_links_with_geometry)``
        (:meth:`HandPenetration.depth`)."""

        hand = context.require("hand", self.name)
        obj = context.require("object_model", self.name)
        validate_grasps(grasps, len(hand.joint_names))
        return self._measure.depth(hand, obj, grasps.world_link_poses(hand))

    def log_value(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        return -self.params.penalty * self.penetration(grasps, context).sum(axis=1)


@hookimpl
def mantra_register(registry):
    registry.add("expert", CollisionExpert)
