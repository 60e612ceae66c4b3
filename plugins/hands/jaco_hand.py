"""Kinova Jaco hand (the KG-3 three-finger gripper) from its published MJCF: the
``dm-control`` 1.0.50 wheel's ``third_party/kinova/jaco_hand.xml`` (BSD, Kinova Robotics /
the dm_control authors; ``published/jaco_hand/SOURCE.md``), used as it is.

A hand declared by ``mjcf_file``: mantra converts the MJCF into the URDF of the same tree
(:mod:`mantra.kinematics.mjcf`) and reads that, so kinematics, link surfaces, contact
models and every engine work as for a URDF hand. Three fingers of one hinge each
(``finger_1`` to ``finger_3``, 0.15 to 1.35 rad; the MJCF's fingertips are rigid on the
proximal phalanges); ``finger_1`` at +y of the ``hand`` body opposes the other two at -y.
The MJCF's fingers point along -z of the ``hand`` body: the plugin declares that
(``approach_axis``) and the palm centre, the face of the hand's insert between the finger
roots (z = -117.6 mm, from the bounds of its mesh), instead of editing the file.
"""

from __future__ import annotations

from typing import ClassVar

from mantra import hookimpl
from mantra.interfaces.hand import URDFHand

_FINGERS = ("finger_1", "finger_2", "finger_3")


class JacoHand(URDFHand):
    """Kinova Jaco hand (KG-3) from dm_control's MJCF: 3 fingers x 1 joint, 3 DoA."""

    name: ClassVar[str] = "jaco_hand"
    #: MuJoCo's compiler reads the MJCF (mantra.kinematics.mjcf)
    requires_packages: ClassVar[tuple[str, ...]] = ("mujoco",)
    #: recorded with ``mantra grasp record --hand jaco_hand --object box_050_050_050``
    default_demonstration: ClassVar[str] = "jaco_hand_box"
    mjcf_file: ClassVar[str] = "published/jaco_hand/jaco_hand.xml"
    approach_axis: ClassVar[tuple[float, float, float] | None] = (0.0, 0.0, -1.0)
    palm_link: ClassVar[str] = "mantra_palm"
    palm_position: ClassVar[tuple[float, float, float] | None] = (0.0, 0.0, -0.1176)
    #: the phalanges (the hand body is a 9 cm cylinder whose side, not its face, is
    #: most of its surface: a contact model of it would be one of its side)
    contact_links: ClassVar[tuple[str, ...]] = tuple(
        f"b_{f}" for f in _FINGERS) + tuple(f"b_finger_tip_{i}" for i in (1, 2, 3))
    doa_names: ClassVar[tuple[str, ...]] = _FINGERS
    #: each finger from its lower limit (open: fingertips 9.7 cm from the axis) to its
    #: upper one (closed: 1-2 cm from it)
    synergies: ClassVar[dict[str, dict[str, float]]] = {f: {f: 1.2} for f in _FINGERS}
    pregrasp_actuation: ClassVar[tuple[float, ...]] = (0.2, 0.2, 0.2)
    grasp_actuation: ClassVar[tuple[float, ...]] = (1.0, 1.0, 1.0)
    #: the same product as the ``kg3`` plugin: Kinova's KG-3 specification
    fingertip_force: ClassVar[float | None] = 20.0
    grip_force_source: ClassVar[str] = ("Kinova KG-3 specification: 40 N grip force, the "
                                        "thumb against two fingers of 20 N")
    record_options: ClassVar[dict[str, object]] = {"approach": "top", "depth": 0.03}


@hookimpl
def mantra_register(registry):
    registry.add("hand", JacoHand)
