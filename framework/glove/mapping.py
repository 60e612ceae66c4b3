"""From flex-sensor voltages to SoftHand joint angles (thesis section 5.4, eq. 5.22-5.24).

The data-glove streams five voltages ``z`` from pinky to thumb (the thesis' order,
:data:`FINGERS`). Each is normalised by its finger's open/closed voltages to
``z_i in [0, 1]`` and scaled to joint angles:

- eq. 5.22, the four long fingers: the proximal, middle and distal flexion joints share
  one angle ``a_flx^i z_i``; abduction is not measured (``a_abd = 0``) and stays centred;
- eq. 5.23, the thumb: abduction ``b_abd z_5`` and both flexion joints ``b_flx z_5``;
- eq. 5.24, one finger on the bench: ``theta_raw = (V - V_min) / (V_max - V_min) * 90``.

The thesis writes the scaling factors as "the minimum and maximum range of the hand joint
angles": with ``targets="limits"`` a finger's shared factor is the smallest upper limit of
its flexion joints (one shared angle can then never leave any of the three joints'
limits). ``targets="synergy"`` is our variant: each joint moves from the hand's open to
its closed (full-synergy) configuration, which the SoftHand's coupled fingers follow more
closely than one shared angle.

No reading is turned into an angle silently: a reading outside the calibrated range by
more than ``tolerance`` (a fraction of the open-closed span) raises
:class:`~mantra.errors.ValidationError` (or warns :class:`GloveRangeWarning` and clips,
when asked to); a sensor whose reading has not changed over a window warns
:class:`StuckSensorWarning` (:class:`StuckSensorDetector`).
"""

from __future__ import annotations

import warnings
from collections import deque
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from mantra.errors import KinematicsError, SensorWarning, ValidationError

#: glove channels, in the thesis' order (eq. 5.22-5.23: pinky to thumb)
FINGERS: tuple[str, ...] = ("little", "ring", "middle", "index", "thumb")
_FLEXION = ("proximal", "middle", "distal")
_THUMB_FLEXION = ("middle", "distal")


class GloveRangeWarning(SensorWarning):
    """A glove reading lies outside its finger's calibrated voltage range and was clipped.

    Recalibrate (``mantra glove calibrate``) if it happens often: the sensor may have
    shifted on the finger or the calibration poses were not fully open / closed.
    """


class StuckSensorWarning(SensorWarning):
    """A glove channel has returned the same reading for a whole window.

    A live flex sensor always shows some noise; an unchanging value means a broken wire,
    a saturated ADC or a frozen micro-controller. Check the channel's wiring.
    """


def check_readings(V: np.ndarray, n_channels: int = len(FINGERS), what: str = "glove readings",
                   ) -> np.ndarray:
    """Validate voltages and promote one sample to a batch.

    Parameters
    ----------
    V : array-like of shape (n, n_channels) or (n_channels,)

    Returns
    -------
    array of shape (n, n_channels)
    """
    a = np.asarray(V, dtype=float)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != n_channels:
        raise ValidationError(
            f"{what} must have shape (n, {n_channels}) (one voltage per finger, "
            f"{', '.join(FINGERS) if n_channels == 5 else 'one channel'}); "
            f"got shape {np.shape(V)}"
        )
    bad = ~np.isfinite(a)
    if bad.any():
        rows, cols = np.nonzero(bad)
        names = sorted({FINGERS[c] if n_channels == 5 else str(c) for c in cols})
        raise ValidationError(
            f"{what} contain {int(bad.sum())} NaN or infinite value(s) (first at sample "
            f"{int(rows[0])}, channel(s) {', '.join(names)}); a glove reading must be a finite "
            f"voltage: check the stream's parsing and the sensor wiring"
        )
    return a


def check_voltage_range(v_open: np.ndarray, v_closed: np.ndarray, min_span: float = 1e-3,
                        names: tuple[str, ...] = FINGERS) -> None:
    """Reject a calibration whose open and closed voltages (nearly) coincide.

    Raises
    ------
    ValidationError
        Naming every channel with ``|v_closed - v_open| <= min_span`` (volts).
    """
    span = np.abs(np.asarray(v_closed, float) - np.asarray(v_open, float))
    bad = [f"{names[i]} (open {v_open[i]:.4g} V, closed {v_closed[i]:.4g} V)"
           for i in np.flatnonzero(~(span > min_span))]
    if bad:
        raise ValidationError(
            f"calibration: the open and closed readings coincide (span <= {min_span:g} V) for "
            f"{', '.join(bad)}; the angle of such a finger cannot be recovered. Check that the "
            f"sensor is connected and that the hand was fully opened, then fully closed"
        )


