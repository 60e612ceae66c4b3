"""``panda_like``: a Franka-style parallel gripper shipped by a third-party package.

Everything mantra needs from a hand is declared on the class; the URDF (and its meshes,
declared as package data in pyproject.toml) sits next to this module. Conventions (see the
URDF header and docs/writing-a-hand.md): wrist frame = URDF root, approach +z, the fingers
close along the wrist's y axis; one DoA "grip": 0 open (80 mm), 1 closed.
"""

from __future__ import annotations

from typing import ClassVar

from mantra import hookimpl
from mantra.interfaces.hand import URDFHand


class PandaLikeHand(URDFHand):
    """Franka-style parallel gripper: 2 prismatic fingers coupled 1:1, 1 DoA."""

    name: ClassVar[str] = "panda_like"
    urdf_file: ClassVar[str] = "urdf/panda_like.urdf"  # relative to this module
    palm_link: ClassVar[str] = "palm"
    contact_links: ClassVar[tuple[str, ...]] = ("left_finger", "right_finger")
    doa_names: ClassVar[tuple[str, ...]] = ("grip",)
    # q = pad distance from the centre: 0.04 open; the synergy closes it (a negative gain)
    open_configuration: ClassVar[dict[str, float]] = {"left_finger_joint": 0.04,
                                                      "right_finger_joint": 0.04}
    synergies: ClassVar[dict[str, dict[str, float]]] = {
        "grip": {"left_finger_joint": -0.04, "right_finger_joint": -0.04},
    }
    pregrasp_actuation: ClassVar[tuple[float, ...]] = (0.0,)
    grasp_actuation: ClassVar[tuple[float, ...]] = (1.0,)


@hookimpl
def mantra_register(registry):
    from mantra_example_plugin.demos import PANDA_LIKE_BOX

    registry.add("hand", PandaLikeHand)
    # the demonstration this package ships ('mantra grasp demos' lists it)
    registry.add_demonstration("panda_like_box", PANDA_LIKE_BOX)
