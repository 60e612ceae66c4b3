"""Kinova KG-3 three-finger gripper (thesis chapter 5, generality across hand kinematics).

Three fingers of two phalanges; each finger is one DoA driving both joints (the real
distal joint is underactuated; the synergy map gives its nominal free-space motion).
Frames and dimension sources are in ``urdf/kg3.urdf``'s header: approach axis +z, two
fingers at +x closing towards -x opposing the thumb at -x.
"""

from __future__ import annotations

from typing import ClassVar

from mantra import hookimpl
from mantra.interfaces.hand import URDFHand

_FINGERS = ("finger_1", "finger_2", "finger_3")


class KG3Hand(URDFHand):
    """Kinova KG-3: 3 fingers x 2 joints, 1 DoA per finger (3 DoA)."""

    name: ClassVar[str] = "kg3"
    default_demonstration: ClassVar[str] = "kg3_cylinder"
    urdf_file: ClassVar[str] = "urdf/kg3.urdf"
    palm_link: ClassVar[str] = "palm"
    contact_links: ClassVar[tuple[str, ...]] = ("palm",) + tuple(
        f"{f}_{s}" for f in _FINGERS for s in ("proximal", "distal"))
    doa_names: ClassVar[tuple[str, ...]] = _FINGERS
    open_configuration: ClassVar[dict[str, float]] = {f"{f}_proximal_joint": -0.35
                                                      for f in _FINGERS}
    synergies: ClassVar[dict[str, dict[str, float]]] = {
        f: {f"{f}_proximal_joint": 1.6, f"{f}_distal_joint": 0.9} for f in _FINGERS
    }
    pregrasp_actuation: ClassVar[tuple[float, ...]] = (0.0, 0.0, 0.0)
    grasp_actuation: ClassVar[tuple[float, ...]] = (0.8, 0.8, 0.8)
    #: Kinova's KG-3 specification: 40 N grip force (our reading; not re-checked here):
    #: the thumb opposes two fingers, 20 N each
    fingertip_force: ClassVar[float | None] = 20.0
    grip_force_source: ClassVar[str] = ("Kinova KG-3 specification: 40 N grip force, the "
                                        "thumb against two fingers of 20 N")


@hookimpl
def mantra_register(registry):
    registry.add("hand", KG3Hand)