def normalise(V: np.ndarray, v_open: np.ndarray, v_closed: np.ndarray, *,
              tolerance: float = 0.02,
              on_out_of_range: Literal["raise", "warn"] = "raise",
              names: tuple[str, ...] = FINGERS, clip: bool = True) -> np.ndarray:
    """Normalised flexion ``z in [0, 1]`` per finger (0 open, 1 closed).

    ``z = (V - v_open) / (v_closed - v_open)``: the thesis' min/max normalisation, written
    with the open and closed voltages so a divider wired either way round works.

    Parameters
    ----------
    V : array of shape (n, c)
    v_open, v_closed : array of shape (c,)
        Voltages of the fully open and fully closed hand (``V_min``, ``V_max`` of eq. 5.24
        when the voltage rises with bending).
    tolerance : float, default 0.02
        Readings up to this fraction of the span outside ``[0, 1]`` are sensor noise at the
        end poses and are clipped; further out they are out of range.
    on_out_of_range : {"raise", "warn"}
        ``raise``: :class:`ValidationError`; ``warn``: :class:`GloveRangeWarning`, then clip.
    clip : bool, default True
        Clip ``z`` to ``[0, 1]`` (joint angles stay inside the limits). ``False`` keeps the
        linear map (eq. 5.24 as written), e.g. to measure its error.

    Returns
    -------
    z : array of shape (n, c)
    """
    V = np.asarray(V, dtype=float)
    v_open, v_closed = np.asarray(v_open, float), np.asarray(v_closed, float)
    check_voltage_range(v_open, v_closed, names=names)
    z = (V - v_open) / (v_closed - v_open)
    out = (z < -tolerance) | (z > 1.0 + tolerance)
    if out.any():
        rows, cols = np.nonzero(out)
        parts = []
        for c in np.unique(cols):
            vals = V[out[:, c], c]
            lo, hi = sorted((v_open[c], v_closed[c]))
            parts.append(f"{names[c]}: {len(vals)} reading(s), e.g. {vals[0]:.4g} V, outside "
                         f"[{lo:.4g}, {hi:.4g}] V")
        msg = (f"glove readings outside the calibrated voltage range (by more than "
               f"{100 * tolerance:g}% of the span): {'; '.join(parts)}. Recalibrate with the "
               f"hand fully open and fully closed, or check the sensor")
        if on_out_of_range == "raise":
            raise ValidationError(msg)
        warnings.warn(msg + ("; the readings were clipped" if clip else ""),
                      GloveRangeWarning, stacklevel=2)
    return np.clip(z, 0.0, 1.0) if clip else z


def raw_angle(V: np.ndarray, v_min: float, v_max: float, angle_range: float = 90.0, *,
              tolerance: float = 0.02,
              on_out_of_range: Literal["raise", "warn"] = "raise",
              clip: bool = False) -> np.ndarray:
    """Eq. 5.24: ``theta_raw = (V - V_min) / (V_max - V_min) * angle_range``.

    Parameters
    ----------
    V : array of shape (n,)
        One finger's voltages.
    v_min, v_max : float
        Voltages at 0 and at ``angle_range`` degrees.
    clip : bool, default False
        Eq. 5.24 is a straight line: by default it is not clipped to ``[0, angle_range]``
        (readings beyond ``tolerance`` are still rejected or warned about).

    Returns
    -------
    theta_raw : array of shape (n,), degrees
    """
    V = check_readings(np.asarray(V, dtype=float).reshape(-1, 1), 1, "bench readings")
    z = normalise(V, np.array([v_min]), np.array([v_max]), tolerance=tolerance,
                  on_out_of_range=on_out_of_range, names=("bench finger",), clip=clip)
    return z[:, 0] * angle_range


