"""Kinematics benchmark: batched FK vs a pybullet loop; batched IK on the KUKA iiwa.

Metrics
-------
fk_batch_per_config_s : float
    Batched FK of all links of ``dlr_hit2``, per configuration (10,000 configurations in
    slices of 2,000, see below).
pybullet_fk_per_config_s : float
    The same configurations through pybullet ``resetJointState`` + ``getLinkState``
    (``computeForwardKinematics=1``) in a loop, per configuration. Both sides are timed
    identically: five rounds, each timing ours and the peer once on the same slice of
    2,000 configurations; each reports its best round (best-of-5 on the same data).
fk_speedup : float
    ``pybullet_fk_per_config_s / fk_batch_per_config_s``.
fk_max_abs_diff : float
    Largest position difference between the two (metres), a correctness guard.
pybullet_batched_fk_per_config_s, fk_speedup_vs_batched_pybullet : float
    The same against pybullet's fastest per-configuration path (one
    ``resetJointStatesMultiDof`` + one ``getLinkStates`` call), for a fair picture.
ik_1000_s : float
    Batched damped least-squares IK (Alg. 4) for 1,000 reachable iiwa wrist targets
    (FK of random configurations), from the default start with random restarts.
ik_success_rate : float
    Fraction of those targets reached (1 mm, 0.01 rad).
pybullet_ik_1000_s, pybullet_ik_success_rate : float
    The peer: pybullet's ``calculateInverseKinematics`` for the same targets, one target
    at a time (up to 20 calls each, see :func:`_pybullet_ik`), same success test; both
    timed best-of-3 (best-of-1 with ``quick``).
"""

from __future__ import annotations

import time

import numpy as np

import mantra
from mantra.bench import best_time
from mantra.geometry.so3 import quat_to_matrix, rotation_error
from mantra.kinematics.arm import Arm
from mantra.kinematics.pybullet_oracle import PybulletFK


def _pybullet_batched_loop(oracle, q: np.ndarray) -> None:
    """pybullet's fastest per-configuration path: one resetJointStatesMultiDof + one getLinkStates."""
    import pybullet as pb

    ids = [lid for lid in oracle.link_ids if lid >= 0]
    for row in q:
        pb.resetJointStatesMultiDof(oracle.body, oracle.joint_ids, [[float(v)] for v in row],
                                    physicsClientId=oracle.client)
        pb.getLinkStates(oracle.body, ids, computeForwardKinematics=1,
                         physicsClientId=oracle.client)


def _pybullet_ik_pass(oracle, targets: np.ndarray, sols: np.ndarray) -> None:
    """One pass of pybullet IK over ``targets`` (see :func:`_pybullet_ik`), into ``sols``."""
    import pybullet as pb

    ee, c, body = oracle.link_ids[0], oracle.client, oracle.body
    n = sols.shape[1]
    for i, x in enumerate(targets):
        pos, orn = x[:3].tolist(), x[3:].tolist()
        for jid in oracle.joint_ids:
            pb.resetJointState(body, jid, 0.0, physicsClientId=c)
        for _ in range(20):
            sol = pb.calculateInverseKinematics(body, ee, pos, orn, maxNumIterations=100,
                                                residualThreshold=1e-6, physicsClientId=c)
            for jid, v in zip(oracle.joint_ids, sol, strict=False):
                pb.resetJointState(body, jid, v, physicsClientId=c)
            st = pb.getLinkState(body, ee, computeForwardKinematics=1, physicsClientId=c)
            if np.linalg.norm(np.subtract(st[4], pos)) < 1e-4:
                break
        sols[i] = sol[:n]


