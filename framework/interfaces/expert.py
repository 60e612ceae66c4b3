"""Experts: factors of the product of experts (thesis eq. 5.21).

An expert returns, for a batch of grasps, the log of its value. Soft experts return
finite log-values; hard experts return ``0`` (accept) or ``-inf`` (reject), which makes
the product of experts implement rejection sampling.
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from mantra.component import Component
from mantra.errors import ValidationError
from mantra.geometry.hand_surface import world_link_poses


@dataclass
class GraspBatch:
    """A batch of ``B`` grasp hypotheses ``h = (h_w, h_c)`` (eq. 5.16).

    Attributes
    ----------
    wrist_poses : array of shape (B, 7)
        Hand base (wrist) poses in the world frame, ``[tx, ty, tz, qx, qy, qz, qw]``.
    joints : array of shape (B, n_joints)
        Hand joint configurations ``h_c``.
    link_poses : array of shape (B, n_links, 7) or None
        World poses of every hand link, ``fk(h)``; computed by the caller when needed.
    """

    wrist_poses: np.ndarray
    joints: np.ndarray
    link_poses: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.wrist_poses.shape[0])

    def world_link_poses(self, hand: Any) -> np.ndarray:
        """``fk(h)`` (eq. 5.16), ``(B, n_links, 7)``; computed once and cached."""
        if self.link_poses is None:
            self.link_poses = world_link_poses(hand, self.wrist_poses, self.joints)
        return self.link_poses

    def subset(self, index: Any) -> GraspBatch:
        """The grasps selected by ``index`` (a mask or integer array)."""
        lp = None if self.link_poses is None else self.link_poses[index]
        return GraspBatch(self.wrist_poses[index], self.joints[index], lp)


def validate_grasps(grasps: GraspBatch, n_joints: int | None = None,
                    what: str = "grasps") -> tuple[np.ndarray, np.ndarray]:
    """Check a batch; return ``(wrist_poses (B, 7), joints (B, n_joints))`` as float arrays.

    Raises :class:`ValidationError` for wrong shapes, NaN/inf or zero quaternions, so no
    expert ever scores a NaN grasp.
    """
    W = np.asarray(grasps.wrist_poses, dtype=float)
    Q = np.asarray(grasps.joints, dtype=float)
    if W.ndim != 2 or W.shape[1] != 7:
        raise ValidationError(f"{what}: wrist_poses must have shape (B, 7); got {W.shape}")
    if Q.ndim != 2 or Q.shape[0] != W.shape[0]:
        raise ValidationError(f"{what}: joints must have shape (B, n_joints) with "
                              f"B = {W.shape[0]}; got {Q.shape}")
    if n_joints is not None and Q.shape[1] != n_joints:
        raise ValidationError(f"{what}: joints have {Q.shape[1]} columns; the hand has "
                              f"{n_joints} joints")
    if not (np.all(np.isfinite(W)) and np.all(np.isfinite(Q))):
        raise ValidationError(f"{what} contain NaN or infinite values (wrist poses or joints)")
    if np.any(np.linalg.norm(W[:, 3:], axis=1) < 1e-9):
        raise ValidationError(f"{what}: a wrist pose has a zero quaternion")
    return W, Q


@dataclass
class ExpertContext:
    """Everything experts may need beyond the grasps themselves."""

    hand: Any = None
    object_model: Any = None
    extras: dict[str, Any] = field(default_factory=dict)
    #: :class:`mantra.grasp.query_density.QueryModel` (query densities + grasp model)
    query: Any = None

    @property
    def grasp_model(self) -> Any:
        """The :class:`~mantra.grasp.contact_model.GraspModel` being synthesised from."""
        return None if self.query is None else self.query.grasp_model

    def require(self, what: str, expert: str) -> Any:
        """``hand``, ``object_model`` or ``query``, or a clear error if it is missing."""
        val = getattr(self, what)
        if val is None:
            raise ValidationError(f"expert {expert!r} needs context.{what}; build the "
                                  "ExpertContext with it (mantra.grasp.synthesis does)")
        return val


class BaseExpert(Component):
    """Base of ``expert`` components."""

    kind: ClassVar[str] = "expert"
    #: hard experts return only 0.0 or -inf
    hard: ClassVar[bool] = False

    @abstractmethod
    def log_value(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        """Log-value of each grasp; returns an array of shape ``(B,)``."""


@runtime_checkable
class MeasuresPenetration(Protocol):
    """An expert that can say how deep each link of a batch of grasps is inside the object.

    Declared by having the method (the ``collision`` expert has it). When the synthesis'
    expert set contains one, closing grasps to contact (:mod:`mantra.grasp.contact_closure`)
    measures with it, so it sees the same object (and table) the ranking does; without one
    it uses :class:`mantra.geometry.hand_penetration.HandPenetration` with its defaults."""

    def penetration(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        """Deepest penetration (m) per link with geometry, ``(B, n_links_with_geometry)``."""
        ...


@runtime_checkable
class ShapesPregrasp(Protocol):
    """An expert that chooses each grasp's pre-grasp hand configuration.

    Declared by having the method (the ``support_plane`` expert has it: the hand opens
    only as far as the table allows). Synthesis gives each grasp it returns the pre-grasp
    of the first such expert of its set instead of the demonstrated ``h^t``, so the
    executed plan is the one the expert accepted."""

    def pregrasp_joints(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        """The pre-grasp joints of each grasp, ``(B, n_joints)``."""
        ...


@runtime_checkable
class ProjectsGrasps(Protocol):
    """A hard expert that can move a grasp it rejects to a nearby grasp it accepts.

    Declared by having the method (the ``support_plane`` expert has it: it lifts the
    wrist out of the table). Synthesis projects the candidates it samples from the query
    density with every such expert of its set before ranking them (offline, Alg. 7
    lines 8-14, ``SynthesisConfig.project_samples``; each online round, Alg. 8 lines
    10-17, only with ``online_project_samples``, off by default), so a hard constraint that
    rejects most samples (the table under a low object) does not leave the annealing
    chains without a feasible start."""

    def project(self, grasps: GraspBatch, context: ExpertContext) -> GraspBatch:
        """The grasps moved so that this expert accepts them (``(B,)`` in, ``(B,)`` out);
        the grasps it already accepts come back unchanged."""
        ...
