"""Contact models, the hand-configuration model and learnt grasp models (thesis 5.2.2-5.2.3).

For every hand link ``L_i`` touching the object at the demonstrated grasp, the contact
model ``M_i`` is a joint density over ``x = (u, r)``: the link pose ``u`` relative to the
frame ``v`` of a nearby object point (eq. 5.11) and that point's feature ``r`` (eq. 5.10).
``M_i(u|r)`` (eq. 5.12) and ``M_i(r)`` (eq. 5.13) are its conditional and marginal. The
density is a ``density`` plugin chosen by name (``gmm`` as in the thesis, ``kde`` as in
Kopicki et al. 2015).

The hand-configuration model ``C(h_c)`` (eq. 5.14) is a kernel density over the line
through the pre-grasp and grasp configurations, extrapolated past the grasp.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mantra import registry
from mantra.errors import ModelFileError, ValidationError
from mantra.geometry import se3
from mantra.geometry.features import ObjectModel
from mantra.geometry.hand_surface import link_surface, world_link_poses
from mantra.geometry.pointcloud import load_point_cloud
from mantra.grasp.demonstration import load_demonstration, read_demonstration_hand
from mantra.npz_file import read_npz, write_npz

#: 2: each contact model records its query frame (ContactModel.query_frame); version-1
#: files load with the link frame
SCHEMA_VERSION = 2
IDENTITY = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])

#: parameters of the contact density when none are given (thesis 5.6.1: K = 2 for GMMs)
DEFAULT_DENSITY_PARAMS: dict[str, dict[str, Any]] = {
    "gmm": {"n_components": 2, "random_state": 0, "reg_covar": 1e-6},
    # fixed narrow kernels as in Kopicki et al. 2015 (5 mm, kappa = 400 ~ 0.1 rad): the
    # rule-of-thumb bandwidths of a few hundred 6-D samples are centimetres wide and put
    # the best grasps' fingers 1-2 cm off the surface
    "kde": {"position_bandwidth": 0.005, "rotation_concentration": 400.0},
}


def as_object_model(cloud: Any, radius: float = 0.01, normals: Any = None) -> Any:
    """An :class:`~mantra.geometry.features.ObjectModel` from a cloud (or itself).

    ``cloud`` is a sensed :class:`~mantra.interfaces.sensor.PointCloud` (anything with
    ``points``, ``view_index`` and ``camera_positions``), an array ``(N, 3)``, a tuple
    ``(points, normals)``, a cloud file path (``.npz``/``.ply``/``.pcd``, see
    :func:`mantra.geometry.pointcloud.load_point_cloud`) or an object model (anything
    with ``frames`` and ``features``, returned unchanged).

    Normals of a sensed cloud are oriented towards the camera that saw each point
    (right on concave parts too, e.g. a mug's inner wall); clouds without sensor
    origins (arrays, files) fall back to orienting them away from the centroid.
    """
    if hasattr(cloud, "frames") and hasattr(cloud, "features"):
        return cloud

    viewpoint = None
    if hasattr(cloud, "view_index") and hasattr(cloud, "camera_positions"):
        P = np.asarray(cloud.points, dtype=float)
        vi = np.asarray(cloud.view_index)
        C = np.asarray(cloud.camera_positions, dtype=float).reshape(-1, 3)
        if vi.shape != (len(P),) or (len(vi) and (vi.min() < 0 or vi.max() >= len(C))):
            raise ValidationError(
                f"the cloud's view_index must have one entry per point ({len(P)}) in "
                f"[0, {len(C)}) (rows of camera_positions); got shape {vi.shape}")
        viewpoint = C[vi.astype(int)] if len(P) else None
        cloud = P
    if isinstance(cloud, (str, Path)):
        cloud = load_point_cloud(cloud)

    if isinstance(cloud, tuple):
        cloud, normals = cloud[0], (cloud[1] if len(cloud) > 1 else normals)
    return ObjectModel.from_points(np.asarray(cloud, dtype=float), radius=radius,
                                   normals=normals, viewpoint=viewpoint)


def make_density(name: str, params: dict[str, Any] | None) -> Any:
    """A fresh ``density`` component ``name`` with ``params`` (defaults per density)."""

    p = dict(DEFAULT_DENSITY_PARAMS.get(name, {}) if params is None else params)
    return registry.create("density", name, p)


@dataclass
class ContactModel:
    """``M_i`` of one link: a joint density over ``(u (7), r (n_features))``.

    Attributes
    ----------
    link : str
    density : BaseDensity
        Fitted on ``X`` of shape ``(n, 7 + n_features)``.
    n_points : int
        Object points that contributed (eq. 5.11 data set size ``K_O``).
    total_weight : float
        Sum of their distance weights.
    query_frame : array of shape (7,)
        The frame the link's query density ``Q_i`` lives in, as a pose in the link frame:
        centred on the demonstrated contact (the distance-weighted mean of the contact
        points in the link frame, eq. 5.11's weights), axes those of the link. A URDF link
        frame may lie centimetres from the surface that touches (the WSG 50's at the finger
        base, 7.9 cm from its pad): there the rotation spread of a Gaussian kernel swings
        the pad by 1-4 cm and position and rotation couple non-linearly, which a Gaussian
        cannot hold; at the contact they barely couple. The identity is the link frame
        itself (``SynthesisConfig.query_frame = "link"``, and models of schema version 1).
    contact_normal : array of shape (3,) or None
        The demonstrated contact's surface normal in the link frame: the distance-weighted
        mean of the touched points' outward normals (the ``z`` axes of their feature frames
        ``v``, eq. 5.11's weights), normalised; it points from the object towards the link.
        ``None`` in model files written before it was recorded (``contact_presence``'s
        ``max_angle`` then asks for the model to be learnt again).
    """

    link: str
    density: Any
    n_points: int
    total_weight: float
    query_frame: np.ndarray = field(default_factory=lambda: IDENTITY.copy())
    contact_normal: np.ndarray | None = None
    _marginal: Any = field(default=None, repr=False, compare=False)

    def conditional(self, r: np.ndarray) -> Any:
        """``M_i(u | r)`` (eq. 5.12) for one feature vector ``r`` (n_features,)."""
        return self.density.condition(r)

    def marginal(self) -> Any:
        """``M_i(r)`` (eq. 5.13), cached."""
        if self._marginal is None:
            self._marginal = self.density.marginal()
        return self._marginal

    def feature_log_likelihood(self, features: np.ndarray) -> np.ndarray:
        """``log M_i(r)`` of features ``(N, n_features)``: the link's affinity (Fig. 5.2)."""
        return self.marginal().score_samples(np.asarray(features, dtype=float))


class HandConfigurationModel:
    """``C(h_c)`` of eq. 5.14: a kernel density over demonstrated hand configurations.

    The kernel centres are ``h(gamma) = (1 - gamma) h^f + gamma h^t`` for ``gamma`` on a
    grid over ``[-beta, beta]``, ``h^t`` the pre-grasp and ``h^f`` the grasp configuration,
    so ``gamma > 0`` moves towards the pre-grasp and ``gamma < 0`` extrapolates past the
    grasp (closing further). Eq. 5.14 as printed writes ``(1 - gamma) h_g^t + gamma h_e^t``,
    mixing up its symbols; we follow Kopicki et al. 2015, centring the kernels on the grasp
    configuration. Weights ``w = exp(-alpha ||h(gamma) - h^f|| / ||h^t - h^f||)`` favour the
    grasp (``alpha`` per unit of ``gamma``, independent of the joint units); kernels
    are axis-aligned Gaussians with a per-joint width ``bandwidth_fraction`` times the
    joint's range (so prismatic and revolute joints are treated alike). Centres are clipped
    to the joint limits.

    Parameters
    ----------
    pregrasp, grasp : arrays of shape (n_joints,)
    joint_limits : array of shape (n_joints, 2)
    beta : float, default 0.5
    alpha : float, default 2.0
    bandwidth_fraction : float, default 0.03
    n_kernels : int, default 21
    """

    def __init__(self, pregrasp: np.ndarray, grasp: np.ndarray, joint_limits: np.ndarray,
                 beta: float = 0.5, alpha: float = 2.0, bandwidth_fraction: float = 0.03,
                 n_kernels: int = 21) -> None:
        for name, v, bound in (("beta", beta, 0.0), ("alpha", alpha, -1e-300),
                               ("bandwidth_fraction", bandwidth_fraction, 0.0)):
            if not (np.isfinite(v) and v > bound):
                raise ValidationError(f"The {name!r} parameter of the hand configuration "
                                      f"model must be > {max(bound, 0)}. Got {v!r} instead.")
        if n_kernels < 1:
            raise ValidationError(f"The 'n_kernels' parameter of the hand configuration model "
                                  f"must be >= 1. Got {n_kernels!r} instead.")
        self.pregrasp = np.asarray(pregrasp, dtype=float).reshape(-1)
        self.grasp = np.asarray(grasp, dtype=float).reshape(-1)
        self.joint_limits = np.asarray(joint_limits, dtype=float).reshape(-1, 2)
        if not (self.pregrasp.shape == self.grasp.shape == (self.joint_limits.shape[0],)):
            raise ValidationError(
                f"pregrasp {self.pregrasp.shape}, grasp {self.grasp.shape} and joint_limits "
                f"{self.joint_limits.shape} must describe the same number of joints")
        self.beta, self.alpha = float(beta), float(alpha)
        self.bandwidth_fraction, self.n_kernels = float(bandwidth_fraction), int(n_kernels)
        gam = np.linspace(-self.beta, self.beta, self.n_kernels)
        H = (1 - gam)[:, None] * self.grasp + gam[:, None] * self.pregrasp
        lo, hi = self.joint_limits[:, 0], self.joint_limits[:, 1]
        self.centres_ = np.clip(H, lo, hi)
        # eq. 5.14 weights; the norm is divided by ||h^t - h^f|| so that alpha is per unit of
        # gamma and does not depend on the joints' units (metres, radians)
        span = max(float(np.linalg.norm(self.pregrasp - self.grasp)), 1e-9)
        logw = -self.alpha * np.linalg.norm(H - self.grasp, axis=1) / span
        self.log_weights_ = logw - np.logaddexp.reduce(logw)
        rng_ = np.maximum(hi - lo, 1e-6)
        self.sigma_ = np.maximum(self.bandwidth_fraction * rng_, 1e-6)
        self._log_norm = -np.sum(np.log(self.sigma_)) - 0.5 * len(rng_) * np.log(2 * np.pi)

    @property
    def n_joints(self) -> int:
        return int(self.grasp.shape[0])

    def log_density(self, joints: np.ndarray) -> np.ndarray:
        """``log C(h_c)`` of joint vectors ``(B, n_joints)``: ``(B,)``."""
        H = np.asarray(joints, dtype=float)
        if H.ndim != 2 or H.shape[1] != self.n_joints:
            raise ValidationError(f"joints must have shape (B, {self.n_joints}); got {H.shape}")
        Z = (H[:, None, :] - self.centres_[None]) / self.sigma_  # (B, K, D)
        lk = -0.5 * np.einsum("bkd,bkd->bk", Z, Z) + self.log_weights_
        return np.logaddexp.reduce(lk, axis=1) + self._log_norm

    def sample(self, n: int, rng: Any = None) -> np.ndarray:
        """``n`` configurations ``(n, n_joints)`` from ``C``, clipped to the joint limits."""
        g = np.random.default_rng(rng) if not isinstance(rng, np.random.Generator) else rng
        k = g.choice(self.n_kernels, size=int(n), p=np.exp(self.log_weights_))
        H = self.centres_[k] + g.standard_normal((int(n), self.n_joints)) * self.sigma_
        return np.clip(H, self.joint_limits[:, 0], self.joint_limits[:, 1])

    def to_dict(self) -> dict[str, Any]:
        return {"beta": self.beta, "alpha": self.alpha,
                "bandwidth_fraction": self.bandwidth_fraction, "n_kernels": self.n_kernels}


@dataclass
class GraspModel:
    """A learnt demonstration: contact models of the touching links + ``C(h_c)``.

    Attributes
    ----------
    hand : str
        Registered hand name.
    density : str
        Name of the density plugin of the contact (and query) densities.
    density_params : dict
    contact_models : dict of str -> ContactModel
        Only links that touched the object (links without contact have no model).
    hand_configuration : HandConfigurationModel
    joint_names : list of str
    meta : dict
        Provenance (demonstration file, contact parameters).
    """

    hand: str
    density: str
    density_params: dict[str, Any]
    contact_models: dict[str, ContactModel]
    hand_configuration: HandConfigurationModel
    joint_names: list[str]
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def links(self) -> list[str]:
        return list(self.contact_models)

    # -- files: one .npz, JSON metadata inside, each density's own file as a byte blob --

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (``.npz``): arrays + JSON metadata with a schema version; no pickle."""
        p = Path(path)
        if p.suffix != ".npz":
            p = p.with_name(p.name + ".npz")
        hc = self.hand_configuration
        arrays: dict[str, np.ndarray] = {
            "hand_configuration/pregrasp": hc.pregrasp,
            "hand_configuration/grasp": hc.grasp,
            "hand_configuration/joint_limits": hc.joint_limits,
        }
        links_meta = []
        with tempfile.TemporaryDirectory() as tmp:
            for i, (ln, cm) in enumerate(self.contact_models.items()):
                f = Path(tmp) / f"density_{i}.npz"
                cm.density.save(f)
                written = f if f.exists() else Path(str(f) + ".npz")
                arrays[f"density/{i}"] = np.frombuffer(written.read_bytes(), dtype=np.uint8)
                entry: dict[str, Any] = {"link": ln, "n_points": cm.n_points,
                                         "total_weight": cm.total_weight,
                                         "query_frame": [float(x) for x in cm.query_frame]}
                if cm.contact_normal is not None:
                    entry["contact_normal"] = [float(x) for x in cm.contact_normal]
                links_meta.append(entry)
        meta = {"schema_version": SCHEMA_VERSION, "kind": "grasp_model", "hand": self.hand,
                "density": self.density, "density_params": self.density_params,
                "joint_names": self.joint_names, "contact_models": links_meta,
                "hand_configuration": hc.to_dict(), "meta": self.meta}
        return write_npz(p, arrays, meta)

    @classmethod
    def load(cls, path: str | Path) -> GraspModel:
        """Read a file written by :meth:`save` (never executes code from it)."""

        p = Path(path)
        arrays, meta = read_npz(p, "grasp model", "re-create it with mantra.grasp.learn",
                                allow_nan=False)
        if meta.get("kind") != "grasp_model":
            raise ModelFileError(f"{str(p)!r} is not a grasp model file")
        if meta.get("schema_version") not in (1, SCHEMA_VERSION):
            raise ModelFileError(f"grasp model file {str(p)!r} has schema version "
                                 f"{meta.get('schema_version')!r}; this mantra reads "
                                 f"version {SCHEMA_VERSION}")
        dcls = registry.get("density", meta["density"])
        cms = {}
        with tempfile.TemporaryDirectory() as tmp:
            for i, lm in enumerate(meta["contact_models"]):
                f = Path(tmp) / f"density_{i}.npz"
                f.write_bytes(arrays[f"density/{i}"].tobytes())
                frame = np.asarray(lm.get("query_frame", IDENTITY), dtype=float)
                if frame.shape != (7,) or not np.isfinite(frame).all():
                    raise ModelFileError(f"grasp model file {str(p)!r}: the query frame of "
                                         f"link {lm['link']!r} is not a finite pose (7,)")
                normal = lm.get("contact_normal")
                if normal is not None:
                    normal = np.asarray(normal, dtype=float)
                    if (normal.shape != (3,) or not np.isfinite(normal).all()
                            or abs(float(np.linalg.norm(normal)) - 1.0) > 1e-6):
                        raise ModelFileError(
                            f"grasp model file {str(p)!r}: the contact normal of link "
                            f"{lm['link']!r} is not a finite unit vector (3,)")
                cms[lm["link"]] = ContactModel(lm["link"], dcls.load(f), int(lm["n_points"]),
                                               float(lm["total_weight"]), frame, normal)
        hc = HandConfigurationModel(arrays["hand_configuration/pregrasp"],
                                    arrays["hand_configuration/grasp"],
                                    arrays["hand_configuration/joint_limits"],
                                    **meta["hand_configuration"])
        return cls(meta["hand"], meta["density"], dict(meta["density_params"]), cms, hc,
                   list(meta["joint_names"]), dict(meta.get("meta", {})))

    def to_bytes(self) -> bytes:
        """The :meth:`save` file as bytes (used to compare models)."""
        with tempfile.TemporaryDirectory() as tmp:
            return self.save(Path(tmp) / "m.npz").read_bytes()


def contact_data(hand: Any, object_model: Any, wrist_pose: np.ndarray, joints: np.ndarray,
                 contact_distance: float = 0.01, weight_lambda: float = 2.0e4,
                 n_surface: int = 256) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Per contact link, the data set ``D_O`` of eq. 5.11 at one hand posture.

    An object point contributes to link ``L_i`` when it is within ``contact_distance`` (m)
    of the link's surface; its weight is ``exp(-weight_lambda d^2)`` (Kopicki et al. 2015).

    Returns
    -------
    dict link -> (X (n, 7 + n_features), weights (n,), distances (n,))
        ``X = [u, r]``, ``u = v^-1 o s_i`` (eq. 5.11).
    """
    from scipy.spatial import cKDTree

    links = list(hand.contact_links)
    surf = link_surface(hand, links, n_per_link=n_surface)
    poses = world_link_poses(hand, np.asarray(wrist_pose, float)[None],
                             np.asarray(joints, float)[None])  # (1, L, 7)
    world = surf.world_points(poses)[0]
    names = list(hand.link_names)
    frames = np.asarray(object_model.frames, dtype=float)
    feats = np.asarray(object_model.features, dtype=float)
    pts = frames[:, :3]
    out = {}
    for k, ln in enumerate(surf.links):
        sel_pts = world[surf.owner == k]
        if len(sel_pts) == 0:
            continue
        d, _ = cKDTree(sel_pts).query(pts, k=1)
        near = d < contact_distance
        if not np.any(near):
            continue
        s_i = poses[0, names.index(ln)]
        u = se3.relative(frames[near], np.repeat(s_i[None], int(near.sum()), axis=0))
        X = np.concatenate([u, feats[near]], axis=1)
        out[ln] = (X, np.exp(-weight_lambda * d[near] ** 2), d[near])
    return out


def contact_frame(X: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """The query frame of a link (:attr:`ContactModel.query_frame`) from its contact data
    ``X = [u, r]`` ``(n, 7 + n_features)`` and weights ``(n,)`` (eq. 5.11): the link-frame
    axes at the weighted mean of the contact points in the link frame.

    ``u = v^-1 o s`` (eq. 5.11), so a contact point ``v`` in the link frame is the
    translation of ``u^-1``.
    """
    p = se3.inverse(np.asarray(X, dtype=float)[:, :7])[:, :3]
    w = np.asarray(weights, dtype=float)
    c = (w[:, None] * p).sum(axis=0) / max(float(w.sum()), 1e-300)
    return np.concatenate([c, IDENTITY[3:]])


def contact_normal(X: np.ndarray, weights: np.ndarray) -> np.ndarray | None:
    """The demonstrated contact normal of a link (:attr:`ContactModel.contact_normal`)
    from its contact data ``X = [u, r]`` ``(n, 7 + n_features)`` and weights ``(n,)``: the
    weighted mean of the feature frames' ``z`` axes (the outward surface normals) in the
    link frame, normalised; ``None`` when they cancel out (a link wrapped around the object).

    ``u = v^-1 o s`` (eq. 5.11), so the frame ``v`` in the link frame is ``u^-1`` and its
    ``z`` axis is ``R(u)^T e_z``, the third row of ``R(u)``.
    """
    R = se3.to_matrix(np.asarray(X, dtype=float)[:, :7])[:, :3, :3]  # (n, 3, 3)
    w = np.asarray(weights, dtype=float)
    m = (w[:, None] * R[:, 2, :]).sum(axis=0) / max(float(w.sum()), 1e-300)
    norm = float(np.linalg.norm(m))
    return m / norm if norm > 0.1 else None


def learn_grasp_model(demo: Any, hand: Any, density: str = "gmm",
                      density_params: dict[str, Any] | None = None, *,
                      object_model: Any = None, contact_distance: float = 0.01,
                      weight_lambda: float = 2.0e4, min_contact_points: int = 10,
                      feature_radius: float = 0.01, beta: float = 0.5, alpha: float = 2.0,
                      bandwidth_fraction: float = 0.03,
                      feature_noise: float = 3.0) -> GraspModel:
    """Learn contact models (eq. 5.10-5.13) and ``C(h_c)`` (eq. 5.14) from a demonstration.

    Links with fewer than ``min_contact_points`` object points within ``contact_distance``
    get no contact model. Raises :class:`ValidationError` when no link touches the object.

    ``feature_noise`` (1/m) is the standard deviation of the curvature estimates of a
    sensed cloud: each contact density is convolved with it in feature space
    (``BaseDensity.convolve_features``). Beyond the thesis: without it, a demonstration on a
    clean cloud (flat faces have k2 = 0 exactly) yields M_i(r) so narrow that every point
    of a noisy test cloud (measured k2 of 1-3 1/m on flat and cylindrical faces with the
    eq. 5.26 noise) gets a likelihood of exp(-1e5) and Alg. 6's weights collapse onto one
    sample.
    """
    om = object_model if object_model is not None else as_object_model(
        demo.points, radius=feature_radius, normals=demo.normals)
    data = contact_data(hand, om, demo.grasp_wrist_pose, demo.grasp_joints,
                        contact_distance=contact_distance, weight_lambda=weight_lambda)
    params = dict(DEFAULT_DENSITY_PARAMS.get(density, {}) if density_params is None
                  else density_params)
    cms: dict[str, ContactModel] = {}
    for ln, (X, w, _d) in data.items():
        if len(X) < min_contact_points:
            continue
        dens = make_density(density, params).fit(X, sample_weight=w)
        if feature_noise > 0:
            dens = dens.convolve_features(feature_noise)
        cms[ln] = ContactModel(ln, dens, int(len(X)), float(w.sum()), contact_frame(X, w),
                               contact_normal(X, w))
    if not cms:
        counts = {ln: len(v[0]) for ln, v in data.items()}
        raise ValidationError(
            f"demonstration {getattr(demo, 'source', '')}: no hand link has at least "
            f"{min_contact_points} object points within {contact_distance * 1000:.1f} mm at "
            f"the grasp (points per link: {counts or 'none'}); move the hand onto the object "
            "or increase contact_distance")
    hc = HandConfigurationModel(demo.pregrasp_joints, demo.grasp_joints, hand.joint_limits,
                                beta=beta, alpha=alpha, bandwidth_fraction=bandwidth_fraction)
    meta = {"demonstration": str(getattr(demo, "source", "")),
            "contact_distance": contact_distance, "weight_lambda": weight_lambda,
            "min_contact_points": min_contact_points, "feature_radius": feature_radius,
            "feature_noise": feature_noise}
    return GraspModel(hand=str(hand.name), density=density, density_params=params,
                      contact_models=cms, hand_configuration=hc,
                      joint_names=list(hand.joint_names), meta=meta)


def learn(demo_path: str | Path, density: str = "gmm",
          density_params: dict[str, Any] | None = None, **kwargs: Any) -> GraspModel:
    """Demonstration file -> :class:`GraspModel` (the ``mantra grasp learn`` command).

    Parameters
    ----------
    demo_path : path
        YAML/JSON demonstration (see :mod:`mantra.grasp.demonstration`).
    density : {"gmm", "kde"} or any registered density, default "gmm"
    density_params : dict, optional
        Parameters of the contact densities (default ``{"n_components": 2}`` for gmm).
    **kwargs
        Passed to :func:`learn_grasp_model` (``contact_distance``, ``beta``, ...).
    """

    hand = registry.create("hand", read_demonstration_hand(demo_path), {})
    demo = load_demonstration(demo_path, hand=hand, validate=True)
    return learn_grasp_model(demo, hand, density, density_params, **kwargs)
