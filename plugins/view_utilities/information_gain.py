"""Information-gain view utility u_2 (thesis section 6.1.3, eq. 6.7-6.14).

For every candidate view, rays are cast through the occupancy map over the camera's
pixels at a reduced resolution (every ``stride``-th pixel). Inside the region of
interest Lambda_object (the bounding box of the object cloud, or the context's
``region``), free voxels are transparent while unknown and occupied voxels are seen and
occlude what lies behind them (the modified frustum culling of Fig. 6.5). Each visible
voxel s_d contributes the expected entropy reduction of an imaginary measurement
(eq. 6.12) ``I = H(s_d) - sum_o' p(o') H(s_d | o')``, with ``p(occupied) = p(free) = 1/2``
(eq. 6.11) and the map's own inverse sensor model and clamping (eq. 6.8-6.10); the
utility is the mean over the D visible voxels (eq. 6.13). With ``voxels="trajectory"``
only the visible voxels containing a point of ``context.trajectory`` (the voxels the
hand sweeps, Lambda_c) count: the selection rule of safety exploration (eq. 6.17).

All candidate views are scored in one numba call.
"""

from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np
from pydantic import Field
from scipy.spatial.transform import Rotation

from mantra import Params, hookimpl
from mantra.errors import ValidationError
from mantra.interfaces.view_utility import BaseViewUtility, ViewContext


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
    voxels : {"region", "trajectory"}, default "region"
        Which visible voxels count: all of Lambda_object (eq. 6.13-6.14) or only those
        the hand sweeps along ``context.trajectory`` (eq. 6.17).
    """

    name: ClassVar[str] = "information_gain"
    requires: ClassVar[tuple[str, ...]] = ("occupancy",)

    class Params(Params):
        stride: int = Field(8, ge=1, le=1024)
        margin: float = Field(0.0, ge=0)
        max_range: float | None = Field(None, gt=0)
        voxels: Literal["region", "trajectory"] = "region"

    def region(self, context: ViewContext) -> np.ndarray:
        """The box ``(2, 3)`` of voxels taking part: ``context.region`` or the map's
        known extent, grown by ``margin``."""
        B = context.occupancy.bounds() if context.region is None else np.asarray(
            context.region, dtype=float).reshape(2, 3)
        return B + np.array([[-1.0], [1.0]]) * self.params.margin

    def visible(self, views: np.ndarray, context: ViewContext) -> tuple[np.ndarray, np.ndarray]:
        """``(gain_sum (V,), n_visible (V,))`` of the views ``(V, 7)``."""
        if self.params.voxels == "trajectory" and context.trajectory is None:
            raise ValidationError("information_gain with voxels='trajectory' needs "
                                  "context.trajectory (points the hand sweeps); it is None")
        intr = context.intrinsics
        d_cam = intr.ray_directions(self.params.stride)
        R = Rotation.from_quat(views[:, 3:]).as_matrix()
        dirs = np.einsum("vij,rj->vri", R, d_cam)
        far = intr.far if self.params.max_range is None else self.params.max_range
        return context.occupancy.visible_information(
            views[:, :3], dirs, self.region(context), max_range=far,
            interest=context.trajectory if self.params.voxels == "trajectory" else None)

    def _score(self, views: np.ndarray, context: ViewContext) -> np.ndarray:
        gain, count = self.visible(views, context)
        return np.where(count > 0, gain / np.maximum(count, 1), 0.0)  # eq. 6.13


@hookimpl
def mantra_register(registry):
    registry.add("view_utility", InformationGain)
