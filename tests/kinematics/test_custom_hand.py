"""The URDFHand template works for a third-party hand: package:// meshes, synergies, checks."""

import os
import shutil

import numpy as np
import pytest

from mantra.errors import KinematicsError
from mantra.interfaces.hand import URDFHand
from mantra.testing.hand_checks import (
    check_hand_batch_consistency,
    check_hand_names,
    check_hand_rejects_bad_input,
    check_hand_synergy_within_limits,
    check_hand_urdf_round_trip,
)

URDF = """<?xml version="1.0"?>
<robot name="pinch">
  <link name="base"><collision><geometry><box size="0.06 0.04 0.02"/></geometry></collision></link>
  <link name="palm"/>
  <link name="finger"><collision><origin xyz="0 0 0.02"/>
    <geometry><mesh filename="package://pinch_description/meshes/cube.obj" scale="0.01 0.01 0.04"/></geometry>
  </collision></link>
  <joint name="palm_joint" type="fixed"><parent link="base"/><child link="palm"/>
    <origin xyz="0 0 0.01"/></joint>
  <joint name="finger_joint" type="revolute"><parent link="palm"/><child link="finger"/>
    <origin xyz="0.02 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="1.2" effort="1" velocity="1"/>
  </joint>
</robot>
"""


@pytest.fixture()
def hand_cls(tmp_path):
    import pybullet_data

    pkg = tmp_path / "somewhere" / "pinch_description"
    (pkg / "meshes").mkdir(parents=True)
    shutil.copy(os.path.join(pybullet_data.getDataPath(), "cube.obj"), pkg / "meshes" / "cube.obj")
    path = tmp_path / "pinch.urdf"
    path.write_text(URDF)

    class PinchHand(URDFHand):
        """A one-finger test hand."""

        name = "pinch_test"
        urdf_file = str(path)
        package_dirs = {"pinch_description": str(pkg)}
        palm_link = "palm"
        contact_links = ("finger",)
        doa_names = ("close",)
        synergies = {"close": {"finger_joint": 1.0}}

    return PinchHand


def test_third_party_hand_uses_the_template(hand_cls):
    hand = hand_cls()
    assert hand.joint_names == ["finger_joint"] and hand.n_actuated == 1
    geom = hand.collision_geometry("finger")[0]
    assert geom.kind == "mesh" and geom.filename.endswith("pinch_description/meshes/cube.obj")
    p, n = hand.sample_link_surface("finger", 100, 0)
    # the unit cube scaled to 1 x 1 x 4 cm and lifted by 2 cm
    assert np.all(np.abs(p[:, :2]) <= 0.005 + 1e-9) and np.all((p[:, 2] >= 0) & (p[:, 2] <= 0.04 + 1e-9))
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0)
    for check in (check_hand_names, check_hand_batch_consistency, check_hand_rejects_bad_input,
                  check_hand_synergy_within_limits, check_hand_urdf_round_trip):
        check(hand_cls)


def test_missing_package_mesh_is_reported(hand_cls):
    class Broken(hand_cls):
        """Broken package path."""

        package_dirs = {"pinch_description": "/nowhere"}

    with pytest.raises(KinematicsError, match="package://pinch_description/meshes/cube.obj"):
        Broken().forward_kinematics([0.0])
