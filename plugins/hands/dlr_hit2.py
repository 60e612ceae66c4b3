"""DLR/HIT Hand II (thesis chapter 5): five identical fingers, 20 joints, 15 DoA.

Each finger has abduction, proximal, middle and distal joints; the distal joint is
coupled 1:1 to the middle joint (URDF mimic), so a finger has 3 DoA. Frames and dimension
sources are in ``urdf/dlr_hit2.urdf``'s header: approach axis +z = palm normal, fingers
along +y, flexion curls the fingers towards +z.
"""

from __future__ import annotations

from typing import ClassVar

from mantra import hookimpl
from mantra.interfaces.hand import URDFHand

_FINGERS = ("index", "middle", "ring", "little", "thumb")


class DLRHIT2Hand(URDFHand):
    """DLR/HIT Hand II: 5 fingers x 4 joints (distal coupled to middle), 15 DoA."""

    name: ClassVar[str] = "dlr_hit2"
    #: the tripod (thumb opposing two fingers): offline (``mantra demo --hand dlr_hit2
    #: --demo D``, 4 cameras, seed 0) it lifted 7 of 8 Table 6.1 objects (box_050_050_050,
    #: cube_small, mug, cylinder_030_090, jenga, teddy, box_040_060_100; not lego) where
    #: the four-finger cylinder wrap lifted 1 of 8 (the cylinder), knocking boxes off
    default_demonstration: ClassVar[str] = "dlr_hit2_tripod"
    urdf_file: ClassVar[str] = "urdf/dlr_hit2.urdf"
    palm_link: ClassVar[str] = "palm"
    contact_links: ClassVar[tuple[str, ...]] = ("palm",) + tuple(
        f"{f}_{s}" for f in _FINGERS for s in ("proximal", "middle", "distal"))
    doa_names: ClassVar[tuple[str, ...]] = tuple(
        f"{f}_{d}" for f in _FINGERS for d in ("abduction", "proximal", "middle"))
    # abduction a = 0.5 is the neutral (0 rad) position
    open_configuration: ClassVar[dict[str, float]] = {f"{f}_abduction_joint": -0.26
                                                      for f in _FINGERS}
    synergies: ClassVar[dict[str, dict[str, float]]] = {
        **{f"{f}_abduction": {f"{f}_abduction_joint": 0.52} for f in _FINGERS},
        **{f"{f}_proximal": {f"{f}_proximal_joint": 1.57} for f in _FINGERS},
        **{f"{f}_middle": {f"{f}_middle_joint": 1.57, f"{f}_distal_joint": 1.57}
           for f in _FINGERS},
    }
    pregrasp_actuation: ClassVar[tuple[float, ...]] = tuple(
        v for f in _FINGERS for v in (0.5, 0.15 if f == "thumb" else 0.0, 0.0))
    grasp_actuation: ClassVar[tuple[float, ...]] = tuple(
        v for f in _FINGERS for v in (0.5, 0.5, 0.5))
    #: Liu et al., "Multisensory five-finger dexterous hand: the DLR/HIT Hand II", IROS
    #: 2008: 10 N at the fingertip (1.1 N m at the proximal joint, 0.55 N m at the middle
    #: one). The URDF's former 10 N m per joint was ten times that (issue 23)
    # on an arm the fingers point along the flange's axis, the palm (approach +z) to the
    # flange's -y, and the wrist block's end (y = -0.04 m) sits on the flange face: the
    # wrist frame is the flange frame turned +90 deg about x, 0.04 m out and 0.013 m down
    flange_mount: ClassVar[tuple[float, ...] | None] = (
        0.0, -0.013, 0.04, 0.7071067811865476, 0.0, 0.0, 0.7071067811865476)
    fingertip_force: ClassVar[float | None] = 10.0
    grip_force_source: ClassVar[str] = ("Liu et al., IROS 2008 (DLR/HIT Hand II): 10 N "
                                        "fingertip force")
    #: the real hand's distal joint follows the middle one on a 1:1 steel wire, a rigid
    #: transmission; the engines drive it with its own servo instead (``"servo"``). Its
    #: demonstrations were recorded and its grasps measured that way, and with the wire
    #: rigid (``"rigid"``) a finger stops whole when either phalanx touches, so the
    #: demonstrated wrap is not reached: see ``results/mimic_drive/`` for the paired runs.
    mimic_drive: ClassVar[str] = "servo"


@hookimpl
def mantra_register(registry):
    registry.add("hand", DLRHIT2Hand)
