"""Contact-based view utility u_1 (thesis section 6.1.2, eq. 6.2-6.6).

The quality of observing a planned contact c_i = (w_i, p_i, n_i) from view xi_k is the
angle between the line of sight v_k and the outward surface normal (eq. 6.2)::

    theta_ki = arccos(min(0, v_k . n_i))

which is pi for a head-on view and pi / 2 for a grazing or back-facing one (depth errors
grow as the surface turns away from the image plane). z_i is the best quality so far
over the views taken V (eq. 6.3; the thesis writes arg max but means the maximum
value). A view is worth (eq. 6.4-6.5)::

    u_1(xi_k) = sum_i w_i sum_r max(theta_ki, z_i) (1 - sign(f_r . n_i)) / 2

where f_r are the normals of the finger-link surfaces in the grasp (the "switch": a
link must face the surface it touches). v_k is taken per contact, from the camera
centre to p_i (the thesis constrains v_k to point at the object; with views looking at
the workspace centre the two agree up to the object's size). The planner picks the
arg-max over Xi - V (eq. 6.6).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from mantra import Params, hookimpl
from mantra.errors import ValidationError
from mantra.interfaces.view_utility import BaseViewUtility, GraspContacts, ViewContext


def observation_quality(eyes: np.ndarray, points: np.ndarray, normals: np.ndarray
                        ) -> np.ndarray:
    """theta ``(V, M)`` of eq. 6.2 for cameras at ``eyes`` ``(V, 3)`` looking at contacts
    ``points`` ``(M, 3)`` with outward ``normals`` ``(M, 3)``."""
    v = points[None] - eyes[:, None]
    v /= np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)
    n = normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
    return np.arccos(np.clip(np.minimum(0.0, np.einsum("vmk,mk->vm", v, n)), -1.0, 1.0))


def _check(grasp: GraspContacts) -> tuple[np.ndarray, ...]:
    P = np.asarray(grasp.points, dtype=float).reshape(-1, 3)
    N = np.asarray(grasp.normals, dtype=float).reshape(-1, 3)
    w = np.asarray(grasp.weights, dtype=float).reshape(-1)
    F = np.asarray(grasp.link_normals, dtype=float).reshape(-1, 3)
    if not (len(P) == len(N) == len(w)):
        raise ValidationError(f"grasp contacts need as many points, normals and weights; got "
                              f"{len(P)}, {len(N)}, {len(w)}")
    if not all(np.isfinite(a).all() for a in (P, N, w, F)):
        raise ValidationError("grasp contacts contain NaN or inf")
    return P, N, w, F


class ContactUtility(BaseViewUtility):
    """Sum over planned contacts of the best observation quality a view gives (eq. 6.5)."""

    name: ClassVar[str] = "contact"
    requires: ClassVar[tuple[str, ...]] = ("grasp",)
    role: ClassVar[str] = "contact"

    class Params(Params):
        pass

    def _score(self, views: np.ndarray, context: ViewContext) -> np.ndarray:
        assert context.grasp is not None
        P, N, w, F = _check(context.grasp)
        if len(P) == 0:
            return np.zeros(len(views))
        theta = observation_quality(views[:, :3], P, N)  # (V, M), eq. 6.2
        taken = np.asarray(context.views_taken, dtype=float).reshape(-1, 7)
        z = (observation_quality(taken[:, :3], P, N).max(axis=0) if len(taken)
             else np.zeros(len(P)))  # eq. 6.3
        nf = F / np.maximum(np.linalg.norm(F, axis=1, keepdims=True), 1e-12)
        switch = (1.0 - np.sign(N @ nf.T)) / 2.0  # (M, R), eq. 6.4
        sigma = w[None] * np.maximum(theta, z[None]) * switch.sum(axis=1)[None]
        return sigma.sum(axis=1)  # eq. 6.5


@hookimpl
def mantra_register(registry):
    registry.add("view_utility", ContactUtility)
