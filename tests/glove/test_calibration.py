"""Calibration estimators: two poses, eq. 5.25 least squares, save/load without pickle."""

import json

import numpy as np
import pytest

from mantra.errors import ModelFileError, NotFittedError, ValidationError
from mantra.glove.calibration import LinearCalibration, TwoPoseCalibration


def poses(seed=0, n=50):
    g = np.random.default_rng(seed)
    vo = np.array([0.9, 0.8, 0.7, 0.75, 1.0])
    vc = vo + np.array([0.3, 0.25, 0.2, 0.22, 0.28])
    return vo + 0.002 * g.normal(size=(n, 5)), vc + 0.002 * g.normal(size=(n, 5)), vo, vc


def test_linear_calibration_recovers_a_known_line():
    g = np.random.default_rng(1)
    raw = g.uniform(0, 90, size=500)
    true = 0.93 * raw + 2.5
    cal = LinearCalibration()
    assert cal.fit(raw, true) is cal
    assert cal.coef_[0] == pytest.approx(0.93, abs=1e-10)
    assert cal.intercept_[0] == pytest.approx(2.5, abs=1e-8)
    noisy = LinearCalibration().fit(raw, true + g.normal(0, 1.0, size=raw.size))
    assert noisy.coef_[0] == pytest.approx(0.93, abs=0.01)
    assert noisy.intercept_[0] == pytest.approx(2.5, abs=0.3)
    assert noisy.residual_sd_[0] == pytest.approx(1.0, abs=0.1)
    assert np.allclose(cal.predict(raw), true)


def test_linear_calibration_per_channel():
    raw = np.tile(np.linspace(0, 90, 50)[:, None], (1, 2))
    true = np.column_stack([raw[:, 0] * 1.1, raw[:, 1] - 3.0])
    cal = LinearCalibration().fit(raw, true)
    assert np.allclose(cal.coef_, [1.1, 1.0]) and np.allclose(cal.intercept_, [0.0, -3.0])
    assert cal.predict(raw).shape == (50, 2)


def test_not_fitted_errors():
    with pytest.raises(NotFittedError):
        LinearCalibration().predict([1.0, 2.0])
    with pytest.raises(NotFittedError):
        TwoPoseCalibration().transform(np.ones((1, 5)))
    with pytest.raises(NotFittedError):
        LinearCalibration().save("x.npz")


def test_constant_raw_angles_cannot_be_fitted():
    with pytest.raises(ValidationError, match="do not vary"):
        LinearCalibration().fit(np.full(10, 5.0), np.arange(10.0))


def test_two_pose_fit_recovers_the_pose_means():
    Vo, Vc, vo, vc = poses()
    cal = TwoPoseCalibration().fit(Vo, Vc)
    assert np.allclose(cal.v_open_, vo, atol=1e-3) and np.allclose(cal.v_closed_, vc, atol=1e-3)
    assert cal.channels_[0] == "little"
    z = cal.transform(0.5 * (vo + vc))
    assert np.allclose(z, 0.5, atol=0.01)


def test_two_pose_rejects_coinciding_poses_naming_the_finger():
    Vo, Vc, _, _ = poses()
    Vc[:, 3] = Vo[:, 3]  # index did not move
    with pytest.raises(ValidationError, match="index"):
        TwoPoseCalibration().fit(Vo, Vc)


def test_two_pose_rejects_a_span_within_noise():
    g = np.random.default_rng(2)
    Vo = 1.0 + 0.05 * g.normal(size=(50, 5))
    Vc = Vo + 0.02  # 20 mV apart, 50 mV noise
    Vc[:, :4] += 0.5
    with pytest.raises(ValidationError, match="thumb.*noise"):
        TwoPoseCalibration().fit(Vo, Vc)


def test_save_load_round_trip(tmp_path):
    Vo, Vc, _, _ = poses()
    cal = TwoPoseCalibration(min_span=0.02).fit(Vo, Vc)
    p = cal.save(tmp_path / "cal")
    assert p.suffix == ".npz"
    back = TwoPoseCalibration.load(p)
    assert back.min_span == 0.02 and back.channels_ == cal.channels_
    for a in ("v_open_", "v_closed_", "noise_"):
        assert np.array_equal(getattr(back, a), getattr(cal, a))
    lin = LinearCalibration().fit(np.arange(10.0), 2 * np.arange(10.0) + 1)
    back2 = LinearCalibration.load(lin.save(tmp_path / "lin.npz"))
    assert np.allclose(back2.predict([3.0]), [7.0])
    with np.load(p, allow_pickle=False) as z:  # no object arrays: readable without pickle
        meta = json.loads(bytes(z["__meta__"]).decode())
    assert meta["schema_version"] == 1 and meta["kind"] == "glove_two_pose_calibration"


def test_load_rejects_bad_files(tmp_path):
    lin = LinearCalibration().fit(np.arange(10.0), np.arange(10.0))
    p = lin.save(tmp_path / "lin.npz")
    with pytest.raises(ModelFileError, match="glove_linear_calibration"):
        TwoPoseCalibration.load(p)
    with pytest.raises(ModelFileError, match="does not exist"):
        LinearCalibration.load(tmp_path / "nope.npz")
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(ModelFileError):
        LinearCalibration.load(bad)
    with np.load(p, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(bytes(arrays["__meta__"]).decode())
    meta["schema_version"] = 99
    arrays["__meta__"] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
    v99 = tmp_path / "v99.npz"
    np.savez(v99, **arrays)
    with pytest.raises(ModelFileError, match="schema version 99"):
        LinearCalibration.load(v99)
