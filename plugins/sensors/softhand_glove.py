"""The Pisa/IIT SoftHand data-glove (thesis section 5.4): 5 flex sensors -> 19 joint angles.

``observe(source)`` reads one sample from a glove stream (serial, UDP, CSV replay or the
simulated glove; see :mod:`mantra.glove.stream`), checks it (finite, in the calibrated
range, not stuck, no dropped samples unnoticed) and maps it to the SoftHand's joints with
eq. 5.22 (fingers) and eq. 5.23 (thumb).

Calibration, in order of precedence: ``calibration`` (a file written by ``mantra glove
calibrate``), ``v_open``/``v_closed``, a :meth:`SoftHandGlove.calibrate` call, else the
circuit specification: the nominal divider voltages of the datasheet sensor at 0 and 90
deg (:class:`mantra.glove.bench.FlexSensorModel`), the thesis' "prior knowledge of
maximum and minimum voltage outputs ... given the circuit specification".
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field, field_validator

from mantra import Params, hookimpl, registry
from mantra.errors import ValidationError
from mantra.glove.bench import FlexSensorModel, simulate_glove
from mantra.glove.calibration import TwoPoseCalibration
from mantra.glove.mapping import (
    FINGERS,
    StuckSensorDetector,
    check_readings,
    normalise,
    softhand_joint_map,
)
from mantra.glove.stream import ArraySource, GloveSample, StreamMonitor, StreamSource
from mantra.interfaces.sensor import BaseSensor


@dataclass
class GloveObservation:
    """One glove observation.

    Attributes
    ----------
    t : float
        Sample timestamp (s).
    seq : int
    q : array of shape (19,)
        SoftHand joint angles (rad), in ``joint_names`` order.
    z : array of shape (5,)
        Normalised flexion per finger, pinky to thumb.
    voltages : array of shape (5,)
    dropped : int
        Samples lost just before this one.
    stuck : list of str
        Fingers whose sensor is currently stuck (their angles are not live).
    truth : array or None
        The source's ground truth (simulated glove: the true configuration (19,)).
    """

    t: float
    seq: int
    q: np.ndarray
    z: np.ndarray
    voltages: np.ndarray
    joint_names: list[str]
    dropped: int = 0
    stuck: list[str] | None = None
    truth: np.ndarray | None = None


class SoftHandGlove(BaseSensor):
    """Data-glove sensor of the Pisa/IIT SoftHand.

    Parameters
    ----------
    calibration : str, optional
        Path of a two-pose calibration (``mantra glove calibrate``).
    v_open, v_closed : list of 5 floats, optional
        Per-finger voltages of the open and closed hand, pinky to thumb.
    targets : {"limits", "synergy"}, default "limits"
        ``limits``: eq. 5.22-5.23 with the joint limits (thesis); ``synergy``: each joint
        from the open to the closed configuration of the hand's synergy.
    tolerance : float, default 0.05
        Readings within this fraction of the span outside the range are clipped.
    on_out_of_range : {"raise", "warn"}, default "raise"
    stuck_window : int, default 100
        Samples (1 s) without any change that flag a stuck sensor.
    stuck_tolerance : float, default 0.0
        Peak-to-peak (V) at or below which a window counts as unchanged.
    rate_hz : float, default 100.0
        The glove's sample rate, for dropped-sample detection.
    hand : str, default "softhand"
        The hand component whose joints are driven.
    """

    name: ClassVar[str] = "softhand_glove"

    class Params(Params):
        calibration: str | None = None
        v_open: list[float] | None = None
        v_closed: list[float] | None = None
        targets: Literal["limits", "synergy"] = "limits"
        tolerance: float = Field(0.05, ge=0, le=0.5)
        on_out_of_range: Literal["raise", "warn"] = "raise"
        stuck_window: int = Field(100, ge=2)
        stuck_tolerance: float = Field(0.0, ge=0)
        rate_hz: float = Field(100.0, gt=0)
        hand: str = "softhand"

        @field_validator("v_open", "v_closed")
        @classmethod
        def _five(cls, v: list[float] | None) -> list[float] | None:
            if v is not None and (len(v) != 5 or not all(np.isfinite(v))):
                raise ValueError("needs 5 finite voltages, pinky to thumb")
            return v

    # -- calibration and mapping ---------------------------------------------------

    def calibrate(self, V_open: Any, V_closed: Any) -> SoftHandGlove:
        """Two-pose calibration from readings of the open ``(n, 5)`` and closed ``(m, 5)``
        hand; returns ``self`` (sets ``calibration_``)."""
        self.calibration_ = TwoPoseCalibration().fit(V_open, V_closed)
        return self

    def voltage_range(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-finger ``(v_open, v_closed)`` in use (see the module docstring)."""
        p = self.params
        if p.calibration is not None:
            cal = getattr(self, "_file_cal", None)
            if cal is None:
                cal = self._file_cal = TwoPoseCalibration.load(p.calibration)
            return cal.v_open_, cal.v_closed_
        if p.v_open is not None or p.v_closed is not None:
            if p.v_open is None or p.v_closed is None:
                raise ValidationError("softhand_glove: give both v_open and v_closed")
            return np.asarray(p.v_open, float), np.asarray(p.v_closed, float)
        if hasattr(self, "calibration_"):
            return self.calibration_.v_open_, self.calibration_.v_closed_
        spec = FlexSensorModel().nominal_voltage(np.array([0.0, 90.0]))
        return np.full(5, spec[0]), np.full(5, spec[1])

    @property
    def hand(self) -> Any:
        h = getattr(self, "_hand", None)
        if h is None:
            h = self._hand = registry.get("hand", self.params.hand)()
        return h

    def joint_map(self) -> tuple[np.ndarray, np.ndarray]:
        """``(offset (19,), M (19, 5))`` of eq. 5.22-5.23 for this sensor's hand."""
        h = self.hand
        return softhand_joint_map(h.joint_names, h.joint_limits, self.params.targets,
                                  h.actuation_to_joints(np.zeros((1, 1)))[0],
                                  h.actuation_to_joints(np.ones((1, 1)))[0])

    def joint_angles(self, V: Any) -> np.ndarray:
        """Batch path: voltages ``(n, 5)`` -> joint angles ``(n, 19)`` (no stream checks)."""
        X = check_readings(V)
        vo, vc = self.voltage_range()
        z = normalise(X, vo, vc, tolerance=self.params.tolerance,
                      on_out_of_range=self.params.on_out_of_range)
        off, M = self.joint_map()
        return off + z @ M.T  # eq. 5.22-5.23, h = [theta_1 .. theta_4, theta_thumb]

    # -- streaming -------------------------------------------------------------------

    def reset(self) -> None:
        """Forget stream state (dropped-sample and stuck-sensor windows)."""
        for a in ("_monitor", "_stuck"):
            self.__dict__.pop(a, None)

    def observe(self, source: Any, rng: Any = None) -> GloveObservation:
        """Read one sample from ``source`` and map it to the SoftHand's 19 joints.

        Parameters
        ----------
        source : StreamSource, GloveSample, or array of shape (5,)
            A stream (one sample is read), a sample, or bare voltages (pinky to thumb).
        rng : ignored
            The mapping is deterministic; a simulated source carries its own seed.

        Raises
        ------
        ValidationError
            Bad readings (shape, NaN, out of range with ``on_out_of_range="raise"``).
        SensorError
            The stream is disconnected, silent or went backwards.
        """
        if isinstance(source, StreamSource):
            sample = source.read()
        elif isinstance(source, GloveSample):
            sample = source
        elif isinstance(source, (list, tuple, np.ndarray)):
            try:
                v = np.asarray(source, dtype=float)
            except (TypeError, ValueError):
                raise ValidationError(
                    f"softhand_glove observes one sample: {len(FINGERS)} voltages (pinky to "
                    f"thumb); got a {type(source).__name__} that is not a list of numbers"
                ) from None
            if v.shape != (len(FINGERS),):
                raise ValidationError(
                    f"softhand_glove observes one sample: {len(FINGERS)} voltages (pinky to "
                    f"thumb); got shape {v.shape}. Use joint_angles(V) for a batch")
            sample = GloveSample(seq=-1, t=float("nan"), voltages=v)
        else:
            raise ValidationError(
                f"softhand_glove observes a glove stream (mantra.glove.stream.StreamSource), "
                f"a GloveSample or 5 voltages; got {type(source).__name__}")
        V = check_readings(sample.voltages)
        dropped = 0
        if sample.seq >= 0:
            mon = self.__dict__.setdefault("_monitor", StreamMonitor(self.params.rate_hz))
            dropped = mon.check(sample)
        det = self.__dict__.setdefault("_stuck", StuckSensorDetector(
            self.params.stuck_window, self.params.stuck_tolerance, FINGERS))
        stuck = det.update(V)
        vo, vc = self.voltage_range()
        z = normalise(V, vo, vc, tolerance=self.params.tolerance,
                      on_out_of_range=self.params.on_out_of_range)[0]
        off, M = self.joint_map()
        return GloveObservation(t=sample.t, seq=sample.seq, q=off + M @ z, z=z,
                                voltages=V[0], joint_names=list(self.hand.joint_names),
                                dropped=dropped, stuck=stuck, truth=sample.truth)

    @classmethod
    def conformance_source(cls) -> ArraySource:
        """A seeded simulated glove: the source the sensor conformance checks observe."""
        return cls().simulated_source(seed=0)

    def simulated_source(self, seed: int | None = 0, actuation: Any = None,
                         r_flat_spread: float = 0.0) -> ArraySource:
        """A simulated glove on this sensor's hand (``mantra.glove.bench.simulate_glove``).

        ``actuation`` (n,) in [0, 1] defaults to 4 s open -> closed -> open. With the
        default nominal sensor units it matches the circuit-specification range, so an
        uncalibrated sensor reads it; ``r_flat_spread=0.3`` draws units within the
        datasheet's tolerance (then calibrate with the recording's two poses).
        """
        if actuation is None:
            s = np.linspace(0.0, 1.0, int(4 * self.params.rate_hz))
            actuation = 0.5 - 0.5 * np.cos(2 * np.pi * s)
        rec = simulate_glove(self.hand, actuation, seed,
                             FlexSensorModel(r_flat_spread=r_flat_spread), self.params.rate_hz)
        src = ArraySource(rec.t, rec.seq, rec.voltages, rec.q_true)
        src.open_readings, src.closed_readings = rec.open_readings, rec.closed_readings
        return src


@hookimpl
def mantra_register(registry):
    registry.add("sensor", SoftHandGlove)
