"""Bad URDFs and bad joint vectors raise KinematicsError naming the file/joint and the fix."""

import numpy as np
import pytest

from mantra.errors import KinematicsError, MantraError
from mantra.kinematics import KinematicTree, parse_urdf, parse_urdf_string, resolve_package_uri

GOOD = """<?xml version="1.0"?>
<robot name="two_link">
  <link name="base"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <link name="l1"><collision><geometry>{geom}</geometry></collision></link>
  <link name="l2"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.2 0 0" rpy="0.1 0.2 0.3"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.1" effort="1" velocity="1"/></joint>
</robot>
"""


def urdf(geom='<sphere radius="0.02"/>', lo="-1", hi="1"):
    return GOOD.format(geom=geom, lo=lo, hi=hi)


def write(tmp_path, text, name="robot.urdf"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_good_urdf_parses(tmp_path):
    tree = KinematicTree.from_urdf(str(write(tmp_path, urdf())))
    assert tree.joint_names == ["j1", "j2"] and tree.link_names == ["base", "l1", "l2"]
    assert np.allclose(tree.joint_limits, [[-1, 1], [0, 0.1]])


def test_malformed_xml_names_the_file(tmp_path):
    p = write(tmp_path, urdf().replace("</robot>", "</robt>"))
    with pytest.raises(KinematicsError, match="malformed URDF .*robot.urdf.*XML"):
        parse_urdf(p)


@pytest.mark.parametrize("text, match", [
    ('<robot name="r"></robot>', "no <link>"),
    ('<robat name="r"><link name="a"/></robat>', "expected <robot>"),
    (urdf().replace('type="prismatic"', 'type="floating"'), "joint 'j2'.*unsupported joint type"),
    (urdf().replace('<child link="l2"/>', '<child link="nope"/>'), "undefined link 'nope'"),
    (urdf().replace('<child link="l2"/>', '<child link="l1"/>'), "more than one parent"),
    (urdf().replace('<axis xyz="1 0 0"/>', '<axis xyz="0 0 0"/>'), "axis is zero"),
    (urdf().replace('xyz="0.2 0 0"', 'xyz="0.2 0"'), "expected 3"),
    (urdf(geom='<box size="0 1 1"/>'), "box size must be > 0"),
])
def test_malformed_structure(tmp_path, text, match):
    with pytest.raises(KinematicsError, match=match):
        parse_urdf(write(tmp_path, text))


def test_missing_file():
    with pytest.raises(KinematicsError, match="does not exist"):
        parse_urdf("/no/such/robot.urdf")


def test_missing_mesh_is_an_error_naming_the_link_and_file(tmp_path):
    p = write(tmp_path, urdf(geom='<mesh filename="meshes/finger.stl"/>'))
    with pytest.raises(KinematicsError, match=r"link 'l1'.*meshes/finger.stl.*not found"):
        parse_urdf(p)
    with pytest.warns(UserWarning, match="dropping"):
        model = parse_urdf(p, mesh_policy="warn")
    assert model.link("l1").collisions == []
    assert parse_urdf(p, mesh_policy="ignore").link("l1").collisions == []


def test_package_uri_resolution(tmp_path):
    pkg = tmp_path / "my_robot"
    (pkg / "meshes").mkdir(parents=True)
    (pkg / "meshes" / "finger.stl").write_text("solid x\nendsolid x\n")
    (pkg / "urdf").mkdir()
    p = write(pkg / "urdf", urdf(geom='<mesh filename="package://my_robot/meshes/finger.stl"/>'))
    model = parse_urdf(p)
    assert model.link("l1").collisions[0].filename == str(pkg / "meshes" / "finger.stl")
    other = tmp_path / "elsewhere"
    (other / "meshes").mkdir(parents=True)
    (other / "meshes" / "finger.stl").write_text("solid x\nendsolid x\n")
    got = resolve_package_uri("package://my_robot/meshes/finger.stl", "/",
                              package_dirs={"my_robot": str(other)})
    assert got == str((other / "meshes" / "finger.stl").resolve())


def test_inverted_limits(tmp_path):
    with pytest.raises(KinematicsError, match=r"joint 'j1'.*inverted joint limits.*swap"):
        parse_urdf(write(tmp_path, urdf(lo="1", hi="-1")))


def test_wrong_length_joint_vector(tmp_path):
    tree = KinematicTree(parse_urdf(write(tmp_path, urdf())))
    with pytest.raises(KinematicsError, match=r"shape \(B, 2\).*j1.*got shape \(3,\)"):
        tree.forward_kinematics(np.zeros(3))
    with pytest.raises(KinematicsError, match="shape"):
        tree.forward_kinematics(np.zeros((4, 1)))


def test_nan_joint_names_the_joint(tmp_path):
    tree = KinematicTree(parse_urdf(write(tmp_path, urdf())))
    with pytest.raises(KinematicsError, match="joint 'j2'"):
        tree.forward_kinematics([[0.0, 0.0], [0.0, np.nan]])
    assert issubclass(KinematicsError, MantraError)


def test_unknown_link_and_joint_names(tmp_path):
    tree = KinematicTree(parse_urdf(write(tmp_path, urdf())))
    with pytest.raises(KinematicsError, match="unknown link 'hand'.*base, l1, l2"):
        tree.link_index("hand")
    with pytest.raises(KinematicsError, match="unknown movable joint 'j9'"):
        tree.joint_index("j9")


def test_string_parser_and_mimic(tmp_path):
    text = urdf().replace('<limit lower="0" upper="0.1" effort="1" velocity="1"/></joint>',
                          '<limit lower="0" upper="0.1" effort="1" velocity="1"/>'
                          '<mimic joint="j1" multiplier="0.5" offset="0.01"/></joint>')
    model = parse_urdf_string(text)
    j2 = [j for j in model.joints if j.name == "j2"][0]
    assert (j2.mimic_joint, j2.mimic_multiplier, j2.mimic_offset) == ("j1", 0.5, 0.01)
    with pytest.raises(KinematicsError, match="mimics unknown joint"):
        parse_urdf_string(text.replace('mimic joint="j1"', 'mimic joint="jx"'))
