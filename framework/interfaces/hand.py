"""Kinematic hand models loaded from URDF (thesis chapter 4)."""

from __future__ import annotations

from abc import abstractmethod
from typing import Any, ClassVar

import numpy as np

from mantra.component import Component


class BaseHand(Component):
    """Base of ``hand`` components.

    ``joint_names`` lists every movable URDF joint, in FK order; ``forward_kinematics``
    applies no hidden coupling: coupling (mimic joints, synergies) is the explicit map
    :meth:`actuation_to_joints` from actuated DoA to ``q``. ``link_names`` lists every URDF
    link; poses are URDF link frames in the hand's base frame.
    """

    kind: ClassVar[str] = "hand"

    @property
    @abstractmethod
    def urdf_path(self) -> str:
        """Path of the URDF file this hand is built from."""

    @property
    @abstractmethod
    def joint_names(self) -> list[str]:
        """Movable joints, in FK order."""

    @property
    @abstractmethod
    def link_names(self) -> list[str]:
        """Every URDF link."""

    @property
    @abstractmethod
    def joint_limits(self) -> np.ndarray:
        """Array of shape (n_joints, 2): lower and upper limit of each joint."""

    @abstractmethod
    def forward_kinematics(self, q: Any) -> np.ndarray:
        """Link poses for joint vectors ``q`` ``(B, n_joints)``: ``(B, n_links, 7)``."""
