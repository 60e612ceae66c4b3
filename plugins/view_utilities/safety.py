"""Safety view utility (thesis section 6.1.4, eq. 6.15-6.17).

Safety exploration looks where the hand will pass: Lambda_c are the voxels containing
the points the hand sweeps along the reach trajectory (``context.trajectory``, e.g. its
link surface samples at every step). A view is scored by the information-gain rule of
eq. 6.13 restricted to the visible voxels of Lambda_c (eq. 6.17): rays through the box
around the trajectory (grown by ``margin``, joined with ``context.region`` when given)
stop at occupied voxels, at the unknown voxels of Lambda_c itself and at the unknown
voxels of ``context.region`` (the object's box, as in eq. 6.13); they see through free
voxels and through the other unknown voxels, and only the visible voxels of Lambda_c
count. Occluders outside that box are ignored. (Letting every unknown voxel of the box
around the trajectory occlude hid Lambda_c behind the never-observed shell around it: in
a duck episode no view saw any of the 2,000 unknown voxels at the start of the reach. The
thesis defines visibility within the set of voxels projected, Lambda_object in 6.1.3 and
Lambda_c here.)

A visible swept voxel the map has already cleared (known free) counts in D but adds no
gain: eq. 6.15 counts it as 0 (see ``collision_estimate``), so observing it again tells
nothing about the collision probability, which is what the views of eq. 6.17 are for
("to get better estimations for Eq 6.15"). Before, such voxels added their own gain, which
is negative once a voxel is clamped (an imagined hit would raise its entropy): the swept
volume of a hand is mostly cleared free space, so the mean was negative even for views
that saw thousands of unknown swept voxels, the safety phase stopped at ``beta = 0`` after
one view or none, and the unknown voxels at the start of the reach kept the collision
probability at 1. The mean is now positive while a view sees any swept voxel not yet
cleared and 0 when all it sees are cleared; it grows with the fraction of such voxels
among those the view sees. The collision
probability itself (eq. 6.15-6.16) is
:meth:`mantra.vision.occupancy.OccupancyMap.collision_probability`.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from pydantic import Field

from mantra import Params, hookimpl
from mantra.interfaces.view_utility import BaseViewUtility, ViewContext
from mantra.vision.views import view_rays


class SafetyUtility(BaseViewUtility):
    """Mean predicted information gain over the visible swept voxels (eq. 6.17).

    Parameters
    ----------
    stride : int, default 8
        One ray every ``stride`` pixels in both image directions.
    margin : float, default 0.02
        Growth (m) of the box around the trajectory in which voxels occlude.
    max_range : float, optional
        Ray length (m); default the camera's ``far``.
    """

    name: ClassVar[str] = "safety"
    requires: ClassVar[tuple[str, ...]] = ("occupancy", "trajectory")
    role: ClassVar[str] = "safety"

    class Params(Params):
        stride: int = Field(8, ge=1, le=1024)
        margin: float = Field(0.02, ge=0)
        max_range: float | None = Field(None, gt=0)

    def region(self, context: ViewContext) -> np.ndarray:
        """The occluding box ``(2, 3)``: the trajectory's bounds grown by ``margin``,
        joined with ``context.region``."""
        T = np.asarray(context.trajectory, dtype=float).reshape(-1, 3)
        B = np.stack([T.min(axis=0) - self.params.margin, T.max(axis=0) + self.params.margin])
        if context.region is not None:
            R = np.asarray(context.region, dtype=float).reshape(2, 3)
            B = np.stack([np.minimum(B[0], R[0]), np.maximum(B[1], R[1])])
        return B

    def _score(self, views: np.ndarray, context: ViewContext) -> np.ndarray:
        intr = context.intrinsics
        far = intr.far if self.params.max_range is None else self.params.max_range
        gain, count = context.occupancy.visible_information(
            views[:, :3], view_rays(views, intr, self.params.stride), self.region(context),
            max_range=far, interest=context.trajectory, free_gain=False,
            opaque=() if context.region is None else context.region)
        return np.where(count > 0, gain / np.maximum(count, 1), 0.0)  # eq. 6.13 over Lambda_c


@hookimpl
def mantra_register(registry):
    registry.add("view_utility", SafetyUtility)
