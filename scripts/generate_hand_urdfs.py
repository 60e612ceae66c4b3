"""Generator of the built-in hand URDFs in plugins/hands/urdf/ (the URDFs are committed).

Run from the repository root with mantra installed: ``python scripts/generate_hand_urdfs.py``.
Dimension sources are written into each URDF's header comment.
"""
import math
from pathlib import Path

import numpy as np

from mantra.kinematics.urdf import matrix_to_rpy

OUT = str(Path(__file__).resolve().parent.parent / "plugins" / "hands" / "urdf") + "/"

def f(v): return " ".join(f"{x:.6g}" for x in v)

class U:
    def __init__(self, name, header):
        self.name, self.header, self.parts = name, header, []
    def link(self, name, cols=(), mass=0.02):
        s = [f'  <link name="{name}">',
             f'    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{mass}"/>'
             f'<inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>']
        for kind, xyz, rpy, attrs in cols:
            a = " ".join(f'{k}="{v}"' for k, v in attrs.items())
            s.append(f'    <collision><origin xyz="{f(xyz)}" rpy="{f(rpy)}"/>'
                     f'<geometry><{kind} {a}/></geometry></collision>')
            s.append(f'    <visual><origin xyz="{f(xyz)}" rpy="{f(rpy)}"/>'
                     f'<geometry><{kind} {a}/></geometry></visual>')
        s.append('  </link>')
        self.parts.append("\n".join(s))
    def joint(self, name, typ, parent, child, xyz=(0, 0, 0), rpy=(0, 0, 0), axis=(1, 0, 0),
              lim=None, mimic=None):
        s = [f'  <joint name="{name}" type="{typ}">', f'    <parent link="{parent}"/>',
             f'    <child link="{child}"/>', f'    <origin xyz="{f(xyz)}" rpy="{f(rpy)}"/>']
        if typ != "fixed":
            s.append(f'    <axis xyz="{f(axis)}"/>')
            s.append(f'    <limit lower="{lim[0]:.6g}" upper="{lim[1]:.6g}" effort="10" velocity="2"/>')
        if mimic:
            s.append(f'    <mimic joint="{mimic[0]}" multiplier="{mimic[1]}" offset="{mimic[2]}"/>')
        s.append('  </joint>')
        self.parts.append("\n".join(s))
    def write(self):
        txt = ('<?xml version="1.0"?>\n<!--\n' + self.header.strip("\n") + '\n-->\n'
               f'<robot name="{self.name}">\n' + "\n".join(self.parts) + "\n</robot>\n")
        open(OUT + self.name + ".urdf", "w").write(txt)

def box(size, center, rpy=(0, 0, 0)):
    return ("box", center, rpy, {"size": f(size)})


def cyl(r, length, center, rpy=(0, 0, 0)):
    return ("cylinder", center, rpy, {"radius": r, "length": length})


def sph(r, center):
    return ("sphere", center, (0, 0, 0), {"radius": r})

# ---------------------------------------------------------------- WSG 50
u = U("wsg50", """
Schunk WSG 50-110 parallel-jaw gripper (thesis' simulation hand), primitive collision geometry.
Dimension sources: pybullet_data/gripper/wsg50_one_motor_gripper_new_free_base.sdf and the
bounding boxes of its meshes WSG50_110.stl (housing 146 x 50 x 72.5 mm), GUIDE_WSG50_110.stl
and WSG-FMF.stl (finger 23 x 30 x 73 mm); jaw stroke 2 x 55 mm = 110 mm (Schunk WSG 50-110
data sheet).
Frames: the root link "base_link" is the wrist frame, at the centre of the housing's mounting
face. Approach axis = +z (fingers point along +z). The jaws close along the x axis: the left
finger (at -x) moves towards +x, the right finger (at +x, frame rotated pi about z) towards -x.
Joint value q per jaw: opening width between the finger pads = 0.104 - 2 q
(q = -0.003: 110 mm open, q = 0.052: closed). The right jaw mimics the left one
(one DoA "width"); FK treats both as independent joints.
Palm frame "palm": centre of the housing's top face (z = 72.5 mm), between the jaws.
""")
u.link("base_link", [box((0.146, 0.05, 0.0725), (0, 0, 0.03625))], mass=1.2)
u.link("palm")
u.joint("palm_joint", "fixed", "base_link", "palm", xyz=(0, 0, 0.0725))
for side, x, yaw in (("left", -0.055, 0.0), ("right", 0.055, math.pi)):
    u.link(f"{side}_finger", [box((0.018, 0.03, 0.0365), (-0.009, 0, 0.01825)),
                              box((0.023, 0.03, 0.073), (-0.0085, 0, 0.057))], mass=0.1)
    u.joint(f"{side}_finger_joint", "prismatic", "base_link", f"{side}_finger", xyz=(x, 0, 0.06),
            rpy=(0, 0, yaw), axis=(1, 0, 0), lim=(-0.003, 0.052),
            mimic=("left_finger_joint", 1, 0) if side == "right" else None)
    u.link(f"{side}_fingertip")
    u.joint(f"{side}_fingertip_joint", "fixed", f"{side}_finger", f"{side}_fingertip",
            xyz=(0.003, 0, 0.0935))
