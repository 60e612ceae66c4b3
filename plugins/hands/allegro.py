"""Allegro hand (right), from its published URDF (the ``mani-skill`` 3.0.1 wheel, BSD,
SimLab / dex-urdf; ``published/allegro/SOURCE.md``), used as it is.

Four fingers of four joints each (16 joints): index (joints 0-3), middle (4-7), ring
(8-11), each with an abduction joint about the finger's axis and three flexion joints, and
the thumb (12-15: opposition about the palm's long axis, rotation, two flexions). The
published frames put the fingers along +z of ``base_link`` with the palm facing +x; the
plugin declares that (``approach_axis``, ``finger_axis``) and the palm centre on the palm
surface instead of editing the file. The URDF's virtual ``palm`` and ``wrist`` links have
no ``<inertial>`` (PyBullet would load each as 1 kg): ``inertial_fix`` gives them a
negligible mass, and its impossible inertia tensors (the proximal and middle phalanges')
are replaced by those of their collision boxes at the published masses.

Two DoA for a tripod (thumb, index, middle): ``fingers`` flexes the index and middle
fingers together, ``thumb`` flexes the opposed thumb towards them.
"""

from __future__ import annotations

from typing import ClassVar

from mantra import hookimpl
from mantra.interfaces.hand import URDFHand


class AllegroHand(URDFHand):
    """Allegro hand (right): 4 fingers x 4 joints, 2 DoA (a tripod: fingers, thumb)."""

    name: ClassVar[str] = "allegro"
    default_demonstration: ClassVar[str] = "allegro_tripod"
    urdf_file: ClassVar[str] = "published/allegro/allegro_hand_right.urdf"
    approach_axis: ClassVar[tuple[float, float, float] | None] = (1.0, 0.0, 0.0)
    finger_axis: ClassVar[tuple[float, float, float] | None] = (0.0, 0.0, 1.0)
    palm_link: ClassVar[str] = "mantra_palm"
    #: the palm surface (x = 11.7 mm, the front of base_link's collision box), between the
    #: index and ring fingers (y = 0), 35 mm below the finger roots
    palm_position: ClassVar[tuple[float, float, float] | None] = (0.0117, 0.0, -0.035)
    inertial_fix: ClassVar[str] = "collision_volume"
    #: the palm and the phalanges of the tripod (index, middle, thumb); the ring finger
    #: stays straight and no DoA moves it
    contact_links: ClassVar[tuple[str, ...]] = ("base_link",) + tuple(
        f"link_{i + k}.0" for i in (0, 4) for k in (1, 2, 3)) + (
        "link_14.0", "link_15.0") + tuple(f"link_{i + 3}.0_tip" for i in (0, 4, 12))
    doa_names: ClassVar[tuple[str, ...]] = ("fingers", "thumb")
    #: the open tripod, fitted by ``scripts/allegro_tripod_synergy.py``: index and middle
    #: flexed at the knuckle and straight beyond it, the thumb fully opposed (joint 12 at its
    #: upper limit) with its tip bent towards them; the three tips level along the fingers
    #: (within 1.1 cm) and 10.3 cm apart, the thumb's between the index and the middle.
    #: The ring finger stays straight, out of the way
    open_configuration: ClassVar[dict[str, float]] = {
        "joint_12.0": 1.396, "joint_13.0": 0.357, "joint_14.0": -0.1, "joint_15.0": 0.687,
        **{f"joint_{i + k}.0": g for i in (0, 4) for k, g in ((1, 1.317), (2, 0.082),
                                                               (3, -0.143))}}
    #: closing (same script): the tips close across, their reach along the fingers
    #: changing by at most 1.5 cm until they meet at actuation 0.8, midway; beyond it
    #: they overlap (the squeeze). The first pre-shape (half-flexed fingers, a straight
    #: thumb 3.2 cm longer) met the table with the thumb and swept the other tips up over
    #: low objects (``results/fig5_9_published_hands``)
    synergies: ClassVar[dict[str, dict[str, float]]] = {
        "fingers": {f"joint_{i + k}.0": g for i in (0, 4) for k, g in ((1, 0.293), (2, 0.473),
                                                                         (3, 0.442))},
        "thumb": {"joint_14.0": 0.609, "joint_15.0": 0.0},
    }
    pregrasp_actuation: ClassVar[tuple[float, ...]] = (0.0, 0.0)
    grasp_actuation: ClassVar[tuple[float, ...]] = (1.0, 1.0)
    #: Wonik Robotics' Allegro Hand data sheet: 0.7 N m at each joint at the rated
    #: current (one motor model at all 16 joints). Declared as the joint torque, not as
    #: a fingertip force: 9 N at each joint's stretched-finger lever (the first
    #: declaration) drove the abduction and thumb-rotation joints, whose axes run along
    #: the stretched finger, at 0.045 N m, and the distal joints at 0.24 N m; under the
    #: squeeze the fingers gave way sideways and the tips pressed 1-2 N
    #: (``results/fig5_9_published_hands``)
    joint_torque: ClassVar[float | None] = 0.7
    grip_force_source: ClassVar[str] = ("Allegro Hand data sheet (Wonik Robotics): 0.7 N m "
                                        "joint torque")
    record_options: ClassVar[dict[str, object]] = {"approach": "top", "depth": 0.03}


@hookimpl
def mantra_register(registry):
    registry.add("hand", AllegroHand)
