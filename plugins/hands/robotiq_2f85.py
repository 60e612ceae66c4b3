"""Robotiq 2F-85 adaptive parallel gripper, from its published URDF (``pybullet-grasper``
0.0.2, CC BY 4.0; ``published/robotiq_2f_85/SOURCE.md``), used as it is.

One DoA drives the six-joint linkage: ``finger_joint`` (the left outer knuckle, 0 open to
0.8 rad closed) and the five joints that mimic it (inner knuckles and outer knuckle
x 1, inner fingers x -1, the URDF's ``<mimic>``), which keeps the pads parallel as they
close along the wrist's y axis (85 mm stroke). The file's root is a floating ``world``
link with two helper joints; the hand's base is ``robotiq_arg2f_85_base_link`` (z from
the coupling towards the fingers: already mantra's approach axis), its palm the top of the
housing between the fingers (z = 90 mm), and its zero-mass pads get their mass from their
collision volume. All three are declared here; the URDF is not edited.
"""

from __future__ import annotations

from typing import ClassVar

from mantra import hookimpl
from mantra.interfaces.hand import URDFHand

_MIMIC = {"finger_joint": 1.0, "left_inner_knuckle_joint": 1.0,
          "left_inner_finger_joint": -1.0, "right_outer_knuckle_joint": 1.0,
          "right_inner_knuckle_joint": 1.0, "right_inner_finger_joint": -1.0}
#: finger_joint's travel (rad) from open to closed (its URDF limit)
_STROKE = 0.8


class Robotiq2F85Hand(URDFHand):
    """Robotiq 2F-85: parallel pads on a four-bar linkage, 6 joints, 1 DoA."""

    name: ClassVar[str] = "robotiq_2f85"
    default_demonstration: ClassVar[str] = "robotiq_2f85_pinch"
    urdf_file: ClassVar[str] = "published/robotiq_2f_85/robotiq_2f_85.urdf"
    wrist_link: ClassVar[str] = "robotiq_arg2f_85_base_link"
    palm_link: ClassVar[str] = "mantra_palm"
    #: the housing's top face between the knuckles (its collision hull ends at z = 90.3 mm)
    palm_position: ClassVar[tuple[float, float, float] | None] = (0.0, 0.0, 0.0903)
    inertial_fix: ClassVar[str] = "collision_volume"
    contact_links: ClassVar[tuple[str, ...]] = (
        "left_inner_finger_pad", "right_inner_finger_pad",
        "left_inner_finger", "right_inner_finger")
    doa_names: ClassVar[tuple[str, ...]] = ("grip",)
    synergies: ClassVar[dict[str, dict[str, float]]] = {
        "grip": {j: m * _STROKE for j, m in _MIMIC.items()}}
    pregrasp_actuation: ClassVar[tuple[float, ...]] = (0.0,)
    grasp_actuation: ClassVar[tuple[float, ...]] = (1.0,)
    #: the data sheet's grip force is 20-235 N; the simulation uses 20 N per pad, the
    #: lowest setting, near the WSG 50's 10 N for the same objects (0.03-0.3 kg)
    fingertip_force: ClassVar[float | None] = 20.0
    grip_force_source: ClassVar[str] = ("Robotiq 2F-85 data sheet: grip force 20-235 N; "
                                        "set to 20 N")
    record_options: ClassVar[dict[str, object]] = {"approach": "top", "depth": 0.02}
    #: each side is a four-bar linkage (base, outer knuckle + outer finger, inner finger,
    #: inner knuckle) whose fourth joint, inner knuckle to inner finger, the URDF's tree
    #: leaves out. The pins close both loops (solved from the mimic kinematics: 37.6 mm,
    #: 43.0 mm along the inner knuckle's y, z), the inner joints move with the loop, and
    #: the outer knuckles are driven. Without them the inner knuckles are hinged to nothing
    #: and a pad pressing the table or the object folds the linkage: replaying the 600
    #: executed grasps of ``results/fig5_9_published_hands/`` (gmm_plane_contact), the
    #: inner fingers ended more than 0.1 rad off the coupling after closing in 520 (median
    #: 0.33 rad), against 45 (median 0.04 rad) with the pins
    loop_closures: ClassVar[tuple[tuple[str, str], ...]] = (
        ("left_inner_knuckle", "left_inner_finger"),
        ("right_inner_knuckle", "right_inner_finger"))
    passive_joints: ClassVar[tuple[str, ...]] = (
        "left_inner_knuckle_joint", "left_inner_finger_joint",
        "right_inner_knuckle_joint", "right_inner_finger_joint")
    #: the 2F-85's linkage is one rigid transmission, as in the real gripper (one motor):
    #: with the loops pinned the engines tie the mimic joints to ``finger_joint``
    #: (PyBullet gears, MuJoCo joint equalities; SAPIEN ties the outer knuckle and leaves
    #: the passive joints to the loops). Before the pins, PyBullet's five gears did
    #: not hold the linkage when a finger met the table (71/120 lifted against 108/120
    #: with servos, ``results/mimic_drive/``), so every Robotiq store made before this
    #: drove the outer knuckles with their own servos. Those jaws drift with the object
    #: while the grip settles: replaying the 240 Fig. 5.9 noise + opt grasps of trials
    #: 0-1 (``results/mimic_drive/``, "The Robotiq with its loops pinned"), the rigid
    #: drive holds 169 within 1 cm of slip against 124 with servos, and lifts 208 against
    #: 210.
    mimic_drive: ClassVar[str] = "rigid"


@hookimpl
def mantra_register(registry):
    registry.add("hand", Robotiq2F85Hand)
