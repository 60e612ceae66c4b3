"""MJCF hands (issue 26): the MJCF -> URDF conversion of ``mantra.kinematics.mjcf``, checked
against MuJoCo's own forward kinematics of the MJCF, and its refusals."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")

import mujoco  # noqa: E402

from mantra.errors import KinematicsError  # noqa: E402
from mantra.geometry.se3 import to_matrix  # noqa: E402
from mantra.interfaces.hand import URDFHand  # noqa: E402
from mantra.kinematics.mjcf import mjcf_to_urdf  # noqa: E402
from mantra.kinematics.tree import KinematicTree  # noqa: E402
from mantra.kinematics.urdf import parse_urdf  # noqa: E402
from mantra.kinematics.urdf_geometry import link_meshes, read_urdf_geometry  # noqa: E402

# defaults with a childclass, euler angles in degrees, a joint anchor off the body origin,
# a slide joint, a fixed body, a capsule from fromto and an ellipsoid
HAND = """<mujoco model="toy">
  <compiler angle="degree"/>
  <default>
    <joint type="hinge" range="0 90"/>
    <default class="finger"><geom type="capsule" size="0.008" contype="1"/></default>
  </default>
  <worldbody>
    <body name="base" pos="0.3 0.1 0.5" euler="10 20 30">
      <freejoint/>
      <geom type="box" size="0.04 0.03 0.01" mass="0.3"/>
      <body name="proximal" pos="0.02 0 0.01" euler="0 -30 0" childclass="finger">
        <joint name="j1" pos="0 0 0.01" axis="0 1 0"/>
        <geom fromto="0 0 0 0 0 0.05" mass="0.02"/>
        <body name="distal" pos="0 0 0.05">
          <joint name="j2" axis="0 1 0"/>
          <geom type="ellipsoid" size="0.01 0.008 0.02" mass="0.01"/>
          <body name="tip" pos="0 0 0.03"><geom type="sphere" size="0.008" mass="0.005"/></body>
        </body>
      </body>
      <body name="slider" pos="-0.02 0 0.01">
        <joint name="s" type="slide" axis="1 0 0" range="-0.02 0"/>
        <geom type="box" size="0.005 0.02 0.02" mass="0.02" contype="0" conaffinity="0"/>
        <geom type="box" size="0.004 0.019 0.019" mass="0.001"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.fixture
def toy(tmp_path):
    p = tmp_path / "toy.xml"
    p.write_text(HAND)
    return p


def _mujoco_link_poses(m, d, names):
    """MuJoCo's body frames (in the base body's frame), moved to each joint's anchor."""
    base = 1
    R0 = d.xmat[base].reshape(3, 3)
    out = []
    for n in names:
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n)
        R = d.xmat[b].reshape(3, 3)
        p = d.xpos[b] + (R @ m.jnt_pos[m.body_jntadr[b]] if m.body_jntnum[b] and b != base else 0)
        out.append((R0.T @ (p - d.xpos[base]), R0.T @ R))
    return out


def test_fk_of_the_converted_urdf_is_mujocos(toy, tmp_path):
    urdf = mjcf_to_urdf(toy, cache_dir=tmp_path / "cache")
    tree = KinematicTree(parse_urdf(urdf))
    m = mujoco.MjModel.from_xml_path(str(toy))
    d = mujoco.MjData(m)
    assert sorted(tree.joint_names) == ["j1", "j2", "s"]
    lim = dict(zip(tree.joint_names, tree.joint_limits.tolist(), strict=True))
    assert lim["j1"] == pytest.approx([0.0, np.pi / 2])  # degrees read as MuJoCo reads them
    assert lim["s"] == pytest.approx([-0.02, 0.0])
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = {"j1": rng.uniform(0, 1.5), "j2": rng.uniform(0, 1.5), "s": rng.uniform(-0.02, 0)}
        for name, v in q.items():
            d.qpos[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)]] = v
        mujoco.mj_kinematics(m, d)
        fk = tree.forward_kinematics(np.array([[q[n] for n in tree.joint_names]]))[0]
        links = ["proximal", "distal", "tip", "slider"]
        for name, (p, R) in zip(links, _mujoco_link_poses(m, d, links), strict=True):
            T = to_matrix(fk[tree.link_index(name)])
            np.testing.assert_allclose(T[:3, 3], p, atol=1e-7, err_msg=name)
            np.testing.assert_allclose(T[:3, :3], R, atol=1e-7, err_msg=name)