def _pybullet_ik(arm, targets: np.ndarray, repeat: int = 1) -> tuple[float, float]:
    """pybullet's IK per target: (best-of-``repeat`` seconds, success rate).

    One ``calculateInverseKinematics`` call rarely converges (about 30% here), so the peer
    is the usual pattern: up to 20 calls, writing each solution back into the joints, until
    the link is within tolerance (checked with ``getLinkState``). pybullet ignores joint
    limits outside its null-space mode (which converges far worse), so a solution outside
    the limits counts as a failure.
    """
    with PybulletFK(arm.urdf_path, arm.joint_names, [arm.flange_link]) as oracle:
        sols = np.empty((len(targets), arm.n_joints))
        elapsed = float("inf")
        for _ in range(repeat):
            t0 = time.perf_counter()
            _pybullet_ik_pass(oracle, targets, sols)
            elapsed = min(elapsed, time.perf_counter() - t0)
    W = arm.wrist_pose(sols)
    pe = np.linalg.norm(W[:, :3] - targets[:, :3], axis=1)
    re = np.linalg.norm(rotation_error(quat_to_matrix(targets[:, 3:]), quat_to_matrix(W[:, 3:])), axis=1)
    lim = arm.joint_limits
    inside = np.all((sols >= lim[:, 0]) & (sols <= lim[:, 1]), axis=1)
    return elapsed, float(np.mean((pe < 1e-3) & (re < 1e-2) & inside))


def run(quick: bool = False) -> dict[str, float]:
    hand = mantra.registry.get("hand", "dlr_hit2")()
    n_fk = 500 if quick else 10_000
    q = hand.sample_configurations(n_fk, np.random.default_rng(0))
    hand.forward_kinematics(q[:10])  # build the tree outside the timing
    # interleaved rounds: both sides see the same machine load (shared 2-core machines);
    # each round times our FK and pybullet's once on the same slice: same data, same
    # repeat count, best round for both
    rounds = 1 if quick else 5
    per_round = 50 if quick else n_fk // rounds
    t_batch = t_pb = t_pb_batched = float("inf")
    with PybulletFK(hand.urdf_path, hand.joint_names, hand.link_names) as oracle:
        for r in range(rounds):
            qp = q[r * per_round:(r + 1) * per_round]
            t_batch = min(t_batch, best_time(lambda qp=qp: hand.forward_kinematics(qp),
                                             repeat=1) / len(qp))
            t_pb = min(t_pb, best_time(lambda qp=qp: oracle.link_poses(qp), repeat=1) / len(qp))
            t_pb_batched = min(t_pb_batched, best_time(
                lambda qp=qp: _pybullet_batched_loop(oracle, qp), repeat=1) / len(qp))
        ref = oracle.link_poses(q[:50])
    diff = float(np.abs(hand.forward_kinematics(q[:50])[..., :3] - ref[..., :3]).max())
    fk_batch, fk_pb = t_batch, t_pb

    arm = Arm.from_pybullet_data("kuka_iiwa")
    n_ik = 100 if quick else 1000
    targets = arm.wrist_pose(arm.tree.sample_configurations(n_ik, np.random.default_rng(1)))
    result = {}

    def ik() -> None:
        result["r"] = arm.inverse_kinematics(targets, rng=2)

    ik_repeat = 1 if quick else 3  # the same for both sides
    t_ik = best_time(ik, repeat=ik_repeat)
    t_pb_ik, pb_ik_rate = _pybullet_ik(arm, targets, repeat=ik_repeat)
    return {
        "fk_batch_per_config_s": fk_batch,
        "pybullet_fk_per_config_s": fk_pb,
        "fk_speedup": fk_pb / fk_batch,
        "fk_max_abs_diff": diff,
        "pybullet_batched_fk_per_config_s": t_pb_batched,
        "fk_speedup_vs_batched_pybullet": t_pb_batched / fk_batch,
        "ik_1000_s": t_ik * (1000 / n_ik),
        "ik_success_rate": float(result["r"].success.mean()),
        "pybullet_ik_1000_s": t_pb_ik * (1000 / n_ik),
        "pybullet_ik_success_rate": pb_ik_rate,
    }
