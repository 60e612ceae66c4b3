"""The bundled demonstrations lift their object in simulation (pybullet backend)."""

import numpy as np
import pytest

import mantra
from mantra.grasp import bundled_demo, load_demonstration
from mantra.grasp.execution import execute_synthesised_grasp, grasp_trial, squeeze_target

pytest.importorskip("pybullet")

URDF = """<?xml version="1.0"?>
<robot name="obj"><link name="base">
<inertial><mass value="0.1"/>
<inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
<visual><geometry>{g}</geometry></visual><collision><geometry>{g}</geometry></collision>
</link></robot>"""

# the primitive each bundled cloud was sampled from (scripts/make_grasp_demos.py)
OBJECTS = {
    "wsg50_box": ('<box size="0.05 0.07 0.12"/>', 0.06),
    "wsg50_box_wide": ('<box size="0.05 0.07 0.12"/>', 0.06),
    "kg3_cylinder": ('<cylinder radius="0.035" length="0.12"/>', 0.06),
    "dlr_hit2_cylinder": ('<cylinder radius="0.03" length="0.14"/>', 0.07),
    "dlr_hit2_tripod": ('<box size="0.05 0.05 0.05"/>', 0.025),
    "softhand_cylinder": ('<cylinder radius="0.025" length="0.12"/>', 0.06),
    "softhand_box": ('<box size="0.05 0.05 0.10"/>', 0.05),
}
# demonstrations recorded with `mantra grasp record` on a manifest object (issue 24)
RECORDED = {"allegro_tripod": "box_050_050_050", "robotiq_2f85_pinch": "box_050_050_050",
            "jaco_hand_box": "box_050_050_050"}  # the MJCF hand (issue 26)


def test_dlr_hit2_tripod_demo_uses_the_opposed_thumb():
    """The DLR/HIT II precision grasp: the thumb's distal link touches the cube face
    opposite the index and middle fingertips."""
    from mantra.grasp import learn

    model = learn(bundled_demo("dlr_hit2_tripod"), "gmm")
    assert {"thumb_distal", "index_distal", "middle_distal"} <= set(model.contact_models)
    demo = load_demonstration(bundled_demo("dlr_hit2_tripod"))
    hand = mantra.registry.create("hand", "dlr_hit2", {})
    P = hand.link_poses(demo.joints[-1], ["thumb_tip", "index_tip", "middle_tip"])[0]
    from scipy.spatial.transform import Rotation

    w = demo.wrist_poses[-1]
    tips = Rotation.from_quat(w[3:]).apply(P[:, :3]) + w[:3]  # world frame
    # the cube spans x in [-0.025, 0.025]: thumb on one side, the two fingers on the other
    assert np.sign(tips[0, 0]) != np.sign(tips[1, 0]) == np.sign(tips[2, 0])
    assert np.all(np.abs(tips[:, 0]) > 0.02)


def test_every_bundled_demo_has_a_lift_check():
    from mantra.grasp import bundled_demos

    assert set(bundled_demos()) == set(OBJECTS) | set(RECORDED)


@pytest.mark.sim
@pytest.mark.parametrize("name", sorted(RECORDED))
def test_recorded_demo_lifts_its_manifest_object(name):
    """As `mantra grasp record` checked it before writing it, on the one execution path
    of `grasp execute` (reach, close, squeeze, lift, hold)."""
    from mantra.grasp.recording import demonstration_lifts
    from mantra.objects import get_object

    demo = load_demonstration(bundled_demo(name))
    hand = mantra.registry.create("hand", demo.hand, {})
    backend = mantra.registry.create("backend", "pybullet", {})
    try:
        out = demonstration_lifts(backend, get_object(RECORDED[name]), hand, demo)
    finally:
        backend.close()
    assert out.success, out.reason


@pytest.mark.sim
@pytest.mark.parametrize("name", sorted(OBJECTS))
def test_bundled_demo_lifts_its_object(name, tmp_path):
    from mantra.interfaces.backend import ObjectSpec

    demo = load_demonstration(bundled_demo(name))
    hand = mantra.registry.create("hand", demo.hand, {})
    geom, z = OBJECTS[name]
    path = tmp_path / f"{name}.urdf"
    path.write_text(URDF.format(g=geom))
    spec = ObjectSpec(id=name, path=str(path), pose=[0, 0, z, 0, 0, 0, 1], mass=0.1,
                      friction=1.0)
    lim = hand.joint_limits
    # squeeze: close past the demonstrated contact configuration (within the limits)
    q_close = np.clip(demo.joints[-1] + 0.5 * (demo.joints[-1] - demo.joints[0]),
                      lim[:, 0], lim[:, 1])
    backend = mantra.registry.create("backend", "pybullet", {})
    try:
        out = grasp_trial(backend, spec, hand, (demo.wrist_poses[:-1], demo.joints[:-1]),
                                  q_close, lift_height=0.1)
    finally:
        backend.close()
    assert out.success, out.reason
    assert out.lift_height_achieved > 0.05


@pytest.mark.sim
def test_synthesised_wsg50_grasp_lifts_a_novel_box(tmp_path, wsg_model_gmm, wsg50):
    from mantra.geometry.primitives import box_cloud
    from mantra.grasp import as_object_model, synthesize
    from mantra.interfaces.backend import ObjectSpec

    P, N = box_cloud((0.06, 0.05, 0.10), rng=3)
    experts = ["contact_query", "hand_configuration",
               {"name": "collision", "params": {"table_height": 0.0}}]
    best = synthesize(wsg_model_gmm, as_object_model(P, normals=N), wsg50, experts, rng=0)[0]
    path = tmp_path / "box.urdf"
    path.write_text(URDF.format(g='<box size="0.06 0.05 0.10"/>'))
    spec = ObjectSpec(id="box", path=str(path), pose=[0, 0, 0.05, 0, 0, 0, 1], mass=0.1,
                      friction=1.0)
    wps = best.execution_waypoints(reach_only=True)
    traj = (np.stack([w for w, _ in wps]), np.stack([q for _, q in wps]))
    np.testing.assert_allclose(traj[0][0], best.trajectory[0], atol=1e-9)
    backend = mantra.registry.create("backend", "pybullet", {})
    try:  # the synthesised grasp: reach h^t, joints to h^f, squeeze (not the closed hand)
        out = execute_synthesised_grasp(backend, spec, wsg50, best, lift_height=0.1)
    finally:
        backend.close()
    assert out.success, out.reason


@pytest.mark.sim
def test_dlr_hit2_tripod_lifts_the_manifest_cube():
    """The tripod demonstration executed on the manifest's 5 cm cube (box_050_050_050)."""
    from mantra.objects import get_object

    demo = load_demonstration(bundled_demo("dlr_hit2_tripod"))
    hand = mantra.registry.create("hand", "dlr_hit2", {})
    qs = squeeze_target(hand, demo.joints[-1], 0.5)
    backend = mantra.registry.create("backend", "pybullet", {})
    try:
        out = grasp_trial(backend, get_object("box_050_050_050"), hand,
                          (demo.wrist_poses[:-1], demo.joints[:-1]), demo.joints[-1],
                          q_squeeze=qs, lift_height=0.2)
    finally:
        backend.close()
    assert out.success, out.reason
    assert out.lift_height_achieved > 0.15