u.write()

# ---------------------------------------------------------------- KG-3
u = U("kg3", """
Kinova KG-3 three-finger gripper (as on the Jaco 2 arm), primitive collision geometry.
Dimension sources (approximate, rounded): Kinova KG-3 gripper specifications and the Kinova
"kinova_description" Jaco 3-finger URDF (j2n6s300: proximal phalanx ~44 mm, distal ~40 mm,
finger bases on a ring of ~35 mm radius below the palm surface); palm modelled as a
cylinder of 45 mm radius, 80 mm tall. Joint ranges: proximal -0.4..1.3 rad, distal 0..1.2 rad
(the real distal joint is passive/underactuated).
Frames: root link "base" = wrist frame (centre of the mounting face). Approach axis = +z
(fingers extend along +z from the palm surface at z = 80 mm). Two fingers (finger_1 at
y = +25 mm, finger_2 at y = -25 mm) sit at x = +30 mm and close towards -x; the thumb
(finger_3 at x = -30 mm, frame rotated pi about z) closes towards +x. Each finger flexes about
its local -y axis, so a positive joint value moves the tip towards the palm's z axis.
Coupling: one DoA per finger drives proximal and distal joints (synergy map, not mimic).
Palm frame "palm": centre of the palm surface, axes of the wrist frame.
""")
u.link("base", [cyl(0.045, 0.08, (0, 0, 0.04))], mass=0.6)
u.link("palm", [box((0.07, 0.07, 0.004), (0, 0, -0.002))])
u.joint("palm_joint", "fixed", "base", "palm", xyz=(0, 0, 0.08))
for name, x, y, yaw in (("finger_1", 0.03, 0.025, 0.0), ("finger_2", 0.03, -0.025, 0.0),
                        ("finger_3", -0.03, 0.0, math.pi)):
    u.link(f"{name}_proximal", [box((0.016, 0.02, 0.044), (0, 0, 0.022))])
    u.joint(f"{name}_proximal_joint", "revolute", "palm", f"{name}_proximal", xyz=(x, y, 0),
            rpy=(0, 0, yaw), axis=(0, -1, 0), lim=(-0.4, 1.3))
    u.link(f"{name}_distal", [box((0.014, 0.018, 0.04), (0, 0, 0.02))])
    u.joint(f"{name}_distal_joint", "revolute", f"{name}_proximal", f"{name}_distal",
            xyz=(0, 0, 0.044), axis=(0, -1, 0), lim=(0.0, 1.2))
    u.link(f"{name}_tip")
    u.joint(f"{name}_tip_joint", "fixed", f"{name}_distal", f"{name}_tip", xyz=(0, 0, 0.04))
u.write()

# ---------------------------------------------------------------- anthropomorphic hands
def finger_frame(direction, twist):
    """Finger base rotation: local z along ``direction``, local -x towards the palm normal (+z),
    then rotated by ``twist`` about the finger direction (thumb opposition)."""
    z = np.asarray(direction, float)
    z /= np.linalg.norm(z)
    n = np.array([0, 0, 1.0])
    x = -(n - z * (n @ z))
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.stack([x, y, z], 1)
    c, s = math.cos(twist), math.sin(twist)
    Rt = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    return R @ Rt

