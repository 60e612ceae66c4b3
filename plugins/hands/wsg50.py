"""Schunk WSG 50-110 parallel-jaw gripper (the thesis' simulation hand, chapters 5-6).

Two prismatic jaws driven by one DoA ("width"): ``a = 0`` fully open (110 mm),
``a = 1`` closed. Frames and dimension sources are in ``urdf/wsg50.urdf``'s header: wrist
frame = root link, approach axis +z, jaws closing along the wrist's x axis.
"""

from __future__ import annotations

from typing import ClassVar

from mantra import hookimpl
from mantra.interfaces.hand import URDFHand


class WSG50Hand(URDFHand):
    """Schunk WSG 50 parallel gripper: 2 prismatic jaws coupled 1:1, 1 DoA."""

    name: ClassVar[str] = "wsg50"
    default_demonstration: ClassVar[str] = "wsg50_box"
    #: the WSG 50 lifted 15/18 online episodes with rebuild, 12/18 with move (6 objects x
    #: 3 seeds, carried 6 cm at 5 cm/s, 320x240; mantra.eval.online_trial)
    online_shift_refresh: ClassVar[str] = "rebuild"
    urdf_file: ClassVar[str] = "urdf/wsg50.urdf"
    palm_link: ClassVar[str] = "palm"
    contact_links: ClassVar[tuple[str, ...]] = ("left_finger", "right_finger")
    doa_names: ClassVar[tuple[str, ...]] = ("width",)
    # jaw q: pad gap = 0.104 - 2 q; q = -0.003 open (110 mm) .. 0.052 closed
    open_configuration: ClassVar[dict[str, float]] = {"left_finger_joint": -0.003,
                                                      "right_finger_joint": -0.003}
    synergies: ClassVar[dict[str, dict[str, float]]] = {
        "width": {"left_finger_joint": 0.055, "right_finger_joint": 0.055},
    }
    pregrasp_actuation: ClassVar[tuple[float, ...]] = (0.0,)
    grasp_actuation: ClassVar[tuple[float, ...]] = (1.0,)
    #: the WSG 50's gripping force is set between 5 and 80 N (Schunk data sheet); the
    #: simulation uses 10 N per jaw, as all of mantra's WSG 50 results so far
    fingertip_force: ClassVar[float | None] = 10.0
    grip_force_source: ClassVar[str] = ("Schunk WSG 50 data sheet: gripping force "
                                        "adjustable 5-80 N; set to 10 N")


@hookimpl
def mantra_register(registry):
    registry.add("hand", WSG50Hand)
