"""The SoftHand's adaptive synergy is simulated as one tendon (issue 23): free, the hand
closes along its synergy; with one finger blocked the others still close, and further
than free (the tendon's travel goes to them), which independent joint servos do not do."""

from __future__ import annotations

import numpy as np
import pytest

import mantra
from mantra.interfaces.tendon import TendonDrive


def _softhand(tendon: bool = True):
    base = mantra.registry.get("hand", "softhand")
    return type("SoftHandT", (base,), {"tendon_synergy": "synergy" if tendon else None,
                                       "__module__": base.__module__})()


def test_the_tendon_s_free_posture_is_the_synergy():
    hand = _softhand()
    td = hand.tendon()
    assert isinstance(td, TendonDrive)
    s = hand.synergy_matrix[:, 0]
    assert set(td.index.tolist()) == set(np.flatnonzero(s).tolist())
    for a in (0.3, 1.0):  # springs' equilibrium under T = a T_ref: q = q_open + a s
        target, _ = td.servo(td.q_open + a * s[td.index], td.q_open + a * s[td.index])
        np.testing.assert_allclose(target, td.q_open + a * s[td.index], atol=1e-12)
    # blocked at the grasp posture the proximal joints press with the declared effort
    lever, effort = hand.joint_levers()[td.index], hand.joint_efforts()[td.index]
    flex = np.abs(s[td.index]) >= 0.5 * np.abs(s).max()
    main = flex & (lever >= 0.8 * lever[flex].max())
    net = np.abs(td.radius) * td.t_max - td.stiffness * np.abs(s[td.index])
    assert td.t_max == pytest.approx(np.median((effort[main] + td.stiffness
                                                * np.abs(s[td.index][main]))
                                               / np.abs(td.radius[main])))
    np.testing.assert_allclose(net[main], effort[main], rtol=0.15)
    assert mantra.registry.create("hand", "softhand", {}).tendon() is not None
    assert mantra.registry.create("hand", "dlr_hit2", {}).tendon() is None


def _close(hand, block_index: bool, backend: str = "pybullet"):
    sim = mantra.registry.create("backend", backend, {})
    try:
        sim.reset()
        h = sim.load_hand(hand, [0, 0, 0.5, 0, 0, 0, 1])
        sim.set_hand_configuration(hand.q_open)
        if block_index:  # pin the index finger's proximal phalanx where it is
            import pybullet as pb

            c = sim.client
            link = {pb.getJointInfo(h.body, j, physicsClientId=c)[12].decode(): j
                    for j in range(pb.getNumJoints(h.body, physicsClientId=c))}
            st = pb.getLinkState(h.body, link["index_proximal"], physicsClientId=c)
            pb.createConstraint(h.body, link["index_proximal"], -1, -1, pb.JOINT_FIXED,
                                [0, 0, 0], [0, 0, 0], st[4], [0, 0, 0, 1], st[5],
                                physicsClientId=c)
        q_target = hand.actuation_to_joints(np.array([[0.8]]))[0]
        sim.set_hand_target([0, 0, 0.5, 0, 0, 0, 1], q_target)
        sim.step(480)
        return sim.get_hand_configuration(), q_target
    finally:
        sim.close()


@pytest.mark.sim
def test_with_one_finger_blocked_the_others_close_on():
    hand = _softhand()
    names = hand.joint_names
    free, target = _close(hand, False)
    blocked, _ = _close(hand, True)
    i = names.index("index_proximal_joint")
    assert abs(free[i] - target[i]) < 0.02 and abs(blocked[i]) < 0.02
    others = [names.index(f"{f}_{j}_joint") for f in ("middle", "ring", "little")
              for j in ("proximal", "middle")]
    np.testing.assert_allclose(free[others], target[others], atol=0.03)
    # the blocked finger's tendon travel goes to the others: they close beyond the
    # posture of the same command with every finger free
    assert np.all(blocked[others] > free[others] + 0.03), (blocked[others], free[others])
    # independent servos: the others stop at their targets
    servo_blocked, _ = _close(_softhand(tendon=False), True)
    np.testing.assert_allclose(servo_blocked[others], target[others], atol=0.01)


@pytest.mark.sim
def test_sapien_closes_the_tendon_hand_along_its_synergy():
    pytest.importorskip("sapien")
    hand = _softhand()
    q, target = _close(hand, False, "sapien")
    td = hand.tendon()
    flex = [k for k in td.index if abs(target[k] - hand.q_open[k]) > 0.3]
    # PhysX's drive spring is the ligament (0.5 N m / rad): the fingers' weight sags the
    # proximal joints and the tendon gives that travel to the others (0.1 rad at most)
    np.testing.assert_allclose(q[flex], target[flex], atol=0.1)
