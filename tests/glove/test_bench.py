"""The simulated bench of section 5.4.1 and its flex-sensor model."""

import numpy as np
import pytest

from mantra.errors import ValidationError
from mantra.glove.bench import FlexSensorModel, bench_trajectory, run_bench


def test_bench_produces_the_thesis_reading_count():
    rec = run_bench(0)
    assert len(rec) == 6864  # thesis: 6864 readings for 10 flexions at 100 Hz
    assert rec.angle.min() == 0.0 and rec.angle.max() == 90.0
    assert np.allclose(rec.angle / 0.25, np.round(rec.angle / 0.25))  # 0.25 deg steps
    assert np.unique(rec.flexion).tolist() == list(range(10))
    assert np.allclose(np.diff(rec.t), 0.01)


def test_trajectory_count_formula():
    t, a, k = bench_trajectory(n_flexions=2, speed_deg_s=45.0, dwell_s=0.0)
    assert len(t) == 2 * 4 * 100  # 2 x (2 x 90 / 45 s) at 100 Hz
    with pytest.raises(ValidationError):
        bench_trajectory(speed_deg_s=0)


def test_seeded_determinism():
    a, b, c = run_bench(5), run_bench(5), run_bench(6)
    assert np.array_equal(a.voltage, b.voltage)
    assert not np.array_equal(a.voltage, c.voltage)


def test_sensor_model_matches_the_datasheet_points():
    m = FlexSensorModel()
    assert m.resistance(np.array([0.0]))[0] == pytest.approx(10e3)  # flat 10 kOhm
    assert m.resistance(np.array([180.0]))[0] == pytest.approx(20e3)  # 2x at 180 deg
    v = m.nominal_voltage(np.array([0.0, 90.0]))
    assert v[0] == pytest.approx(5.0 * 10 / 57)  # divider with R2 = 47 kOhm
    assert v[1] > v[0]


def test_hysteresis_separates_loading_and_unloading():
    m = FlexSensorModel(noise_v=0.0, adc_bits=None, creep=0.0, hysteresis_deg=2.0)
    up = np.linspace(0, 90, 91)
    v = m.measure(np.concatenate([up, up[::-1]]), 0.01, np.random.default_rng(0))
    v_up, v_down = v[:91], v[91:][::-1]
    assert np.all(np.diff(v_up) >= 0)
    assert np.all(v_down[10:80] > v_up[10:80])  # unloading reads a larger bend


def test_invalid_sensor_parameters():
    with pytest.raises(ValidationError, match="bend_ratio_180"):
        FlexSensorModel(bend_ratio_180=0.5)
