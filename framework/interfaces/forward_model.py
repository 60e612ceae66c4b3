"""Forward models p(x_{t+1} | x_t, u_t) with predictive uncertainty (chapters 3 and 7).

Convention (every ``forward_model`` follows it)
-----------------------------------------------
A forward model predicts the **state change** ``delta = x_{t+1} - x_t`` in the coordinates
of the state itself, as a Gaussian with diagonal covariance: ``predict(x, u)`` returns its
mean and variance, each ``(B, dx)``. The next state is ``x + mean``. Angular state
dimensions (``TransitionDataset.angle_dims``, e.g. ``theta`` of a pushed box) have their
change wrapped to ``[-pi, pi)``. For pushing (thesis section 7.2.1) the state is the box
pose ``x = [x, y, theta]`` in the world (table) frame and the action ``u = [px, py, a]`` is
given in the object frame; the change is expressed in the world frame, so a controller
adds it to the state without rotating anything (a model may work in the object frame
internally, as ``physics`` does, and rotate its prediction out).

Two call levels (as in pytorch_kinematics / pytorch_mppi):

* :meth:`BaseForwardModel.predict` is forgiving: numpy or torch, one sample ``(dx,)`` or a
  batch ``(B, dx)``; returns the input's type (and, for torch, its device and dtype).
* :meth:`BaseForwardModel.predict_tensor` is the fast path for controllers: ``(B, dx)`` and
  ``(B, du)`` torch tensors in, tensors out on the same device, no numpy round trip for
  torch-native models, and the finiteness checks can be turned off;
  :meth:`BaseForwardModel.next_state_tensor` adds the change to the state.

Model files are ``.npz`` archives of plain arrays plus JSON metadata (model type, schema
versions, parameters); they are read with ``allow_pickle=False`` and never execute code.
This module does not import torch (it is imported lazily where tensors are handled).
"""

from __future__ import annotations

import sys
from abc import abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from mantra.component import Component
from mantra.errors import ModelFileError, NotFittedError, PredictionError, ValidationError
from mantra.npz_file import read_npz, write_npz

#: version of the forward-model file container written by :meth:`BaseForwardModel.save`
FORMAT_VERSION = 1
#: version of the transition-dataset file layout (:meth:`TransitionDataset.save`)
DATASET_VERSION = 1
_FORMAT = "mantra.forward_model"


