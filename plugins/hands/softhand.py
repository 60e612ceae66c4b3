"""Pisa/IIT SoftHand (thesis section 5.4): 19 joints actuated by one synergy (1 DoA).

The single tendon drives the hand along its first postural synergy: ``a = 0`` open with
the fingers spread, ``a = 1`` a power grasp. Frames and dimension sources are in
``urdf/softhand.urdf``'s header: approach axis +z = palm normal, fingers along +y.
"""

from __future__ import annotations

from typing import ClassVar

from mantra import hookimpl
from mantra.interfaces.hand import URDFHand

_LONG = ("index", "middle", "ring", "little")
_SPREAD = {"index": 0.15, "middle": 0.0, "ring": -0.1, "little": -0.2}


class SoftHand(URDFHand):
    """Pisa/IIT SoftHand: 19 joints, one adaptive synergy (1 DoA)."""

    name: ClassVar[str] = "softhand"
    default_demonstration: ClassVar[str] = "softhand_box"
    #: moving the object model with the object: the SoftHand lifted 11/36 online episodes
    #: with move, 4/36 with rebuild (its queue's scores change 2-8x at a new Alg. 6 fit, so
    #: rebuilds re-rank it by noise); 6 objects x 6 seeds, mantra.eval.online_trial
    online_shift_refresh: ClassVar[str] = "move"
    urdf_file: ClassVar[str] = "urdf/softhand.urdf"
    palm_link: ClassVar[str] = "palm"
    contact_links: ClassVar[tuple[str, ...]] = ("palm",) + tuple(
        f"{f}_{s}" for f in _LONG for s in ("proximal", "middle", "distal")
    ) + ("thumb_middle", "thumb_distal")
    doa_names: ClassVar[tuple[str, ...]] = ("synergy",)
    open_configuration: ClassVar[dict[str, float]] = {
        f"{f}_abduction_joint": v for f, v in _SPREAD.items()}
    synergies: ClassVar[dict[str, dict[str, float]]] = {"synergy": {
        **{f"{f}_abduction_joint": -v for f, v in _SPREAD.items()},
        **{f"{f}_proximal_joint": 1.3 for f in _LONG},
        **{f"{f}_middle_joint": 1.5 for f in _LONG},
        **{f"{f}_distal_joint": 1.1 for f in _LONG},
        "thumb_abduction_joint": 0.9, "thumb_middle_joint": 0.8, "thumb_distal_joint": 0.9,
    }}
    pregrasp_actuation: ClassVar[tuple[float, ...]] = (0.0,)
    grasp_actuation: ClassVar[tuple[float, ...]] = (1.0,)
    #: the qb SoftHand Research data sheet gives a whole-hand grasp force of about 62 N
    #: (our reading; not re-checked against the sheet here): 12 N per finger over five
    fingertip_force: ClassVar[float | None] = 12.0
    #: the single motor pulls one tendon over every joint of the synergy (Catalano et al.
    #: 2014): the engines drive it as one (mantra.interfaces.tendon), so a finger that
    #: touches stops and the others close on under the shared tension
    tendon_synergy: ClassVar[str | None] = "synergy"
    grip_force_source: ClassVar[str] = ("qb SoftHand Research data sheet: ~62 N grasp "
                                        "force, 12 N per finger")


@hookimpl
def mantra_register(registry):
    registry.add("hand", SoftHand)
