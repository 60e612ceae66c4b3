"""The geometry reader builds on the one URDF parser (mantra.kinematics.urdf)."""

import numpy as np
import pytest

from mantra.errors import BackendError
from mantra.kinematics.urdf import Geometry, parse_urdf, parse_urdf_string, write_urdf
from mantra.kinematics.urdf_geometry import link_meshes, read_urdf_geometry, shape_mesh

CUBE_OBJ = """o cube
v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
f 1 3 2
f 1 2 4
f 1 4 3
f 2 3 4
"""

ROBOT = """<?xml version="1.0"?>
<robot name="r">
  <link name="base">
    <inertial><origin xyz="0.01 0.02 0.03"/><mass value="0.4"/></inertial>
    <visual><origin xyz="0 0 0.1"/><geometry>
      <mesh filename="package://mypkg/meshes/t.obj" scale="0.5"/></geometry></visual>
    <collision><origin xyz="0 0 0.1"/><geometry><box size="0.1 0.2 0.3"/></geometry></collision>
  </link>
  <link name="finger">
    <collision><geometry><capsule radius="0.01" length="0.04"/></geometry></collision>
  </link>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="finger"/>
    <origin xyz="0.1 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.04"/></joint>
</robot>
"""


@pytest.fixture
def robot(tmp_path):
    pkg = tmp_path / "mypkg"
    (pkg / "meshes").mkdir(parents=True)
    (pkg / "meshes" / "t.obj").write_text(CUBE_OBJ)
    (pkg / "urdf").mkdir()
    p = pkg / "urdf" / "r.urdf"
    p.write_text(ROBOT)
    return p


def test_kinematics_parser_reads_visuals_and_inertial_on_request(robot):
    plain = parse_urdf(robot)
    assert plain.link("base").visuals == []  # the kinematic model does not need them
    model = parse_urdf(robot, visuals=True)
    base = model.link("base")
    assert model.root == "base"
    assert base.mass == 0.4 and base.com == (0.01, 0.02, 0.03)
    (vis,) = base.visuals
    assert vis.kind == "mesh" and vis.scale == (0.5, 0.5, 0.5)  # one value: uniform scale
    assert vis.filename == str((robot.parent.parent / "meshes" / "t.obj").resolve())
    again = parse_urdf_string(write_urdf(model), str(robot), visuals=True)
    assert again.link("base").mass == 0.4 and again.link("base").com == base.com
    assert [g.kind for g in again.link("base").visuals] == ["mesh"]


def test_read_urdf_geometry_scales_the_parsed_model(robot):
    g = read_urdf_geometry(robot, scale=2.0)
    assert g.root == "base" and list(g.links) == ["base", "finger"]
    base = g.links["base"]
    (box,) = base.collisions
    assert box.size == pytest.approx((0.2, 0.4, 0.6))
    assert box.origin[2, 3] == pytest.approx(0.2)
    assert base.visuals[0].scale == pytest.approx((1.0, 1.0, 1.0))
    assert base.com == pytest.approx((0.02, 0.04, 0.06)) and base.mass == 0.4
    (slide,) = g.movable_joints
    assert (slide.lower, slide.upper) == pytest.approx((0.0, 0.08))
    meshes = link_meshes(g)
    assert set(meshes) == {"base", "finger"}
    V, _ = meshes["base"]  # the visual mesh: unit tetrahedron, scale 1, lifted 0.2
    np.testing.assert_allclose(V.min(0), [0, 0, 0.2], atol=1e-12)
    np.testing.assert_allclose(V.max(0), [1, 1, 1.2], atol=1e-12)


def test_capsule_mesh():
    V, F = shape_mesh(Geometry("capsule", np.eye(4), radius=0.01, length=0.04))
    assert len(F) > 0
    np.testing.assert_allclose(V.max(0), [0.01, 0.01, 0.03], atol=1e-3)


@pytest.mark.parametrize("text, match", [
    ('<robot name="r"><link name="a"><visual><geometry><mesh filename="nope.obj"/>'
     "</geometry></visual></link></robot>", "nope.obj.*not found"),
    ('<model name="r"/>', "root element is <model>"),
    ("<robot", "XML"),
])
def test_bad_files_are_backend_errors(tmp_path, text, match):
    p = tmp_path / "bad.urdf"
    p.write_text(text)
    with pytest.raises(BackendError, match=match):
        read_urdf_geometry(p)


def test_missing_file_is_a_backend_error(tmp_path):
    with pytest.raises(BackendError, match="does not exist"):
        read_urdf_geometry(tmp_path / "none.urdf")
