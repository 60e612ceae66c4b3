"""Contact query densities ``Q_i(s)`` for a new object (thesis Alg. 6, eq. 5.15).

For each link with a contact model: sample ``(v, r) ~ O``, then ``u ~ M_i(u | r)`` with
weight ``M_i(r)``, and ``s = v o u`` is a candidate world pose of the link. The weighted
samples are fitted by the same density plugin as the contact model: a GMM with ``K_Q``
kernels (eq. 5.15) or a KDE (one kernel per sample, as in Kopicki et al. 2015).

Section 5.6.1 uses ``K_Q = 5``. Our default is 15: the link poses of Alg. 6 lie on a
2-D surface (offset object surface) in 6-D, and five Gaussians spread over a whole box
penalise a finger 1 cm off the surface by less than 0.1 nat, so optimised grasps keep a
finger far from the object; with 15 the best grasps touch within ~2 mm at a scoring cost
that stays small (pass ``{"n_components": 5}`` for the thesis setting).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mantra import registry
from mantra.errors import ValidationError
from mantra.geometry import se3
from mantra.grasp.contact_model import GraspModel, make_density

#: query-density parameters per density when none are given
DEFAULT_QUERY_PARAMS: dict[str, dict[str, Any]] = {
    "gmm": {"n_components": 15, "reg_covar": 1e-6, "max_iter": 60},
    # fixed narrow kernels as in Kopicki et al. 2015 (5 mm, kappa = 400 ~ 0.1 rad): the
    # rule-of-thumb bandwidths of a few hundred 6-D samples are centimetres wide and put
    # the best grasps' fingers 1-2 cm off the surface
    "kde": {"position_bandwidth": 0.005, "rotation_concentration": 400.0},
}


@dataclass
class QueryModel:
    """The query densities ``Q_g = {Q_i}`` of one grasp model on one object.

    Attributes
    ----------
    grasp_model : GraspModel
    densities : dict of str -> BaseDensity
        ``Q_i`` over world poses ``(n, 7)`` of the link's query frame (pose density, no
        features): the link pose composed with :attr:`frames` ``[i]``.
    samples : dict of str -> array of shape (n, 7)
        The weighted samples of Alg. 6 each ``Q_i`` was fitted on (query-frame poses).
    weights : dict of str -> array of shape (n,)
        Their normalised weights ``M_i(r)``.
    frames : dict of str -> array of shape (7,)
        The query frame of each link in the link frame
        (:attr:`~mantra.grasp.contact_model.ContactModel.query_frame`, or the identity
        with ``query_frame="link"``); a link without an entry uses the link frame.

    Every sampler and scorer of ``Q_i`` goes through :meth:`to_query_frame` and
    :meth:`from_query_frame`, so the frame is used the same way by every density plugin.
    """

    grasp_model: GraspModel
    densities: dict[str, Any]
    samples: dict[str, np.ndarray] = field(default_factory=dict)
    weights: dict[str, np.ndarray] = field(default_factory=dict)
    frames: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def links(self) -> list[str]:
        return list(self.densities)

    def to_query_frame(self, link: str, link_poses: np.ndarray) -> np.ndarray:
        """World poses ``(n, 7)`` of ``link``'s query frame for world link poses ``(n, 7)``."""
        T = self.frames.get(link)
        if T is None:
            return np.asarray(link_poses, dtype=float)
        P = np.asarray(link_poses, dtype=float)
        return se3.compose(P, np.tile(T, (len(P), 1)))

    def from_query_frame(self, link: str, frame_poses: np.ndarray) -> np.ndarray:
        """World link poses ``(n, 7)`` whose query frames are at ``frame_poses`` ``(n, 7)``."""
        T = self.frames.get(link)
        if T is None:
            return np.asarray(frame_poses, dtype=float)
        P = np.asarray(frame_poses, dtype=float)
        return se3.compose(P, np.tile(se3.inverse(T[None])[0], (len(P), 1)))

    def log_density(self, link: str, link_poses: np.ndarray) -> np.ndarray:
        """``log Q_i`` of world link poses ``(n, 7)`` (eq. 5.17's term of link ``i``)."""
        return np.asarray(self.densities[link].score_samples(
            self.to_query_frame(link, link_poses)), dtype=float)

    def sample_link_poses(self, link: str, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` world link poses ``s ~ Q_i`` (Alg. 7 line 10), ``(n, 7)``."""
        return self.from_query_frame(link, self.densities[link].sample(n, rng)[:, :7])


def sample_link_poses(contact_model: Any, object_model: Any, n: int,
                      rng: np.random.Generator, feature_resolution: float = 0.25,
                      min_ess_fraction: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """Alg. 6: ``n`` weighted link poses ``s = v o u`` on the object.

    ``feature_resolution`` (in standard deviations of the sampled features) is the grid on
    which features are grouped before conditioning (see the code); 0 conditions on each
    sample's own feature.

    Returns
    -------
    poses : array of shape (n, 7)
    weights : array of shape (n,)
        ``M_i(r)`` normalised to sum to one, tempered if their effective sample size is
        below ``min_ess_fraction * n`` (see :func:`tempered_weights`).
    """
    V, R = object_model.sample(n, rng)  # (v, r) ~ O, line 7
    log_w = contact_model.feature_log_likelihood(R)  # w = M_i(r), line 9
    U = np.empty((n, 7))
    # line 8: u ~ M_i(u | r). condition(r) takes one feature vector and costs far more than
    # a sample, so features are grouped on a grid of `feature_resolution` standard
    # deviations and each group is conditioned once, on its mean feature. The conditional
    # varies smoothly with r, so at a quarter of a standard deviation this changes samples by
    # much less than the spread of M_i(u | r) itself.
    if feature_resolution > 0:
        scale = np.std(R, axis=0) * feature_resolution
        scale = np.where(scale > 1e-12, scale, 1.0)
        keys = np.floor(R / scale).astype(np.int64)
    else:
        keys = R
    _, inv = np.unique(keys, axis=0, return_inverse=True)
    inv = np.asarray(inv).reshape(-1)
    order = np.argsort(inv, kind="stable")
    bounds = np.flatnonzero(np.diff(inv[order])) + 1
    batched = getattr(contact_model.density, "sample_conditional", None)
    if batched is not None:  # every group at once (the GMM): same distributions
        starts = np.concatenate([[0], bounds])
        counts = np.diff(np.append(starts, n))
        r_means = np.add.reduceat(R[order], starts, axis=0) / counts[:, None]
        U[order] = batched(r_means, counts, rng)[:, :7]
    else:
        for rows in np.split(order, bounds):
            r_mean = R[rows].mean(axis=0)
            U[rows] = contact_model.conditional(r_mean).sample(len(rows), rng)[:, :7]
    S = se3.compose(V, U)  # line 10
    return S, tempered_weights(log_w, min_ess_fraction)


def tempered_weights(log_w: np.ndarray, min_ess_fraction: float = 0.1) -> np.ndarray:
    """Normalised weights ``w^tau`` with the largest ``tau`` in (0, 1] whose effective
    sample size ``(sum w)^2 / sum w^2`` is at least ``min_ess_fraction * n``.

    Beyond the thesis: when the object's features are unlike the demonstration's, the
    weights of Alg. 6 (line 9) can put all their mass on a handful of samples, and the
    query density is then fitted to one point. Tempering (as in sequential Monte Carlo)
    keeps the ranking of the samples and flattens the weights just enough; with
    well-matched features ``tau = 1`` and the weights are Alg. 6's own.
    """
    lw = np.where(np.isfinite(log_w), log_w, -np.inf)
    n = lw.shape[0]
    if not np.any(np.isfinite(lw)):
        return np.full(n, 1.0 / n)
    lw = lw - np.max(lw)

    def weights(tau: float) -> np.ndarray:
        w = np.exp(tau * lw)
        return w / w.sum()

    def ess(w: np.ndarray) -> float:
        return float(1.0 / np.sum(w * w))

    target = min_ess_fraction * n
    w = weights(1.0)
    if ess(w) >= target:
        return w
    lo, hi = 0.0, 1.0  # ess(lo) = n >= target > ess(hi)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if ess(weights(mid)) >= target:
            lo = mid
        else:
            hi = mid
    return weights(lo)


def fit_query_densities(grasp_model: GraspModel, object_model: Any, n_samples: int = 300,
                        rng: Any = None, params: dict[str, Any] | None = None,
                        feature_resolution: float = 0.25, density: str | None = None,
                        frame: str = "contact") -> QueryModel:
    """Fit ``Q_i`` for every contact model of ``grasp_model`` on ``object_model`` (eq. 5.15).

    Parameters
    ----------
    grasp_model : GraspModel
    object_model : ObjectModel
    n_samples : int, default 300
        ``N_Q``: samples of Alg. 6 per link.
    rng : Generator or int, optional
    params : dict, optional
        Parameters of the query density plugin, over :data:`DEFAULT_QUERY_PARAMS` when
        ``density`` is the same plugin (so ``{"n_components": 5}``, the thesis' K_Q,
        keeps the default regularisation and iteration limit). Default for gmm:
        ``K_Q = 15`` (see the module docstring for why it differs from section 5.6).
    feature_resolution : float, default 0.25
        See :func:`sample_link_poses`.
    density : str, optional
        Density plugin of the query densities; default: the contact models' density.
    frame : {"contact", "link"}, default "contact"
        The frame of each ``Q_i``: the contact model's query frame (centred on the
        demonstrated contact) or the link's URDF frame (as in the thesis, which does not
        say; ``SynthesisConfig.query_frame``).
    """
    if frame not in ("contact", "link"):
        raise ValidationError(f"frame must be 'contact' or 'link'; got {frame!r}")
    if n_samples < 10:
        raise ValidationError(f"n_samples must be >= 10 to fit a query density; got {n_samples}")
    g = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    name = density or grasp_model.density
    p = {**DEFAULT_QUERY_PARAMS.get(name, {}), **(params or {})}
    dens, samples, weights, frames = {}, {}, {}, {}
    for ln, cm in grasp_model.contact_models.items():
        S, w = sample_link_poses(cm, object_model, n_samples, g, feature_resolution)
        if frame == "contact":
            frames[ln] = np.asarray(cm.query_frame, dtype=float)
            S = se3.compose(S, np.tile(frames[ln], (len(S), 1)))
        q = dict(p)
        if "random_state" in _param_names(name) and "random_state" not in q:
            q["random_state"] = int(g.integers(2**31 - 1))
        # drop samples of negligible weight: they carry no mass but cost kernels (KDE)
        keep = w > 1e-8 * w.max()
        dens[ln] = make_density(name, q).fit(S[keep], sample_weight=w[keep])
        samples[ln], weights[ln] = S[keep], w[keep] / w[keep].sum()
    return QueryModel(grasp_model, dens, samples, weights, frames)


def _param_names(density: str) -> set[str]:
    return set(registry.get("density", density).Params.model_fields)