def hand(u, fingers, palm_size, r_phalanx, coupled_dip):
    px, py, pz = palm_size
    u.link("base", [box((px * 0.8, 0.04, py * 0.8), (0, -0.02, -py / 2))], mass=0.5)
    off = np.array([0.0, pz / 2, 0.0])
    u.link("palm", [box((px, pz, py), (0, 0, -py / 2))], mass=0.3)
    u.joint("palm_joint", "fixed", "base", "palm", xyz=off)
    for fn, pos, direction, twist, lengths, lims, abd in fingers:
        R = finger_frame(direction, twist)
        pos = tuple(np.asarray(pos) - off)
        rpy = matrix_to_rpy(R)
        parent = "palm"
        if abd:
            u.link(f"{fn}_knuckle", [sph(r_phalanx * 1.05, (0, 0, 0))])
            u.joint(f"{fn}_abduction_joint", "revolute", parent, f"{fn}_knuckle", xyz=pos,
                    rpy=rpy, axis=(1, 0, 0), lim=lims[0])
            parent, xyz, rpyj, lims = f"{fn}_knuckle", (0, 0, 0), (0, 0, 0), lims[1:]
        else:
            xyz, rpyj = pos, rpy
        segs = ["proximal", "middle", "distal"][-len(lengths):]
        for k, (seg, L) in enumerate(zip(segs, lengths, strict=True)):
            r = r_phalanx * (1.0 - 0.1 * k)
            u.link(f"{fn}_{seg}", [cyl(r, L - r, (0, 0, (L - r) / 2)), sph(r, (0, 0, L - r))]
                   if seg == segs[-1] else [cyl(r, L, (0, 0, L / 2))])
            mimic = None
            if coupled_dip and seg == "distal":
                mimic = (f"{fn}_middle_joint", 1, 0)
            u.joint(f"{fn}_{seg}_joint", "revolute", parent, f"{fn}_{seg}", xyz=xyz, rpy=rpyj,
                    axis=(0, -1, 0), lim=lims[k], mimic=mimic)
            parent, xyz, rpyj = f"{fn}_{seg}", (0, 0, L), (0, 0, 0)
        u.link(f"{fn}_tip")
        u.joint(f"{fn}_tip_joint", "fixed", parent, f"{fn}_tip", xyz=(0, 0, lengths[-1]))

FRAMES = """
Frames: root link "base" = wrist frame. Approach axis = +z = the palm normal (the palm faces
+z, the hand approaches an object along +z). The fingers extend along +y from the palm's
distal edge; +x points towards the thumb side. Every flexion joint rotates about its local
-y axis so that positive values curl the finger towards +z (in front of the palm); abduction
joints rotate about the local x axis (the palm normal at the knuckle). The palm frame "palm"
is at the centre of the palm's front surface (the face at z = 0), axes of the wrist frame.
"""

u = U("dlr_hit2", """
DLR/HIT Hand II: five identical fingers, 4 joints each (abduction, proximal, middle, distal),
3 DoA per finger: the distal joint is coupled 1:1 to the middle joint (URDF mimic; the FK
treats it as an independent joint, the synergy map couples it). 20 joints, 15 DoA.
Dimension sources (approximate): Liu et al., "Multisensory five-finger dexterous hand: the
DLR/HIT Hand II", IROS 2008 and the DLR/HIT Hand II product sheet: hand about 1.5 x human
size, identical modular fingers with phalanges of ~55 / 30 / 25 mm, abduction +-15 deg,
flexion 0..90 deg, the thumb module mounted on the palm side in opposition. Palm
modelled as a 96 x 26 x 110 mm box. Values are rounded; not verified against CAD.
The thumb is mounted in opposition: its base is at the thenar end of the palm (x = 45 mm,
y = 20 mm), it points radially out and 50 deg out of the palm plane, and its flexion
sweeps its pad in front of the palm towards the index and middle fingertips.
""" + FRAMES)
lim4 = [(-0.26, 0.26), (0.0, 1.57), (0.0, 1.57), (0.0, 1.57)]
fingers = []
for fn, x in (("index", 0.034), ("middle", 0.0), ("ring", -0.034)):
    fingers.append((fn, (x, 0.11, -0.013), (0, 1, 0), 0.0, (0.055, 0.03, 0.025), lim4, True))