def _is_tensor(a: Any) -> bool:
    """True for a torch tensor, without importing torch."""
    torch = sys.modules.get("torch")
    return torch is not None and isinstance(a, torch.Tensor)


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to ``[-pi, pi)``."""
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


def _matrix(a: Any, field: str) -> np.ndarray:
    """A finite float64 ``(n, d)`` array, else ValidationError naming ``field``."""
    if _is_tensor(a):
        a = a.detach().cpu().numpy()
    if np.iscomplexobj(a):
        raise ValidationError(f"dataset field {field!r} holds complex numbers; states and "
                              "actions are real")
    try:
        m = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValidationError(f"dataset field {field!r} is not numeric ({exc})") from None
    if m.ndim != 2:
        raise ValidationError(
            f"dataset field {field!r} must be a 2-D array of shape (n, d); got shape {m.shape}"
        )
    bad = ~np.isfinite(m)
    if bad.any():
        rows = np.unique(np.nonzero(bad)[0])
        raise ValidationError(
            f"dataset field {field!r} contains NaN or infinite values in {rows.size} row(s), "
            f"first at row {int(rows[0])}: {m[rows[0]].tolist()}; drop or repair those rows"
        )
    return np.ascontiguousarray(m)


@dataclass(frozen=True)
class TransitionDataset:
    """Transitions ``(x_t, u_t, x_{t+1})`` a forward model is fitted on.

    Parameters
    ----------
    X : array of shape (n, dx)
        States ``x_t``.
    U : array of shape (n, du)
        Actions ``u_t``.
    X_next : array of shape (n, dx)
        Next states ``x_{t+1}``.
    angle_dims : tuple of int, default ()
        State columns that are angles; their change is wrapped to ``[-pi, pi)``.

    Raises
    ------
    ValidationError
        NaN/inf values, fewer than two samples, or mismatched shapes; the message names
        the field at fault.
    """

    X: np.ndarray
    U: np.ndarray
    X_next: np.ndarray
    angle_dims: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        X, U, Xn = _matrix(self.X, "X"), _matrix(self.U, "U"), _matrix(self.X_next, "X_next")
        if not (X.shape[0] == U.shape[0] == Xn.shape[0]):
            raise ValidationError(
                f"dataset fields must have the same number of rows; got X {X.shape[0]}, "
                f"U {U.shape[0]}, X_next {Xn.shape[0]}"
            )
        if Xn.shape[1] != X.shape[1]:
            raise ValidationError(
                f"dataset field 'X_next' has {Xn.shape[1]} columns but 'X' has {X.shape[1]}; "
                "next states must have the state's dimension"
            )
        if X.shape[0] < 2:
            raise ValidationError(
                f"dataset field 'X' has {X.shape[0]} sample(s); a forward model needs at least 2"
            )
        if X.shape[1] < 1 or U.shape[1] < 1:
            raise ValidationError(
                f"dataset fields 'X' and 'U' need at least one column; got {X.shape}, {U.shape}"
            )
        dims = tuple(int(d) for d in self.angle_dims)
        if any(d < 0 or d >= X.shape[1] for d in dims) or len(set(dims)) != len(dims):
            raise ValidationError(
                f"dataset field 'angle_dims' must list distinct state columns in "
                f"[0, {X.shape[1]}); got {list(self.angle_dims)}"
            )
        object.__setattr__(self, "X", X)
        object.__setattr__(self, "U", U)
        object.__setattr__(self, "X_next", Xn)
        object.__setattr__(self, "angle_dims", dims)

    @property
    def n(self) -> int:
        """Number of transitions."""
        return int(self.X.shape[0])

    @property
    def dx(self) -> int:
        """State dimension."""
        return int(self.X.shape[1])

    @property
    def du(self) -> int:
        """Action dimension."""
        return int(self.U.shape[1])

    @property
    def delta(self) -> np.ndarray:
        """State changes ``X_next - X`` ``(n, dx)``, angle columns wrapped."""
        return state_change(self.X, self.X_next, self.angle_dims)

    @property
    def inputs(self) -> np.ndarray:
        """Model inputs ``h = [x_t, u_t]`` ``(n, dx + du)`` (section 7.2.1)."""
        return np.concatenate([self.X, self.U], axis=1)

    def subset(self, index: Any) -> TransitionDataset:
        """The transitions selected by ``index`` (boolean mask or integer indices)."""
        return TransitionDataset(self.X[index], self.U[index], self.X_next[index],
                                 self.angle_dims)

    def save(self, path: Any) -> Path:
        """Write the dataset to ``path`` (``.npz`` with JSON metadata; no pickle)."""
        meta = {"format": "mantra.transitions", "schema_version": DATASET_VERSION,
                "angle_dims": list(self.angle_dims)}
        return write_npz(path, {"X": self.X, "U": self.U, "X_next": self.X_next}, meta)

    @classmethod
    def load(cls, path: Any) -> TransitionDataset:
        """Read a dataset written by :meth:`save`; :class:`ModelFileError` if unusable."""
        arrays, meta = read_npz(path, "transition dataset")
        if meta.get("format") != "mantra.transitions":
            raise ModelFileError(
                f"file {str(path)!r} is not a mantra transition dataset "
                f"(format {meta.get('format')!r}); write one with TransitionDataset.save"
            )
        if meta.get("schema_version") != DATASET_VERSION:
            raise ModelFileError(
                f"dataset file {str(path)!r} has schema version {meta.get('schema_version')!r};"
                f" this mantra reads version {DATASET_VERSION}"
            )
        try:
            return cls(arrays["X"], arrays["U"], arrays["X_next"],
                       tuple(meta.get("angle_dims", ())))
        except KeyError as exc:
            raise ModelFileError(f"dataset file {str(path)!r} lacks array {exc}") from None


def state_change(X: np.ndarray, X_next: np.ndarray, angle_dims: tuple[int, ...] = ()
                 ) -> np.ndarray:
    """``X_next - X`` ``(n, dx)`` with the ``angle_dims`` columns wrapped to ``[-pi, pi)``."""
    d = np.asarray(X_next, dtype=np.float64) - np.asarray(X, dtype=np.float64)
    if angle_dims:
        d[:, list(angle_dims)] = wrap_angle(d[:, list(angle_dims)])
    return d


def as_dataset(data: Any) -> TransitionDataset:
    """A :class:`TransitionDataset` from itself or a tuple ``(X, U, X_next)``."""
    if isinstance(data, TransitionDataset):
        return data
    if isinstance(data, (tuple, list)) and len(data) == 3:
        return TransitionDataset(*data)
    raise ValidationError(
        f"fit() needs a TransitionDataset(X, U, X_next) (or a tuple of those three arrays); "
        f"got {type(data).__name__}"
    )



def read_model_type(path: Any) -> tuple[str, int]:
    """``(model_type, schema_version)`` of a forward-model file, to pick the class that
    loads it (``mantra.registry.get("forward_model", model_type).load(path)``)."""
    _, meta = read_npz(path, "forward model")
    if meta.get("format") != _FORMAT:
        raise ModelFileError(f"file {str(path)!r} is not a mantra forward model file")
    return str(meta.get("model_type")), int(meta.get("schema_version", -1))


class BaseForwardModel(Component):
    """Base of ``forward_model`` components (sklearn-style estimators).

    ``fit(dataset)`` returns ``self``; learned attributes end in ``_`` (``dx_``, ``du_``,
    ``angle_dims_``); using a model before ``fit`` raises :class:`NotFittedError`.

    Subclasses implement ``_fit(dataset)``, ``_get_state()``/``_set_state()`` for files,
    and at least one of ``_predict_numpy`` (numpy-native models) or ``_predict_torch``
    (torch-native models); the other is derived by converting at the boundary.
    """

    kind: ClassVar[str] = "forward_model"
    #: version of this model type's saved state; bump when ``_get_state`` changes
    schema_version: ClassVar[int] = 1
    #: parameters the conformance suite builds the model with (small training budgets)
    check_params: ClassVar[dict[str, Any]] = {}

    @classmethod
    def params_from_push_world(cls, *, box_size: tuple[float, float] | None,
                               pusher_radius: float, push_length: float) -> dict[str, Any]:
        """Parameters this model takes from the push world it is trained for: the
        pushed box's ``[width, height]`` (None for a non-box object), the pusher radius and
        the pusher's travel per push (m). Learned models take nothing (the default); a
        model that simulates the push (``physics``) takes the geometry. The push pipeline
        applies these over the model's ``Params`` defaults and under the user's params."""
        return {}

    # -- fitting ----------------------------------------------------------------------

    def fit(self, dataset: Any, progress: Callable[[int, int], None] | None = None
            ) -> BaseForwardModel:
        """Fit on a :class:`TransitionDataset` (or a tuple ``(X, U, X_next)``).

        Parameters
        ----------
        dataset : TransitionDataset
            ``X (n, dx)``, ``U (n, du)``, ``X_next (n, dx)``; at least two samples.
        progress : callable ``(done, total)``, optional
            Called as training advances (epochs, optimiser iterations), for models whose
            training takes a while; :meth:`report_progress` is how a model calls it.

        Returns
        -------
        self
        """
        ds = as_dataset(dataset)
        self.dx_, self.du_, self.angle_dims_ = ds.dx, ds.du, ds.angle_dims
        self.fitted_ = False
        self._progress = progress
        try:
            self._fit(ds)
        finally:
            self._progress = None
        self.fitted_ = True
        return self

    def report_progress(self, done: int, total: int) -> None:
        """Tell the caller of :meth:`fit` how far training is (no-op without a callback)."""
        cb = getattr(self, "_progress", None)
        if cb is not None:
            cb(done, total)

    @abstractmethod
    def _fit(self, dataset: TransitionDataset) -> None:
        """Learn from ``dataset`` (already validated; ``dx_``/``du_`` are set)."""

    # -- prediction -------------------------------------------------------------------

    def predict(self, x: Any, u: Any) -> tuple[Any, Any]:
        """Mean and variance of the state change ``x_{t+1} - x_t``.

        Parameters
        ----------
        x : array or tensor of shape (B, dx) or (dx,)
            States.
        u : array or tensor of shape (B, du) or (du,)
            Actions.

        Returns
        -------
        mean, variance : arrays (or tensors, if the input was) of shape (B, dx) or (dx,)
            Variance is > 0 and includes every uncertainty the model represents.
        """
        self._check_fitted()
        if _is_tensor(x) or _is_tensor(u):
            if not (_is_tensor(x) and _is_tensor(u)):
                raise ValidationError("x and u must both be numpy arrays or both torch tensors")
            single = x.dim() == 1 and u.dim() == 1
            xb, ub = (x[None], u[None]) if single else (x, u)
            m, v = self.predict_tensor(xb, ub)
            return (m[0], v[0]) if single else (m, v)
        X = np.asarray(x, dtype=np.float64)
        U = np.asarray(u, dtype=np.float64)
        single = X.ndim == 1 and U.ndim == 1
        if single:
            X, U = X[None], U[None]
        self._check_shapes(X.shape, U.shape)
        self._check_finite_numpy(X, U)
        mean, var = self._predict_numpy(X, U)
        mean, var = np.asarray(mean, dtype=np.float64), np.asarray(var, dtype=np.float64)
        self._check_outputs_numpy(mean, var, X, U)
        return (mean[0], var[0]) if single else (mean, var)

    def predict_tensor(self, x: Any, u: Any, *, check_finite: bool = True) -> tuple[Any, Any]:
        """Fast path: mean and variance of the state change for torch tensors.

        Parameters
        ----------
        x : tensor of shape (B, dx)
        u : tensor of shape (B, du)
            On the same device; the result is on that device, in ``x``'s dtype.
        check_finite : bool, default True
            Reject NaN inputs and report NaN outputs (one device sync each); controllers
            that guarantee finite inputs may turn it off.

        Returns
        -------
        mean, variance : tensors of shape (B, dx)
        """
        self._check_fitted()
        if not (_is_tensor(x) and _is_tensor(u)):
            raise ValidationError(
                f"predict_tensor() needs torch tensors; got {type(x).__name__} and "
                f"{type(u).__name__} (use predict() for numpy arrays)"
            )
        if x.dim() != 2 or u.dim() != 2:
            raise ValidationError(
                f"predict_tensor() needs x (B, {self.dx_}) and u (B, {self.du_}); got "
                f"{tuple(x.shape)} and {tuple(u.shape)}"
            )
        self._check_shapes(tuple(x.shape), tuple(u.shape))
        if x.device != u.device:
            raise ValidationError(f"x is on {x.device} but u is on {u.device}; use one device")
        dtype = x.dtype if x.is_floating_point() else None
        if check_finite:
            import torch

            if not bool(torch.isfinite(x).all()) or not bool(torch.isfinite(u).all()):
                self._check_finite_numpy(x.detach().cpu().double().numpy(),
                                         u.detach().cpu().double().numpy())
        mean, var = self._predict_torch(x, u)
        if dtype is not None:
            mean, var = mean.to(dtype), var.to(dtype)
        if check_finite:
            import torch

            if not bool(torch.isfinite(mean).all()) or not bool((var > 0).all()) or \
                    not bool(torch.isfinite(var).all()):
                self._check_outputs_numpy(mean.detach().cpu().double().numpy(),
                                          var.detach().cpu().double().numpy(),
                                          x.detach().cpu().double().numpy(),
                                          u.detach().cpu().double().numpy())
        return mean, var

    def next_state_tensor(self, x: Any, u: Any, *, check_finite: bool = True
                          ) -> tuple[Any, Any]:
        """``x + mean`` (angle columns wrapped to ``[-pi, pi)``) and the variance of the
        change, for ``(B, dx)``/``(B, du)`` tensors: a ``dynamics(state, action)`` for
        sampling controllers."""
        mean, var = self.predict_tensor(x, u, check_finite=check_finite)
        nxt = x + mean
        if self.angle_dims_:
            import math

            cols = list(self.angle_dims_)
            nxt[:, cols] = (nxt[:, cols] + math.pi) % (2 * math.pi) - math.pi
        return nxt, var

    def _predict_numpy(self, X: np.ndarray, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(B, dx)`` mean and variance for float64 arrays; default: via ``_predict_torch``."""
        if type(self)._predict_torch is BaseForwardModel._predict_torch:
            raise TypeError(f"{type(self).__name__} must implement _predict_numpy or "
                            "_predict_torch")
        import torch

        with torch.no_grad():
            m, v = self._predict_torch(torch.from_numpy(X), torch.from_numpy(U))
        return m.detach().cpu().double().numpy(), v.detach().cpu().double().numpy()

    def _predict_torch(self, x: Any, u: Any) -> tuple[Any, Any]:
        """``(B, dx)`` mean and variance for tensors; default: via ``_predict_numpy``."""
        if type(self)._predict_numpy is BaseForwardModel._predict_numpy:
            raise TypeError(f"{type(self).__name__} must implement _predict_numpy or "
                            "_predict_torch")
        import torch

        m, v = self._predict_numpy(x.detach().cpu().double().numpy(),
                                   u.detach().cpu().double().numpy())
        return (torch.as_tensor(m, device=x.device), torch.as_tensor(v, device=x.device))

    # -- checks -----------------------------------------------------------------------

    def _check_fitted(self) -> None:
        if not getattr(self, "fitted_", False):
            raise NotFittedError(
                f"this {self.kind} {self.name!r} is not fitted yet; call "
                "fit(TransitionDataset(X, U, X_next)) first, or load a saved model"
            )

    def _check_shapes(self, xs: tuple[int, ...], us: tuple[int, ...]) -> None:
        if len(xs) != 2 or len(us) != 2 or xs[1] != self.dx_ or us[1] != self.du_ \
                or xs[0] != us[0]:
            raise ValidationError(
                f"{self.kind} {self.name!r} was fitted on states of dimension {self.dx_} and "
                f"actions of dimension {self.du_}; predict() needs x (B, {self.dx_}) and "
                f"u (B, {self.du_}) with the same B (or one sample each); got x {xs}, u {us}"
            )

    def _check_finite_numpy(self, X: np.ndarray, U: np.ndarray) -> None:
        for name, a in (("x", X), ("u", U)):
            bad = ~np.all(np.isfinite(a), axis=1)
            if bad.any():
                i = int(np.argmax(bad))
                raise ValidationError(
                    f"{name} contains NaN or infinite values in {int(bad.sum())} row(s), first "
                    f"at row {i}: {a[i].tolist()}; forward models need finite states and actions"
                )

    def _check_outputs_numpy(self, mean: np.ndarray, var: np.ndarray, X: np.ndarray,
                             U: np.ndarray) -> None:
        B = X.shape[0]
        if mean.shape != (B, self.dx_) or var.shape != (B, self.dx_):
            raise PredictionError(
                f"{self.kind} {self.name!r} returned mean {mean.shape} and variance "
                f"{var.shape}; expected ({B}, {self.dx_}) each"
            )
        bad = ~(np.all(np.isfinite(mean), axis=1) & np.all(np.isfinite(var), axis=1)
                & np.all(var > 0, axis=1))
        if bad.any():
            i = int(np.argmax(bad))
            raise PredictionError(
                f"{self.kind} {self.name!r} predicted NaN, infinite or non-positive variance "
                f"for {int(bad.sum())} of {B} input(s); first offending input x={X[i].tolist()}"
                f", u={U[i].tolist()} gave mean={mean[i].tolist()}, variance={var[i].tolist()}"
                "; check the training data scale or refit the model"
            )

    # -- files ------------------------------------------------------------------------

    @abstractmethod
    def _get_state(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Learned state as plain arrays and JSON-serialisable metadata."""

    @abstractmethod
    def _set_state(self, arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
        """Restore what :meth:`_get_state` returned (``dx_``/``du_`` are set)."""

    def save(self, path: Any) -> Path:
        """Save to ``path`` (``.npz`` of arrays + JSON metadata with model type and schema
        versions; no pickle). Returns the path written."""
        self._check_fitted()
        arrays, state_meta = self._get_state()
        meta = {
            "format": _FORMAT, "format_version": FORMAT_VERSION,
            "model_type": self.name, "schema_version": self.schema_version,
            "params": self.params.model_dump(mode="json"),
            "dx": self.dx_, "du": self.du_, "angle_dims": list(self.angle_dims_),
            "state": state_meta,
        }
        return write_npz(path, arrays, meta)

    @classmethod
    def load(cls, path: Any) -> BaseForwardModel:
        """Load a model written by :meth:`save` of this model type.

        Raises
        ------
        ModelFileError
            Missing or corrupt file, or a file of another model type or schema version
            (the message names both).
        """
        arrays, meta = read_npz(path, "forward model", allow_nan=False)
        if meta.get("format") != _FORMAT:
            raise ModelFileError(
                f"file {str(path)!r} is not a mantra forward model file (format "
                f"{meta.get('format')!r}); save one with model.save(path)"
            )
        got_type, got_ver = meta.get("model_type"), meta.get("schema_version")
        if meta.get("format_version") != FORMAT_VERSION or got_type != cls.name or \
                got_ver != cls.schema_version:
            raise ModelFileError(
                f"forward model file {str(path)!r} holds model type {got_type!r} schema "
                f"version {got_ver!r} (format {meta.get('format_version')!r}); "
                f"{cls.__name__}.load reads model type {cls.name!r} schema version "
                f"{cls.schema_version} (format {FORMAT_VERSION}); load it with "
                f"mantra.registry.get('forward_model', {got_type!r}).load(path) or re-save it"
            )
        try:
            obj = cls(**meta["params"])
            obj.dx_, obj.du_ = int(meta["dx"]), int(meta["du"])
            obj.angle_dims_ = tuple(int(d) for d in meta["angle_dims"])
            obj._set_state(arrays, meta["state"])
        except ModelFileError:
            raise
        except Exception as exc:  # missing keys, wrong shapes: a corrupt file
            raise ModelFileError(
                f"forward model file {str(path)!r} ({got_type!r}) is corrupt or incomplete "
                f"({type(exc).__name__}: {exc}); re-save the model"
            ) from None
        obj.fitted_ = True
        return obj


def param_error(model: str, name: str, constraint: str, got: Any) -> ValidationError:
    """The sklearn-style parameter message, as a :class:`ValidationError`."""
    return ValidationError(
        f"The {name!r} parameter of forward model {model!r} must be {constraint}. "
        f"Got {got!r} instead."
    )
