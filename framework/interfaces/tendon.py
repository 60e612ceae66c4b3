"""An adaptive synergy as one tendon (Catalano et al., "Adaptive synergies for the design
and control of the Pisa/IIT SoftHand", IJRR 2014), for the simulation engines.

The SoftHand's single motor pulls one tendon that runs over a pulley at every joint of
the synergy. With tension ``T`` the tendon applies ``r_j T`` at joint ``j`` (pulley radius
``r_j``) against the joint's elastic ligament ``k (q_j - q_open_j)``, so

    tau_j = r_j T - k (q_j - q_open_j) .

In free motion every joint settles at ``q_j - q_open_j = r_j T / k``: with ``r_j = k s_j /
T_ref`` (``s`` the hand's synergy column, displacement at full actuation) the hand closes
along its postural synergy, ``a = T / T_ref``. When a finger touches the object its joints
stop, the tendon keeps being pulled and the other joints close on: the adaptation a set
of independent joint servos (what the engines do for every other hand) does not have,
because there each blocked joint stops only itself and no torque is shared.

The motor is a position-controlled tendon with a tension limit: for commanded joint
targets ``q*`` it pulls the tendon length ``sigma* = r . (q* - q_open)`` with

    T = clip(T_ref a* + G (sigma* - sigma), 0, T_max),   a* = sigma* / (r . s),

the feed-forward ``T_ref a*`` holding the free-motion posture and the error term raising
the tension, up to ``T_max``, while the fingers are blocked. ``T_max`` is what gives the
hand's declared fingertip force at its proximal joints (see :meth:`TendonDrive.from_hand`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from mantra.errors import KinematicsError


@dataclass
class TendonDrive:
    """One tendon over the joints ``index`` (positions in the hand's joint order).

    Attributes
    ----------
    index : (J,) int
    radius : (J,) float
        Pulley radii ``r_j`` (m; negative where the tendon closes the joint the other way).
    stiffness : float
        Ligament stiffness ``k`` (N m / rad), the same at every joint.
    q_open : (J,) float
        Joint values of the open hand (the springs' rest).
    t_ref : float
        Tension (N) of the fully closed free hand.
    t_max : float
        Tension limit of the motor (N).
    gain : float
        Motor gain ``G`` (N / m of tendon).

    The engines solve the joints implicitly (:meth:`servo`, or PhysX's drive spring as the
    ligament), which gives the damping; the drive adds none of its own.
    """

    index: np.ndarray
    radius: np.ndarray
    stiffness: float
    q_open: np.ndarray
    t_ref: float
    t_max: float
    gain: float

    @classmethod
    def from_hand(cls, hand: Any, doa: str, stiffness: float = 0.5,
                  t_ref: float = 10.0, joint_stiffness: float = 0.2) -> TendonDrive:
        """The tendon of ``hand``'s synergy ``doa``.

        ``r_j = k s_j / T_ref``; ``T_max`` makes the net torque at the flexion joints
        (``|s_j|`` at least half the largest) of the largest lever arm, blocked at the
        grasp posture, the hand's effort there (the median over them)
        (``URDFHand.joint_efforts``: its fingertip force at that lever):
        ``r_j T_max - k s_j = effort_j``. ``G`` gives the tendon a stiffness of
        ``joint_stiffness`` N m / rad at the most-loaded joint.
        """
        if doa not in hand.doa_names:
            raise KinematicsError(f"hand {hand.name!r}: the tendon's synergy {doa!r} is not "
                                  f"one of its DoA {list(hand.doa_names)}")
        s_all = np.asarray(hand.synergy_matrix, dtype=float)[:, list(hand.doa_names).index(doa)]
        index = np.flatnonzero(np.abs(s_all) > 1e-9)
        s = s_all[index]
        r = stiffness * s / t_ref
        effort = np.asarray(hand.joint_efforts(), dtype=float)[index]
        lever = np.asarray(hand.joint_levers(), dtype=float)[index]
        flex = np.abs(s) >= 0.5 * np.abs(s).max()  # the flexion joints, not abduction
        main = flex & (lever >= 0.8 * lever[flex].max())
        t_max = float(np.median((effort[main] + stiffness * np.abs(s[main]))
                                / np.abs(r[main])))
        r_main = float(np.abs(r[main]).max())
        gain = joint_stiffness / r_main ** 2
        return cls(index, r, float(stiffness), np.asarray(hand.q_open, dtype=float)[index],
                   float(t_ref), t_max, float(gain))

    def tension(self, q: np.ndarray, q_target: np.ndarray) -> float:
        """Tendon tension (N) for joint values ``q`` and commanded targets ``q_target`` of
        the tendon's joints (``(J,)`` each)."""
        sigma_star = float(self.radius @ (q_target - self.q_open))
        sigma = float(self.radius @ (q - self.q_open))
        full = float(self.radius @ (self.radius * self.t_ref / self.stiffness))  # r . s
        t = self.t_ref * sigma_star / full + self.gain * (sigma_star - sigma)
        return float(np.clip(t, 0.0, self.t_max))

    def servo(self, q: Any, q_target: Any, floor: float = 0.02
              ) -> tuple[np.ndarray, np.ndarray]:
        """The tendon as per-joint position servos an engine solves implicitly: targets
        ``q_open + r T / k`` (each joint's equilibrium under the present tension) and
        force limits ``|r T - k (q - q_open)|`` (the net torque the tendon and ligament
        apply there; at least ``floor`` N m so a joint at its equilibrium is held). A
        blocked joint presses with exactly the tendon's net torque; a free one moves to
        its equilibrium without an explicit stiff spring (explicit joint torques rang on
        20 g phalanges at 240 Hz)."""
        q = np.asarray(q, dtype=float)
        t = self.tension(q, np.asarray(q_target, dtype=float))
        target = self.q_open + self.radius * t / self.stiffness
        force = np.maximum(np.abs(self.radius * t - self.stiffness * (q - self.q_open)), floor)
        return target, force