def softhand_joint_map(joint_names: list[str], joint_limits: np.ndarray,
                       targets: Literal["limits", "synergy"] = "limits",
                       q_open: np.ndarray | None = None, q_closed: np.ndarray | None = None,
                       ) -> tuple[np.ndarray, np.ndarray]:
    """The affine map ``h = offset + M z`` of eq. 5.22-5.23 for the SoftHand's joints.

    Parameters
    ----------
    joint_names : list of 19 str
        The hand's joints in FK order (``hand.joint_names``).
    joint_limits : array of shape (19, 2)
    targets : {"limits", "synergy"}
        ``limits``: the thesis (shared flexion factor per finger, abduction centred);
        ``synergy``: each joint from ``q_open`` to ``q_closed``.
    q_open, q_closed : array of shape (19,), optional
        Needed for ``synergy``.

    Returns
    -------
    offset : array of shape (19,)
    M : array of shape (19, 5)
        Column ``i`` scales finger ``FINGERS[i]``'s ``z_i``.
    """
    index = {n: i for i, n in enumerate(joint_names)}
    lim = np.asarray(joint_limits, dtype=float)
    rows: dict[str, list[str]] = {}
    for f in FINGERS:
        segs = _THUMB_FLEXION if f == "thumb" else _FLEXION
        rows[f] = [f"{f}_abduction_joint"] + [f"{f}_{s}_joint" for s in segs]
    wanted = [j for js in rows.values() for j in js]
    missing = [j for j in wanted if j not in index]
    if missing or len(joint_names) != len(wanted):
        raise KinematicsError(
            f"the glove mapping (eq. 5.22-5.23) needs the SoftHand's 19 joints; missing "
            f"{missing or 'none'}, got {len(joint_names)} joints. Use the 'softhand' hand"
        )
    n = len(joint_names)
    offset, M = np.zeros(n), np.zeros((n, len(FINGERS)))
    if targets == "synergy":
        if q_open is None or q_closed is None:
            raise ValidationError("targets='synergy' needs q_open and q_closed (19,) arrays")
        qo, qc = np.asarray(q_open, float), np.asarray(q_closed, float)
        for c, f in enumerate(FINGERS):
            for j in rows[f]:
                offset[index[j]] = qo[index[j]]
                M[index[j], c] = qc[index[j]] - qo[index[j]]
        return offset, M
    if targets != "limits":
        raise ValidationError(f"targets must be 'limits' or 'synergy'; got {targets!r}")
    for c, f in enumerate(FINGERS):
        abd = index[f"{f}_abduction_joint"]
        flex = [index[j] for j in rows[f][1:]]
        if f == "thumb":
            # eq. 5.23: the thumb's abduction is driven too, b_abd z_5 (from 0, inside limits)
            offset[abd] = float(np.clip(0.0, *lim[abd]))
            M[abd, c] = lim[abd, 1] - offset[abd]
        else:
            # eq. 5.22: a_abd = 0, abduction kept fixed at the centre of its range
            offset[abd] = float(lim[abd].mean())
        base = np.clip(0.0, lim[flex, 0], lim[flex, 1])
        offset[flex] = base
        # one shared factor a_flx^i (b_flx): the smallest range, so no joint leaves its limits
        M[flex, c] = float(np.min(lim[flex, 1] - base))
    return offset, M


@dataclass
class StuckSensorDetector:
    """Flags channels whose reading has not changed over the last ``window`` samples.

    Parameters
    ----------
    window : int, default 100
        Samples (1 s at the glove's 100 Hz).
    tolerance : float, default 0.0
        A channel is stuck when its peak-to-peak over the window is ``<= tolerance`` volts.
    names : tuple of str
        Channel names used in the warning.
    """

    window: int = 100
    tolerance: float = 0.0
    names: tuple[str, ...] = FINGERS
    _buf: deque = field(default_factory=deque, init=False, repr=False)
    _flagged: set = field(default_factory=set, init=False, repr=False)

    def update(self, V: np.ndarray) -> list[str]:
        """Add samples ``(n, c)``; warn (once per episode) and return the stuck channels."""
        for row in np.atleast_2d(V):
            self._buf.append(np.asarray(row, dtype=float))
            if len(self._buf) > self.window:
                self._buf.popleft()
        if len(self._buf) < self.window:
            return []
        B = np.stack(self._buf)
        stuck_idx = np.flatnonzero(np.ptp(B, axis=0) <= self.tolerance)
        stuck = [self.names[i] for i in stuck_idx]
        new = [s for s in stuck if s not in self._flagged]
        self._flagged = set(stuck)
        if new:
            warnings.warn(
                f"glove sensor(s) {', '.join(new)} stuck: the reading stayed at "
                f"{', '.join(f'{B[-1, self.names.index(s)]:.4g} V' for s in new)} for "
                f"{self.window} samples (peak-to-peak <= {self.tolerance:g} V); their joint "
                f"angles are not live. Check the wiring of those channels",
                StuckSensorWarning, stacklevel=2)
        return stuck

    def reset(self) -> None:
        """Forget the window (e.g. after a stream restart)."""
        self._buf.clear()
        self._flagged.clear()
