"""Experts: factors of the product of experts (thesis eq. 5.21).

An expert returns, for a batch of grasps, the log of its value. Soft experts return
finite log-values; hard experts return ``0`` (accept) or ``-inf`` (reject), which makes
the product of experts implement rejection sampling.
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from mantra.component import Component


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


@dataclass
class ExpertContext:
    """Everything experts may need beyond the grasps themselves."""

    hand: Any = None
    object_model: Any = None
    extras: dict[str, Any] = field(default_factory=dict)


class BaseExpert(Component):
    """Base of ``expert`` components."""

    kind: ClassVar[str] = "expert"
    #: hard experts return only 0.0 or -inf
    hard: ClassVar[bool] = False

    @abstractmethod
    def log_value(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        """Log-value of each grasp; returns an array of shape ``(B,)``."""
