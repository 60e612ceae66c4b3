"""Simulated flex-sensor bench of thesis section 5.4.1 (Fig. 5.6), and a simulated glove.

The bench: a 3D-printed two-link finger whose single joint is driven by a stepper motor
between 0 and 90 degrees in 0.25 degree steps; a resistive flex sensor ``R1`` on the
finger's surface forms a voltage divider with ``R2 = 47 kOhm``; a micro-controller samples
the divider through its ADC at 100 Hz together with the commanded (ground-truth) angle.
Ten flexions gave 6,864 readings. The thesis does not give the motor speed: we take
30 deg/s (120 steps/s) and solve ``n = 10 (2 * 90 / 30 + 2 d) 100 = 6864`` for the dwell at
each end, ``d = 0.432 s``.

Flex-sensor model (:class:`FlexSensorModel`), based on the Spectra Symbol flex sensor
4.5" (FS-L-0095-103-ST, the thesis' sensor, footnote 2 of section 5.4) datasheet
(v.2014 Rev A): flat resistance 10 kOhm +-30 %, bend resistance "minimum 2 times greater
than the flat resistance at 180 deg pinch bend". Between these two datasheet points:

- **non-linearity**: ``R(theta) = R_flat (1 + (k_180 - 1) (theta / 180) ** p)`` with
  ``k_180 = 2`` (datasheet) and ``p = 1.2`` (ours: resistive inks change slowly for gentle
  bends and faster for sharp ones, the convex curves of the flex-sensor survey by Saggio
  et al. 2015, "Resistive flex sensors: a survey", Smart Mater. Struct. 25(1));
- **hysteresis**: the resistance follows a play (backlash) operator of half-width
  ``hysteresis_deg`` = 1.5 deg of the bend, so loading and unloading curves differ;
- **relaxation**: a first-order viscoelastic term, ``R`` drifts by up to ``creep`` = 2 % of
  its bend-induced change with time constant ``creep_tau`` = 1 s (the drift under a held
  bend that Saggio et al. describe); it is largest after a fast motion into a held bend,
  i.e. at the top of each flexion;
- **noise**: Gaussian voltage noise (``noise_v`` = 2 mV, ADC and wiring) and a 10-bit ADC
  at 5 V (an Arduino-class micro-controller: 4.9 mV per count);
- **unit variation**: each sensor's flat resistance is drawn within the datasheet's
  +-30 % (``r_flat_spread``), which is why a glove must be calibrated.

The numbers that are not from the datasheet are ours, chosen to be plausible; the
bench is a model, not a measurement.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mantra.errors import ValidationError


@dataclass(frozen=True)
class FlexSensorModel:
    """Resistance and divider model of one flex sensor (units: ohm, volt, degree, second).

    Parameters
    ----------
    r_flat : float, default 10e3
        Nominal flat resistance (datasheet: 10 kOhm).
    r_flat_spread : float, default 0.3
        Unit-to-unit spread of the flat resistance (datasheet: +-30 %); a unit's factor is
        drawn uniformly in ``[1 - spread, 1 + spread]``.
    bend_ratio_180 : float, default 2.0
        ``R(180 deg) / R_flat`` (datasheet: at least 2).
    exponent : float, default 1.2
        Non-linearity ``p`` of ``R(theta)``.
    hysteresis_deg : float, default 1.5
        Play-operator half-width (deg).
    creep : float, default 0.02
        Relative size of the relaxation of the bend-induced resistance change.
    creep_tau : float, default 1.0
        Relaxation time constant (s).
    r_fixed : float, default 47e3
        ``R2`` of the divider (thesis: 47 kOhm).
    v_supply : float, default 5.0
    noise_v : float, default 0.002
        Voltage noise SD (V).
    adc_bits : int or None, default 10
        ADC resolution over ``[0, v_supply]``; ``None`` for no quantisation.
    """

    r_flat: float = 10e3
    r_flat_spread: float = 0.3
    bend_ratio_180: float = 2.0
    exponent: float = 1.2
    hysteresis_deg: float = 1.5
    creep: float = 0.02
    creep_tau: float = 1.0
    r_fixed: float = 47e3
    v_supply: float = 5.0
    noise_v: float = 0.002
    adc_bits: int | None = 10

    def __post_init__(self) -> None:
        bad = [n for n, ok in (("r_flat", self.r_flat > 0), ("r_fixed", self.r_fixed > 0),
                               ("v_supply", self.v_supply > 0),
                               ("bend_ratio_180", self.bend_ratio_180 > 1),
                               ("exponent", self.exponent > 0),
                               ("r_flat_spread", 0 <= self.r_flat_spread < 1),
                               ("hysteresis_deg", self.hysteresis_deg >= 0),
                               ("creep", self.creep >= 0), ("creep_tau", self.creep_tau > 0),
                               ("noise_v", self.noise_v >= 0)) if not ok]
        if bad:
            raise ValidationError(f"invalid flex-sensor model parameter(s): {', '.join(bad)} "
                                  f"(see FlexSensorModel's docstring for the allowed ranges)")

    def resistance(self, bend_deg: np.ndarray, r_flat: float | None = None) -> np.ndarray:
        """Static resistance ``R(theta)`` (ohm) of bend angles ``(n,)`` (deg, >= 0)."""
        r0 = self.r_flat if r_flat is None else r_flat
        b = np.clip(np.asarray(bend_deg, dtype=float), 0.0, None)
        return r0 * (1.0 + (self.bend_ratio_180 - 1.0) * (b / 180.0) ** self.exponent)

    def divider(self, r1: np.ndarray) -> np.ndarray:
        """``V_out = V_cc R1 / (R1 + R2)``: the voltage rises as the sensor bends."""
        r1 = np.asarray(r1, dtype=float)
        return self.v_supply * r1 / (r1 + self.r_fixed)

    def nominal_voltage(self, bend_deg: Any) -> np.ndarray:
        """Noise-free divider voltage of the nominal sensor (the "circuit specification")."""
        return self.divider(self.resistance(np.asarray(bend_deg, dtype=float)))

    def draw_unit(self, rng: np.random.Generator) -> float:
        """Flat resistance of one manufactured unit (datasheet tolerance)."""
        s = self.r_flat_spread
        return float(self.r_flat * rng.uniform(1 - s, 1 + s)) if s > 0 else self.r_flat

    def measure(self, bend_deg: np.ndarray, dt: float, rng: np.random.Generator,
                r_flat: float | None = None) -> np.ndarray:
        """ADC voltages ``(n,)`` of a bend trajectory ``(n,)`` sampled every ``dt`` s.

        Applies, in order, the play operator (hysteresis), the static resistance, the
        relaxation, the divider, the voltage noise and the ADC.
        """
        b = np.asarray(bend_deg, dtype=float)
        h = self.hysteresis_deg
        eff = np.empty_like(b)
        state = b[0] if len(b) else 0.0
        for i, x in enumerate(b):  # play operator: the output moves only when pushed
            state = min(max(state, x - h), x + h)
            eff[i] = state
        eff = np.clip(eff, 0.0, None)
        r0 = self.r_flat if r_flat is None else r_flat
        r_static = self.resistance(eff, r0)
        # relaxation towards creep * (bend-induced change), first order, exact discretisation
        target = self.creep * (r_static - r0)
        a = float(np.exp(-dt / self.creep_tau))
        c = np.empty_like(target)
        acc = 0.0
        for i, tg in enumerate(target):
            acc = a * acc + (1.0 - a) * tg
            c[i] = acc
        v = self.divider(r_static + c)
        if self.noise_v > 0:
            v = v + rng.normal(0.0, self.noise_v, size=v.shape)
        if self.adc_bits is not None:
            lsb = self.v_supply / (2 ** self.adc_bits)
            v = np.clip(np.round(v / lsb), 0, 2 ** self.adc_bits - 1) * lsb
        return v


@dataclass
class BenchRecording:
    """One bench run (section 5.4.1).

    Attributes
    ----------
    t : array of shape (n,)
        Timestamps (s).
    seq : array of shape (n,)
        Sample sequence numbers.
    angle : array of shape (n,)
        Commanded (ground-truth) motor angle (deg), multiples of the step.
    voltage : array of shape (n,)
        Divider voltage read by the ADC (V).
    flexion : array of shape (n,)
        Index of the flexion each sample belongs to.
    open_readings, closed_readings : array of shape (m,)
        The two-pose calibration: readings with the finger held at 0 and at 90 deg.
    v_spec : tuple of 2 floats
        Nominal voltages at 0 and 90 deg (the circuit specification).
    """

    t: np.ndarray
    seq: np.ndarray
    angle: np.ndarray
    voltage: np.ndarray
    flexion: np.ndarray
    open_readings: np.ndarray
    closed_readings: np.ndarray
    v_spec: tuple[float, float]
    meta: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.t)


def bench_trajectory(n_flexions: int = 10, max_angle: float = 90.0, step_deg: float = 0.25,
                     speed_deg_s: float = 30.0, dwell_s: float = 0.432,
                     rate_hz: float = 100.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Commanded stepper angle of ``n_flexions`` 0 -> max -> 0 motions, sampled at ``rate_hz``.

    Each flexion: dwell at 0, rise at ``speed_deg_s``, dwell at ``max_angle``, return. The
    motor moves in whole steps of ``step_deg``.

    Returns
    -------
    t : array of shape (n,)
    angle : array of shape (n,)
    flexion : array of shape (n,) of int
        ``n = round(n_flexions * (2 max / speed + 2 dwell) * rate_hz)`` (6,864 by default).
    """
    for name, v in (("n_flexions", n_flexions), ("max_angle", max_angle), ("step_deg", step_deg),
                    ("speed_deg_s", speed_deg_s), ("rate_hz", rate_hz)):
        if not v > 0:
            raise ValidationError(f"bench parameter {name} must be > 0; got {v!r}")
    if dwell_s < 0:
        raise ValidationError(f"bench parameter dwell_s must be >= 0; got {dwell_s!r}")
    move = max_angle / speed_deg_s
    period = 2 * move + 2 * dwell_s
    n = int(round(n_flexions * period * rate_hz))
    t = np.arange(n) / rate_hz
    k = np.minimum((t // period).astype(int), n_flexions - 1)
    tau = t - k * period
    up = np.clip((tau - dwell_s) * speed_deg_s, 0.0, max_angle)
    down = np.clip((tau - 2 * dwell_s - move) * speed_deg_s, 0.0, max_angle)
    cont = up - down
    rising = tau < dwell_s + move
    steps = np.where(rising, np.floor(cont / step_deg + 1e-9), np.ceil(cont / step_deg - 1e-9))
    return t, steps * step_deg, k


def run_bench(seed: int | None = 0, sensor: FlexSensorModel | None = None,
              n_flexions: int = 10, speed_deg_s: float = 30.0, dwell_s: float = 0.432,
              rate_hz: float = 100.0, n_pose: int = 100, max_angle: float = 90.0,
              step_deg: float = 0.25) -> BenchRecording:
    """Simulate the bench of section 5.4.1 with a freshly drawn sensor unit.

    Parameters
    ----------
    seed : int or None, default 0
        Seeds the unit draw and the noise; the same seed gives the same recording.
    sensor : FlexSensorModel, optional
    n_pose : int, default 100
        Readings held at each pose of the two-pose calibration (1 s at 100 Hz).

    Returns
    -------
    BenchRecording
    """
    model = sensor if sensor is not None else FlexSensorModel()
    rng = np.random.default_rng(seed)
    r0 = model.draw_unit(rng)
    dt = 1.0 / rate_hz
    t, angle, flex = bench_trajectory(n_flexions, max_angle, step_deg, speed_deg_s, dwell_s,
                                      rate_hz)
    # the two-pose calibration: hold 0 deg, ramp to the top, hold it, then the run proper
    ramp = np.arange(0.0, max_angle, speed_deg_s * dt)
    pre = np.concatenate([np.zeros(n_pose), ramp, np.full(n_pose, max_angle)])
    v_all = model.measure(np.concatenate([pre, angle]), dt, rng, r0)
    v_pre, v = v_all[:len(pre)], v_all[len(pre):]
    spec = model.nominal_voltage(np.array([0.0, max_angle]))
    return BenchRecording(
        t=t, seq=np.arange(len(t)), angle=angle, voltage=v, flexion=flex,
        open_readings=v_pre[:n_pose], closed_readings=v_pre[-n_pose:],
        v_spec=(float(spec[0]), float(spec[1])),
        meta={"seed": seed, "r_flat_unit": r0, "speed_deg_s": speed_deg_s, "dwell_s": dwell_s,
              "rate_hz": rate_hz, "n_flexions": n_flexions, "step_deg": step_deg,
              "max_angle": max_angle, "r_fixed": model.r_fixed})


# -- a simulated five-finger glove on the SoftHand -------------------------------------


def finger_bend(q: np.ndarray, joint_names: list[str], q_closed: np.ndarray,
                closed_bend_deg: float = 90.0) -> np.ndarray:
    """Bend angle of each glove sensor ``(n, 5)`` (deg) for SoftHand configurations ``(n, 19)``.

    A sensor runs along its finger's back, so its bend is the sum of the finger's flexion
    joints (abduction does not bend it); the glove is sized so that the fully closed hand
    ``q_closed`` bends every sensor by ``closed_bend_deg`` (the bench's 90 deg).
    """
    from mantra.glove.mapping import FINGERS

    idx = {n: i for i, n in enumerate(joint_names)}
    q = np.atleast_2d(np.asarray(q, dtype=float))
    out = np.empty((len(q), len(FINGERS)))
    for c, f in enumerate(FINGERS):
        flex = [idx[j] for j in joint_names
                if j.startswith(f + "_") and "abduction" not in j]
        total = q[:, flex].sum(1)
        full = float(np.asarray(q_closed)[flex].sum())
        out[:, c] = closed_bend_deg * total / full
    return out


@dataclass
class GloveRecording:
    """Simulated glove stream with ground truth.

    Attributes
    ----------
    t, seq : array of shape (n,)
    voltages : array of shape (n, 5)
    q_true : array of shape (n, 19)
        The SoftHand's true configuration (joint order of ``hand.joint_names``).
    open_readings, closed_readings : array of shape (m, 5)
    """

    t: np.ndarray
    seq: np.ndarray
    voltages: np.ndarray
    q_true: np.ndarray
    open_readings: np.ndarray
    closed_readings: np.ndarray


def simulate_glove(hand: Any, actuation: np.ndarray, seed: int | None = 0,
                   sensor: FlexSensorModel | None = None, rate_hz: float = 100.0,
                   n_pose: int = 100) -> GloveRecording:
    """Glove readings while the SoftHand follows ``actuation (n,)`` (its synergy, in [0, 1]).

    Five sensor units are drawn from ``sensor`` (pinky to thumb); before the motion the hand
    is held open, closed (``n_pose`` samples each) and opened again, for the two-pose
    calibration.
    """
    model = sensor if sensor is not None else FlexSensorModel()
    a = np.asarray(actuation, dtype=float).reshape(-1)
    if not np.all(np.isfinite(a)) or a.min() < 0 or a.max() > 1:
        raise ValidationError("actuation must be finite values in [0, 1]")
    rng = np.random.default_rng(seed)
    units = [model.draw_unit(rng) for _ in range(5)]
    q_closed = hand.actuation_to_joints(np.ones((1, 1)))[0]
    n_ramp = max(2, int(rate_hz * 0.5))
    ramp = np.linspace(0.0, 1.0, n_ramp)
    a_all = np.concatenate([np.zeros(n_pose), ramp, np.ones(n_pose), ramp[::-1], a])
    q_all = hand.actuation_to_joints(a_all[:, None])
    bend = finger_bend(q_all, hand.joint_names, q_closed)
    V = np.stack([model.measure(bend[:, c], 1.0 / rate_hz, rng, units[c]) for c in range(5)], 1)
    k = n_pose + n_ramp
    n = len(a)
    return GloveRecording(
        t=np.arange(n) / rate_hz, seq=np.arange(n), voltages=V[-n:], q_true=q_all[-n:],
        open_readings=V[:n_pose], closed_readings=V[k:k + n_pose])
