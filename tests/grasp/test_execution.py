"""Execution runs the synthesised grasp: the joint targets the engine receives are the
synthesised pre-grasp h^t, the synthesised grasp h^f and the squeeze beyond it (recorded
in the backend, for every built-in hand); the success criterion of section 5.6."""

import numpy as np
import pytest

import mantra
from mantra.grasp.execution import failure_reason, squeeze_target

#: a bundled demonstration and a manifest object per built-in hand
CASES = {"wsg50": ("wsg50_box", "box_050_050_050"),
         "kg3": ("kg3_cylinder", "cylinder_030_090"),
         "dlr_hit2": ("dlr_hit2_cylinder", "cylinder_030_090"),
         "softhand": ("softhand_box", "box_050_050_050"),
         "allegro": ("allegro_tripod", "box_050_050_050"),
         "robotiq_2f85": ("robotiq_2f85_pinch", "box_050_050_050"),
         "jaco_hand": ("jaco_hand_box", "box_050_050_050")}


def test_every_builtin_hand_is_covered():
    assert set(CASES) == set(mantra.registry.names("hand"))


def test_success_is_lifted_and_held():
    assert failure_reason(0.2, 0.2, n_closed=0, n_end=3) == ""  # no contact right after closing
    assert failure_reason(0.1, 0.2, n_closed=5, n_end=1) == ""  # half the lift
    assert "rose only" in failure_reason(0.09, 0.2, 5, 2)
    assert "did not touch the hand" in failure_reason(0.2, 0.2, 5, 0)
    assert "slipped out" in failure_reason(0.01, 0.2, 5, 0)
    assert "never held" in failure_reason(0.0, 0.2, 0, 0)
    assert "fell off the table" in failure_reason(-19.0, 0.2, 3, 0)


def test_squeeze_follows_the_hands_closing_direction():
    hand = mantra.registry.create("hand", "dlr_hit2", {})
    hf = hand.actuation_to_joints(np.full(hand.n_actuated, 0.3))[0]
    qs = squeeze_target(hand, hf, 0.5)
    d = hand.grasp_configuration() - hand.pregrasp_configuration()
    np.testing.assert_allclose(qs, hf + 0.5 * d)
    assert hand.coupling_residual(qs)[0] < 1e-12
    np.testing.assert_array_equal(squeeze_target(hand, hf, 0.0), hf)


@pytest.mark.sim
@pytest.mark.parametrize("hand_name", sorted(CASES))
def test_engine_receives_the_synthesised_joints(hand_name, monkeypatch):
    pytest.importorskip("pybullet")
    from mantra.eval.grasp_trial import run_grasp_trial

    backend_cls = type(mantra.registry.create("backend", "pybullet", {}))
    sent: list[np.ndarray] = []
    original, load = backend_cls._apply_q_target, backend_cls.load_hand

    def record(self, q):
        sent.append(np.array(q, dtype=float))
        original(self, q)

    def load_hand(self, *args, **kwargs):  # the execution starts once the hand is loaded
        out = load(self, *args, **kwargs)
        sent.clear()
        return out

    monkeypatch.setattr(backend_cls, "_apply_q_target", record)
    monkeypatch.setattr(backend_cls, "load_hand", load_hand)
    demo, obj = CASES[hand_name]
    res = run_grasp_trial(obj, hand=hand_name, demonstration=demo, seed=1, noise=False,
                          n_candidates=40, n_iterations=10, hold_s=0.2, lift_height=0.05)
    hand = mantra.registry.create("hand", hand_name, {})
    best = res.best
    assert best is not None and sent
    # h^f is the synthesised grasp, not the fully closed hand the old execution sent
    assert not np.allclose(best.joints, hand.grasp_configuration())
    hf = np.asarray(best.joints)
    qs = np.clip(hf + hand.grasp_configuration() - hand.pregrasp_configuration(),
                 hand.joint_limits[:, 0], hand.joint_limits[:, 1])
    S = np.stack(sent)
    np.testing.assert_allclose(S[0], best.pregrasp_joints, atol=1e-12)  # placed at h^t
    at_hf = np.nonzero(np.all(np.abs(S - hf) < 1e-12, axis=1))[0]
    assert len(at_hf), "the synthesised h^f was never sent to the engine"
    k = at_hf[0]
    # before h^f: on the segment h^t -> h^f; after: on h^f -> squeeze, then the squeeze
    for part, (a, b) in ((S[:k + 1], (best.pregrasp_joints, hf)), (S[k:], (hf, qs))):
        d = b - a
        if np.linalg.norm(d) < 1e-12:
            np.testing.assert_allclose(part, np.broadcast_to(a, part.shape), atol=1e-12)
            continue
        s = (part - a) @ d / (d @ d)
        np.testing.assert_allclose(part, a + s[:, None] * d, atol=1e-9)
        assert np.all((s > -1e-9) & (s < 1 + 1e-9))
    np.testing.assert_allclose(S[-1], qs, atol=1e-12)  # lift and hold: the squeeze
