"""Glove calibration estimators (thesis section 5.4, eq. 5.24-5.25).

- :class:`TwoPoseCalibration`: the hand fully open, then fully closed; the mean reading of
  each finger in each pose gives its ``V_min``/``V_max`` (the limits of eq. 5.22-5.24).
- :class:`LinearCalibration`: eq. 5.25, ``theta_calibrated = alpha_a theta_raw + alpha_b``
  by least squares (the maximum-likelihood fit under Gaussian errors, as the thesis says:
  "via the MLE method").

Both follow the estimator conventions: ``__init__`` stores parameters, ``fit`` returns
``self``, fitted state ends in ``_``, use before ``fit`` raises
:class:`~mantra.errors.NotFittedError`. ``save``/``load`` write one ``.npz`` with the
arrays and the JSON metadata (kind, parameters, schema version) embedded as bytes, so a
file is read with ``allow_pickle=False`` and loading never executes code.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from mantra.errors import ModelFileError, NotFittedError, ValidationError
from mantra.glove.mapping import FINGERS, check_readings, check_voltage_range, normalise
from mantra.npz_file import read_npz, write_npz

SCHEMA_VERSION = 1


class _SavedEstimator(ABC):
    """Shared ``save``/``load`` and fitted-state checks."""

    file_kind: ClassVar[str] = ""
    fitted_attrs: ClassVar[tuple[str, ...]] = ()

    @abstractmethod
    def _params(self) -> dict[str, Any]:
        """The constructor keywords, saved with the fitted state."""

    def _check_fitted(self) -> None:
        if not all(hasattr(self, a) for a in self.fitted_attrs):
            raise NotFittedError(
                f"this {type(self).__name__} is not fitted yet; call fit(...) first (or "
                f"{type(self).__name__}.load(path))"
            )

    def save(self, path: str | Path) -> Path:
        """Write the fitted state to ``path`` (``.npz``, JSON metadata inside, no pickle)."""
        self._check_fitted()
        p = Path(path)
        if p.suffix != ".npz":
            p = p.with_name(p.name + ".npz")
        meta = {"kind": self.file_kind, "schema_version": SCHEMA_VERSION,
                "params": self._params(), "channels": list(getattr(self, "channels_", []))}
        payload = {a: np.asarray(getattr(self, a), dtype=np.float64)
                   for a in self.fitted_attrs if a != "channels_"}
        p.parent.mkdir(parents=True, exist_ok=True)
        return write_npz(p, payload, meta)

    @classmethod
    def load(cls, path: str | Path) -> Any:
        """Read a file written by :meth:`save`.

        Raises
        ------
        ModelFileError
            Missing, corrupt, of another kind or of another schema version.
        """
        p = Path(path)
        arrays, meta = read_npz(p, "glove calibration",
                                f"write one with 'mantra glove calibrate --out {p}'")
        if meta.get("schema_version") != SCHEMA_VERSION:
            got = meta.get("schema_version")
            raise ModelFileError(f"calibration file {str(p)!r} has schema version {got!r}; "
                                 f"this mantra reads version {SCHEMA_VERSION}")
        if meta.get("kind") != cls.file_kind:
            raise ModelFileError(f"calibration file {str(p)!r} holds a {meta.get('kind')!r}, "
                                 f"not a {cls.file_kind!r}")
        missing = [a for a in cls.fitted_attrs if a != "channels_" and a not in arrays]
        if missing:
            raise ModelFileError(f"calibration file {str(p)!r} lacks arrays {missing}")
        obj = cls(**meta.get("params", {}))
        for a in cls.fitted_attrs:
            if a == "channels_":
                setattr(obj, a, tuple(meta.get("channels", [])))
            else:
                setattr(obj, a, arrays[a])
        return obj


class TwoPoseCalibration(_SavedEstimator):
    """Per-finger open and closed voltages from two held poses (thesis section 5.4).

    Parameters
    ----------
    min_span : float, default 0.01
        Smallest accepted ``|V_closed - V_open|`` (volts) of a finger.
    min_snr : float, default 3.0
        The span must also exceed ``min_snr`` times the readings' noise SD in the poses:
        a finger whose open and closed readings overlap within noise is rejected.

    Attributes
    ----------
    v_open_, v_closed_ : array of shape (c,)
        Mean voltage per channel in each pose.
    noise_ : array of shape (c,)
        Pooled standard deviation of the readings within the poses.
    channels_ : tuple of str
    """

    file_kind: ClassVar[str] = "glove_two_pose_calibration"
    fitted_attrs: ClassVar[tuple[str, ...]] = ("v_open_", "v_closed_", "noise_", "channels_")

    def __init__(self, min_span: float = 0.01, min_snr: float = 3.0) -> None:
        if not (min_span > 0 and min_snr >= 0):
            raise ValidationError(f"TwoPoseCalibration needs min_span > 0 and min_snr >= 0; "
                                  f"got min_span={min_span!r}, min_snr={min_snr!r}")
        self.min_span = float(min_span)
        self.min_snr = float(min_snr)

    def _params(self) -> dict[str, Any]:
        return {"min_span": self.min_span, "min_snr": self.min_snr}

    def fit(self, V_open: Any, V_closed: Any,
            channels: tuple[str, ...] | None = None) -> TwoPoseCalibration:
        """Fit from readings of the open hand ``(n, c)`` and the closed hand ``(m, c)``.

        Raises
        ------
        ValidationError
            Bad shapes or values; a channel whose open and closed readings coincide.
        """
        a = np.asarray(V_open, dtype=float)
        c = a.shape[-1] if a.ndim else 0
        names = tuple(channels) if channels is not None else (
            FINGERS if c == len(FINGERS) else tuple(f"ch{i}" for i in range(c)))
        Vo = check_readings(V_open, c, "open-pose readings")
        Vc = check_readings(V_closed, c, "closed-pose readings")
        if len(names) != c:
            raise ValidationError(f"{len(names)} channel names for {c} channels")
        vo, vc = Vo.mean(0), Vc.mean(0)
        check_voltage_range(vo, vc, self.min_span, names)
        noise = np.sqrt(0.5 * (Vo.var(0) + Vc.var(0)))
        weak = np.flatnonzero(np.abs(vc - vo) <= self.min_snr * noise)
        if weak.size:
            raise ValidationError(
                "calibration: the open and closed readings overlap within noise for "
                + ", ".join(f"{names[i]} (span {abs(vc[i] - vo[i]):.4g} V, noise SD "
                            f"{noise[i]:.4g} V)" for i in weak)
                + f"; need span > {self.min_snr:g} x noise. Close the hand fully, or check the "
                  "sensor's seating on the finger")
        self.v_open_, self.v_closed_, self.noise_ = vo, vc, noise
        self.channels_ = names
        return self

    def transform(self, V: Any, tolerance: float = 0.02,
                  on_out_of_range: Any = "raise") -> np.ndarray:
        """Normalised flexion ``z (n, c)`` in [0, 1] (see :func:`~mantra.glove.mapping.normalise`)."""
        self._check_fitted()
        X = check_readings(V, len(self.v_open_), "glove readings")
        return normalise(X, self.v_open_, self.v_closed_, tolerance=tolerance,
                         on_out_of_range=on_out_of_range, names=self.channels_)


class LinearCalibration(_SavedEstimator):
    """Eq. 5.25: ``theta_calibrated = alpha_a theta_raw + alpha_b``, one line per channel.

    Fitted by ordinary least squares, the MLE under i.i.d. Gaussian errors.

    Attributes
    ----------
    coef_ : array of shape (c,)
        ``alpha_a`` per channel.
    intercept_ : array of shape (c,)
        ``alpha_b`` per channel.
    residual_sd_ : array of shape (c,)
        Standard deviation of the training residuals.
    n_samples_ : array of shape ()
    """

    file_kind: ClassVar[str] = "glove_linear_calibration"
    fitted_attrs: ClassVar[tuple[str, ...]] = ("coef_", "intercept_", "residual_sd_",
                                               "n_samples_")

    def __init__(self, min_spread: float = 1e-6) -> None:
        if not min_spread > 0:
            raise ValidationError(f"LinearCalibration needs min_spread > 0; got {min_spread!r}")
        self.min_spread = float(min_spread)

    def _params(self) -> dict[str, Any]:
        return {"min_spread": self.min_spread}

    @staticmethod
    def _as_2d(x: Any, what: str) -> np.ndarray:
        a = np.asarray(x, dtype=float)
        if a.ndim == 1:
            a = a[:, None]
        if a.ndim != 2 or a.shape[0] == 0:
            raise ValidationError(f"{what} must have shape (n,) or (n, c) with n >= 1; got "
                                  f"shape {np.shape(x)}")
        if not np.all(np.isfinite(a)):
            raise ValidationError(f"{what} contain NaN or infinite values")
        return a

    def fit(self, theta_raw: Any, theta_true: Any) -> LinearCalibration:
        """Least-squares fit of eq. 5.25.

        Parameters
        ----------
        theta_raw : array of shape (n,) or (n, c)
            Raw angles (eq. 5.24).
        theta_true : array of shape (n,) or (n, c)
            Ground-truth angles (the bench's commanded motor angle).
        """
        X = self._as_2d(theta_raw, "raw angles")
        Y = self._as_2d(theta_true, "ground-truth angles")
        if X.shape != Y.shape:
            raise ValidationError(f"raw angles {X.shape} and ground-truth angles {Y.shape} "
                                  f"must have the same shape")
        if X.shape[0] < 2:
            raise ValidationError("eq. 5.25 has two parameters: fit it on >= 2 samples")
        spread = X.std(0)
        if np.any(spread <= self.min_spread):
            raise ValidationError(
                f"the raw angles of channel(s) {np.flatnonzero(spread <= self.min_spread).tolist()} "
                f"do not vary (SD <= {self.min_spread:g}): a line cannot be fitted. Record the "
                f"whole range of motion")
        coef, icpt, sd = np.empty(X.shape[1]), np.empty(X.shape[1]), np.empty(X.shape[1])
        for c in range(X.shape[1]):
            A = np.stack([X[:, c], np.ones(len(X))], 1)
            (a, b), *_ = np.linalg.lstsq(A, Y[:, c], rcond=None)
            coef[c], icpt[c] = a, b
            sd[c] = float(np.std(Y[:, c] - (a * X[:, c] + b), ddof=2 if len(X) > 2 else 0))
        self.coef_, self.intercept_, self.residual_sd_ = coef, icpt, sd
        self.n_samples_ = np.asarray(float(len(X)))
        return self

    def predict(self, theta_raw: Any) -> np.ndarray:
        """Calibrated angles, same shape as ``theta_raw`` ((n,) or (n, c))."""
        self._check_fitted()
        a = np.asarray(theta_raw, dtype=float)
        X = self._as_2d(a, "raw angles")
        if X.shape[1] != len(self.coef_):
            raise ValidationError(f"raw angles have {X.shape[1]} channel(s); the calibration "
                                  f"was fitted on {len(self.coef_)}")
        out = X * self.coef_ + self.intercept_
        return out[:, 0] if a.ndim == 1 else out
