"""Information-gain view utility u_2 (thesis section 6.1.3, eq. 6.7-6.14).

For every candidate view, rays are cast through the occupancy map over the camera's
pixels at a reduced resolution (every ``stride``-th pixel). Inside the region of
interest Lambda_object (the bounding box of the object cloud, or the context's
``region``), free voxels are transparent while unknown and occupied voxels are seen and
occlude what lies behind them (the modified frustum culling of Fig. 6.5). Each visible
voxel s_d contributes the expected entropy reduction of an imaginary measurement
(eq. 6.12) ``I = H(s_d) - sum_o' p(o') H(s_d | o')`` with the map's own inverse sensor
model and clamping (eq. 6.8-6.10); the utility is the mean over the D visible voxels
(eq. 6.13). The ``safety`` utility applies the same rule to the voxels the hand sweeps
(eq. 6.17).

p(o') is the measurement's predictive probability under the sensor model that the map's
log-odds increments imply (``P(hit | occupied) = 0.467``, ``P(hit | free) = 0.2``), not
the uniform 1/2 of eq. 6.11: with OctoMap's asymmetric increments the uniform
assumption made a voxel seen once as occupied worth more than an unknown one, and after
one view the best view re-observed the seen surface. See
:func:`mantra.vision._occupancy_kernels.information_gain_of`.

All candidate views are scored in one numba call.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from pydantic import Field

from mantra import Params, hookimpl
from mantra.interfaces.view_utility import BaseViewUtility, ViewContext
from mantra.vision.views import view_rays


class InformationGain(BaseViewUtility):
    """Mean predicted information gain per visible voxel (eq. 6.13).

    Parameters
    ----------
    stride : int, default 8
        Cast one ray every ``stride`` pixels in both image directions (640x480 -> 80x60).
    margin : float, default 0.0
        Grow the region of interest by this much (m) on every side.
    max_range : float, optional
        Ray length (m); default the camera's ``far``.
    """

    name: ClassVar[str] = "information_gain"
    requires: ClassVar[tuple[str, ...]] = ("occupancy",)
    role: ClassVar[str] = "information_gain"

    class Params(Params):
        stride: int = Field(8, ge=1, le=1024)
        margin: float = Field(0.0, ge=0)
        max_range: float | None = Field(None, gt=0)

    def region(self, context: ViewContext) -> np.ndarray:
        """The box ``(2, 3)`` of voxels taking part: ``context.region`` or the map's
        known extent, grown by ``margin``."""
        B = context.occupancy.bounds() if context.region is None else np.asarray(
            context.region, dtype=float).reshape(2, 3)
        return B + np.array([[-1.0], [1.0]]) * self.params.margin

    def visible(self, views: np.ndarray, context: ViewContext) -> tuple[np.ndarray, np.ndarray]:
        """``(gain_sum (V,), n_visible (V,))`` of the views ``(V, 7)``."""
        intr = context.intrinsics
        far = intr.far if self.params.max_range is None else self.params.max_range
        return context.occupancy.visible_information(
            views[:, :3], view_rays(views, intr, self.params.stride), self.region(context),
            max_range=far)

    def _score(self, views: np.ndarray, context: ViewContext) -> np.ndarray:
        gain, count = self.visible(views, context)
        return np.where(count > 0, gain / np.maximum(count, 1), 0.0)  # eq. 6.13


@hookimpl
def mantra_register(registry):
    registry.add("view_utility", InformationGain)
