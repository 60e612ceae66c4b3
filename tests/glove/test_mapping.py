"""Glove mapping: normalisation, eq. 5.22-5.24 on known readings, bad readings."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mantra
from mantra.errors import KinematicsError, ValidationError
from mantra.glove.mapping import (
    FINGERS,
    GloveRangeWarning,
    StuckSensorDetector,
    check_readings,
    normalise,
    raw_angle,
    softhand_joint_map,
)

HAND = mantra.registry.get("hand", "softhand")()
OPEN, CLOSED = np.full(5, 1.0), np.full(5, 2.0)


def q_of(z, targets="limits"):
    off, M = softhand_joint_map(HAND.joint_names, HAND.joint_limits, targets,
                                HAND.actuation_to_joints(np.zeros((1, 1)))[0],
                                HAND.actuation_to_joints(np.ones((1, 1)))[0])
    return off + np.asarray(z, float) @ M.T


def j(name):
    return HAND.joint_names.index(name)


def test_known_readings_map_to_eq_5_22_and_5_23():
    z = normalise(np.full((1, 5), 1.5), OPEN, CLOSED)
    assert np.allclose(z, 0.5)
    q = q_of(z)[0]
    # eq. 5.22: shared flexion a_flx z with a_flx = the smallest upper limit (1.4 rad)
    for f in ("little", "ring", "middle", "index"):
        for s in ("proximal", "middle", "distal"):
            assert q[j(f"{f}_{s}_joint")] == pytest.approx(0.7)
        assert q[j(f"{f}_abduction_joint")] == pytest.approx(0.0)  # a_abd = 0, centred
    # eq. 5.23: b_abd = 1.2 (upper limit), b_flx = min(1.3, 1.4)
    assert q[j("thumb_abduction_joint")] == pytest.approx(0.6)
    assert q[j("thumb_middle_joint")] == pytest.approx(0.65)
    assert q[j("thumb_distal_joint")] == pytest.approx(0.65)
    lo, hi = HAND.joint_limits.T
    q1 = q_of(np.ones((1, 5)))[0]
    assert np.all(q1 >= lo - 1e-12) and np.all(q1 <= hi + 1e-12)


def test_channel_order_is_pinky_to_thumb():
    assert FINGERS == ("little", "ring", "middle", "index", "thumb")
    z = np.zeros((1, 5))
    z[0, 0] = 1.0  # the pinky's sensor only
    q = q_of(z)[0]
    moved = {HAND.joint_names[i] for i in np.flatnonzero(np.abs(q) > 1e-12)}
    assert moved == {"little_proximal_joint", "little_middle_joint", "little_distal_joint"}


def test_synergy_targets_reach_the_open_and_closed_configurations():
    q_open = HAND.actuation_to_joints(np.zeros((1, 1)))[0]
    q_closed = HAND.actuation_to_joints(np.ones((1, 1)))[0]
    assert np.allclose(q_of(np.zeros((1, 5)), "synergy")[0], q_open)
    assert np.allclose(q_of(np.ones((1, 5)), "synergy")[0], q_closed)


def test_reversed_divider_polarity():
    z = normalise(np.array([[1.75] * 5]), CLOSED, OPEN)  # voltage falls as it bends
    assert np.allclose(z, 0.25)


def test_raw_angle_eq_5_24():
    th = raw_angle(np.array([1.0, 1.25, 2.0]), 1.0, 2.0, 90.0)
    assert np.allclose(th, [0.0, 22.5, 90.0])


def test_out_of_range_raises_naming_the_finger():
    V = np.full((1, 5), 1.5)
    V[0, 3] = 2.5  # index
    with pytest.raises(ValidationError, match="index"):
        normalise(V, OPEN, CLOSED)


def test_out_of_range_warns_with_its_category_and_clips():
    V = np.full((1, 5), 1.5)
    V[0, 4] = 0.5
    with pytest.warns(GloveRangeWarning, match="thumb"):
        z = normalise(V, OPEN, CLOSED, on_out_of_range="warn")
    assert z[0, 4] == 0.0


def test_noise_within_tolerance_is_clipped_without_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        z = normalise(np.full((1, 5), 2.01), OPEN, CLOSED, tolerance=0.02)
    assert np.allclose(z, 1.0)


def test_coinciding_open_and_closed_readings_are_rejected():
    closed = CLOSED.copy()
    closed[1] = 1.0  # ring: open == closed
    with pytest.raises(ValidationError, match="ring"):
        normalise(np.full((1, 5), 1.0), OPEN, closed)


@pytest.mark.parametrize("V", [np.full((2, 4), 1.0), np.array([[1, 1, np.nan, 1, 1.0]]),
                               np.array([[1, 1, 1, np.inf, 1.0]])])
def test_bad_readings(V):
    with pytest.raises(ValidationError):
        check_readings(V)


def test_stuck_sensor_detected_and_live_one_not():
    rng = np.random.default_rng(0)
    det = StuckSensorDetector(window=20)
    V = 1.0 + 0.01 * rng.normal(size=(30, 5))
    V[:, 2] = 1.234  # middle finger frozen
    with pytest.warns(Warning) as rec:
        stuck = det.update(V)
    assert stuck == ["middle"]
    assert [type(w.message).__name__ for w in rec] == ["StuckSensorWarning"]
    assert "middle" in str(rec[0].message)


def test_joint_map_needs_the_softhand():
    wsg = mantra.registry.get("hand", "wsg50")()
    with pytest.raises(KinematicsError, match="softhand"):
        softhand_joint_map(wsg.joint_names, wsg.joint_limits)


@settings(max_examples=50, deadline=None)
@given(vo=st.floats(0.1, 4.0), span=st.floats(0.05, 1.0), frac=st.floats(0.0, 1.0),
       flip=st.booleans())
def test_normalise_inverts_the_linear_map(vo, span, frac, flip):
    v_open, v_closed = (vo + span, vo) if flip else (vo, vo + span)
    V = np.full((1, 5), v_open + frac * (v_closed - v_open))
    z = normalise(V, np.full(5, v_open), np.full(5, v_closed))
    assert np.allclose(z, frac, atol=1e-9)
    q = q_of(z)[0]
    lo, hi = HAND.joint_limits.T
    assert np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9)