fingers.append(("little", (-0.06, 0.095, -0.013), (-0.2, 1, 0), 0.0, (0.055, 0.03, 0.025), lim4, True))
# the thumb in opposition (the DLR/HIT II's thumb base is rotated to oppose the fingers,
# Liu et al. 2008): its base at the thenar end of the palm (x = 45 mm, y = 20 mm), pointing
# radially out and 50 deg out of the palm plane (palmar abduction), twisted so that its
# flexion sweeps the pad in front of the palm towards the index and middle fingertips:
# closed, thumb and index tips pinch spheres of 2-4 cm radius whose bottom stays 3.5-5 cm
# clear of the palm. The earlier thumb (in the palm plane, pointing along (1, 0.6, 0))
# swept across the palm only 1-2 cm in front of it, so it could not oppose the fingers
# (the SoftHand's thumb had the same defect).
fingers.append(("thumb", (0.045, 0.02, -0.013), (1, 0, 1.2), -0.95, (0.055, 0.03, 0.025), lim4, True))
hand(u, fingers, (0.096, 0.026, 0.11), 0.01, True)
u.write()

u = U("softhand", """
Pisa/IIT SoftHand: anthropomorphic, 19 joints driven by one tendon along the first postural
synergy (1 DoA). Each long finger has abduction, proximal (MCP), middle (PIP) and distal
(DIP) joints (16); the thumb has abduction, middle (MCP) and distal (IP) joints (3). The real hand's
joints are rolling-contact elastic joints; they are modelled here as revolute joints.
Dimension sources (approximate): Catalano et al., "Adaptive synergies for the design and
control of the Pisa/IIT SoftHand", IJRR 33(5), 2014 (human-sized hand) and average adult
hand proportions for the phalanx lengths (index 45/25/20 mm, middle 48/29/21, ring 44/27/20,
little 36/20/18, thumb 40/32 mm); palm modelled as an 84 x 24 x 95 mm box.
The thumb is mounted in opposition (as on the SoftHand): its base is at the thenar end of
the palm (x = 27 mm, y = 0), it points radially out and 32 deg out of the palm plane, and
its flexion sweeps its pad in front of the palm towards the fingers.
""" + FRAMES)
flex = [(-0.35, 0.35), (0.0, 1.6), (0.0, 1.75), (0.0, 1.4)]
fingers = [
    ("index", (0.029, 0.095, -0.012), (0.08, 1, 0), 0.0, (0.045, 0.025, 0.02), flex, True),
    ("middle", (0.009, 0.097, -0.012), (0, 1, 0), 0.0, (0.048, 0.029, 0.021), flex, True),
    ("ring", (-0.011, 0.094, -0.012), (-0.08, 1, 0), 0.0, (0.044, 0.027, 0.02), flex, True),
    ("little", (-0.031, 0.088, -0.012), (-0.16, 1, 0), 0.0, (0.036, 0.02, 0.018), flex, True),
    # the thumb in opposition: its base at the thenar end of the palm, pointing radially
    # out and 32 deg out of the palm plane (palmar abduction), twisted so that the synergy
    # sweeps its pad in front of the palm against the fingers (pad towards +y, the
    # fingers, and -z, the palm). The earlier thumb (in the palm plane, pointing along
    # (1, 0.7, 0)) swept across the palm with its pad facing -x, so it pushed objects
    # sideways instead of opposing the fingers.
    ("thumb", (0.027, 0.0, -0.012), (1, 0.083, 0.63), -0.82, (0.04, 0.032), [(-0.2, 1.2), (0, 1.3), (0, 1.4)], True),
]
hand(u, fingers, (0.084, 0.024, 0.095), 0.009, False)
u.write()

# ---------------------------------------------------------------- grip force
# Every finger joint's <limit effort> is what the hand plugin's declared fingertip force
# (its data sheet: URDFHand.fingertip_force) gives at that joint's lever arm, so the URDF
# says the same as the plugin to any other tool that reads it (issue 23: it was 10 for
# every joint, ten times the DLR/HIT II's 10 N fingertip force at its proximal joints).
import re  # noqa: E402

import mantra  # noqa: E402

for name in ("wsg50", "kg3", "dlr_hit2", "softhand"):
    hand = mantra.registry.create("hand", name, {})
    effort = dict(zip(hand.joint_names, hand.joint_efforts(), strict=True))
    path = OUT + name + ".urdf"
    text = open(path).read()

    def _set_effort(m, effort=effort):
        block = m.group(0)
        jn = re.search(r'<joint name="([^"]+)"', block).group(1)
        if jn not in effort:
            return block
        return re.sub(r'effort="[^"]*"', f'effort="{effort[jn]:.4g}"', block)

    text = re.sub(r"<joint name=.*?</joint>", _set_effort, text, flags=re.S)
    open(path, "w").write(text)
