"""The softhand_glove sensor: conformance, mapping a stream, bad input."""

import warnings

import numpy as np
import pytest

import mantra
from mantra.errors import ConfigError, SensorError, ValidationError
from mantra.glove.mapping import GloveRangeWarning, StuckSensorWarning
from mantra.glove.stream import ArraySource, DroppedSampleWarning, GloveSample
from mantra.testing import parametrize_with_checks

Glove = mantra.registry.get("sensor", "softhand_glove")


@parametrize_with_checks([Glove])
def test_conformance(component, check):
    check(component)


def stream(sensor, seed=0, n=None):
    src = sensor.simulated_source(seed)
    n = len(src) if n is None else n
    return [sensor.observe(src) for _ in range(n)]


def test_observe_maps_a_stream_to_19_joints_with_timestamps():
    g = Glove(targets="synergy")
    obs = stream(g)
    assert len(obs) == 400
    assert all(o.q.shape == (19,) and o.z.shape == (5,) for o in obs)
    t = np.array([o.t for o in obs])
    assert np.allclose(np.diff(t), 0.01)
    q = np.stack([o.q for o in obs])
    truth = np.stack([o.truth for o in obs])
    assert np.abs(q - truth).max() < np.radians(12)
    lo, hi = g.hand.joint_limits.T
    assert np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9)
    assert obs[0].joint_names == g.hand.joint_names


def test_seeded_determinism_on_the_simulated_glove():
    a = np.stack([o.q for o in stream(Glove(), seed=3)])
    b = np.stack([o.q for o in stream(Glove(), seed=3)])
    c = np.stack([o.q for o in stream(Glove(), seed=4)])
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_batch_path_agrees_with_observe():
    g = Glove()
    src = g.simulated_source(0)
    V = src.voltages[:50]
    q = g.joint_angles(V)
    g2 = Glove()
    q2 = np.stack([g2.observe(GloveSample(i, i / 100, v)).q for i, v in enumerate(V)])
    assert np.allclose(q, q2)


@pytest.mark.parametrize("bad", [[1.0, 1.0, 1.0, 1.0], [1.0, 1.0, float("nan"), 1.0, 1.0],
                                 np.ones((2, 5)), "1,2,3,4,5", None])
def test_bad_input_rejected(bad):
    with pytest.raises(ValidationError):
        Glove().observe(bad)


def test_bad_params_rejected():
    with pytest.raises(ConfigError):
        Glove(v_open=[1.0, 1.0])
    with pytest.raises(ConfigError):
        Glove(targets="fingers")


def test_out_of_range_reading_raises_or_warns():
    v = Glove().voltage_range()[1] + 1.0  # far beyond the closed hand
    with pytest.raises(ValidationError, match="outside the calibrated voltage range"):
        Glove().observe(v)
    with pytest.warns(GloveRangeWarning):
        o = Glove(on_out_of_range="warn").observe(v)
    assert np.allclose(o.z, 1.0)


def test_uncalibrated_glove_with_spread_sensors_is_not_silent_and_calibration_fixes_it():
    g = Glove()
    src = g.simulated_source(1, r_flat_spread=0.3)
    with pytest.raises(ValidationError):
        for _ in range(len(src)):
            g.observe(src)
    g = Glove(targets="synergy")
    src = g.simulated_source(1, r_flat_spread=0.3)
    assert g.calibrate(src.open_readings, src.closed_readings) is g
    obs = [g.observe(src) for _ in range(len(src))]
    err = np.stack([o.q - o.truth for o in obs])
    assert np.abs(err).max() < np.radians(12)


def test_calibration_file_parameter(tmp_path):
    from mantra.glove.calibration import TwoPoseCalibration

    src = Glove().simulated_source(2, r_flat_spread=0.3)
    path = TwoPoseCalibration().fit(src.open_readings, src.closed_readings).save(tmp_path / "c")
    g = Glove(calibration=str(path))
    assert np.allclose(g.voltage_range()[0], src.open_readings.mean(0))
    g.observe(src)


def test_stuck_sensor_warns():
    g = Glove(stuck_window=10)
    v = np.full(5, 1.0)
    with pytest.warns(StuckSensorWarning, match="little, ring, middle, index, thumb"):
        for i in range(10):
            o = g.observe(GloveSample(i, i / 100, v))
    assert o.stuck == ["little", "ring", "middle", "index", "thumb"]


def test_dropped_samples_reported():
    g = Glove()
    src = g.simulated_source(0)
    keep = np.r_[0:10, 15:20]
    gappy = ArraySource(src.t[keep], src.seq[keep], src.voltages[keep])
    with pytest.warns(DroppedSampleWarning, match="dropped 5"):
        obs = [g.observe(gappy) for _ in range(len(keep))]
    assert [o.dropped for o in obs].count(5) == 1 and sum(o.dropped for o in obs) == 5


def test_disconnected_stream_is_an_error():
    g = Glove()
    src = g.simulated_source(0)
    live = ArraySource(src.t[:3], src.seq[:3], src.voltages[:3], end="disconnect")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for _ in range(3):
            g.observe(live)
    with pytest.raises(SensorError, match="disconnected"):
        g.observe(live)