def test_geometry_and_inertials_are_mujocos(toy, tmp_path):
    urdf = mjcf_to_urdf(toy, cache_dir=tmp_path / "cache")
    geom = read_urdf_geometry(urdf)
    kinds = {n: sorted(s.kind for s in lk.collisions) for n, lk in geom.links.items()}
    # the ellipsoid becomes a mesh; the slider's visual-only box is no collision
    assert kinds == {"base": ["box"], "proximal": ["capsule"], "distal": ["mesh"],
                     "tip": ["sphere"], "slider": ["box"]}
    assert len(geom.links["slider"].visuals) == 2
    # the capsule from fromto sits along z between the anchor-moved ends
    cap = geom.links["proximal"].collisions[0]
    assert cap.radius == pytest.approx(0.008) and cap.length == pytest.approx(0.05)
    assert cap.origin[2, 3] == pytest.approx(0.025 - 0.01)  # the joint anchor is 1 cm up
    m = mujoco.MjModel.from_xml_path(str(toy))
    masses = {lk.name: lk.mass for lk in parse_urdf(urdf).links}
    for n in ("base", "proximal", "distal", "tip", "slider"):
        assert masses[n] == pytest.approx(m.body(n).mass[0])
    V, _ = link_meshes(geom, collision=True)["distal"]
    np.testing.assert_allclose(np.ptp(V, axis=0), [0.02, 0.016, 0.04], rtol=0.05)


def test_conversion_is_cached_and_follows_the_file(toy, tmp_path):
    a = mjcf_to_urdf(toy, cache_dir=tmp_path / "cache")
    assert mjcf_to_urdf(toy, cache_dir=tmp_path / "cache") == a
    toy.write_text(HAND.replace('range="-0.02 0"', 'range="-0.03 0"'))
    b = mjcf_to_urdf(toy, cache_dir=tmp_path / "cache")
    assert b != a and 'lower="-0.03"' in b.read_text()


@pytest.mark.parametrize("edit, needle", [
    (lambda t: t.replace("</worldbody>", '<body name="other"><geom size="0.01"/></body>'
                                         "</worldbody>"), "2 top-level bodies"),
    (lambda t: t.replace('<joint name="j2" axis="0 1 0"/>', '<joint name="j2" type="ball"/>'),
     "at most one hinge or slide joint"),
    (lambda t: t.replace('range="-0.02 0"', 'limited="false"'), "has no range"),
    (lambda t: t.replace("<geom", "<gem", 1), "MuJoCo cannot compile"),
])
def test_what_cannot_be_converted_is_refused_with_the_reason(tmp_path, edit, needle):
    p = tmp_path / "bad.xml"
    p.write_text(edit(HAND))
    with pytest.raises(KinematicsError, match=needle):
        mjcf_to_urdf(p, cache_dir=tmp_path / "cache")


def test_a_missing_mjcf_names_the_declaration(tmp_path):
    with pytest.raises(KinematicsError, match="does not exist; fix the hand's mjcf_file"):
        mjcf_to_urdf(tmp_path / "nope.xml")


def test_a_hand_class_declares_one_file_only(toy):
    class Both(URDFHand):
        """Both files."""

        name = "both_files"
        urdf_file = "x.urdf"
        mjcf_file = str(toy)

    with pytest.raises(KinematicsError, match="sets both urdf_file"):
        _ = Both().urdf_path

    class Toy(URDFHand):
        """The toy MJCF as a hand."""

        name = "toy_mjcf"
        mjcf_file = str(toy)

    hand = Toy()
    assert hand.source_mjcf_path == str(Path(toy).resolve())
    assert hand.urdf_path.endswith("toy.urdf") and sorted(hand.joint_names) == ["j1", "j2", "s"]


def test_the_toy_xml_is_a_file_mujoco_reads():
    assert mujoco.MjModel.from_xml_string(HAND).nbody == 6
