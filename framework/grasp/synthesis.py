"""Grasp synthesis: product of experts (eq. 5.21) and offline Alg. 7.

``L(h) = W(h) C(h) prod_i Q_i(fk_i(h)) prod_k E_k(h)`` is evaluated in logs as the sum of
the experts' log-values; hard experts return ``-inf`` to reject. Offline synthesis samples
``N`` candidates, keeps the top ``p%`` at the selection steps and improves them by
simulated annealing (section 5.6: 100 iterations, initial temperature 1.0 decaying
linearly), vectorised over the candidates; the final grasps are then closed onto the
object (:mod:`mantra.grasp.contact_closure`, beyond the thesis). Online synthesis (Alg. 8)
is :mod:`mantra.grasp.online_queue`, over the experts and the annealing of this module.

Several grasp models (one per demonstration / grasp type) can be synthesised from at once:
candidates of every model are ranked together by their total log-value (the thesis
handles one demonstration; the log-values of different models are comparable because all
are sums of log-densities of the same quantities, world link poses and joints).
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import Field, field_validator

from mantra import registry
from mantra.component import Params
from mantra.config import ExpertSpec
from mantra.errors import MantraError, ValidationError
from mantra.geometry import se3
from mantra.grasp.contact_closure import close_to_contact
from mantra.grasp.contact_model import GraspModel, as_object_model
from mantra.grasp.query_density import QueryModel, fit_query_densities
from mantra.grasp.sampling import sample_grasps
from mantra.interfaces.expert import (
    BaseExpert,
    ExpertContext,
    GraspBatch,
    MeasuresPenetration,
    ProjectsGrasps,
    ShapesPregrasp,
)
from mantra.motion.reach import WAYPOINTS, reach_trajectory, reach_waypoints

#: experts of eq. 5.19 used when none are given, and the hard support plane (beyond the
#: thesis: no hand link below a known table, issue 23; without a table it accepts all)
DEFAULT_EXPERTS = ("contact_query", "hand_configuration", "collision", "support_plane")


def takes_table_plane(name: str) -> bool:
    """Whether expert ``name`` keeps the hand above a table plane: its ``Params`` have a
    ``table_height`` (the built-in ``collision`` expert does)."""
    try:
        return "table_height" in registry.get("expert", name).Params.model_fields
    except Exception:  # an unknown name: build_experts reports it
        return False


def is_support_plane(name: str) -> bool:
    """Whether expert ``name`` is a hard constraint that takes a table plane (the
    built-in ``support_plane`` is)."""
    try:
        cls = registry.get("expert", name)
    except Exception:  # an unknown name: build_experts reports it
        return False
    return bool(cls.hard) and "table_height" in cls.Params.model_fields


def default_experts(table_height: float | None = None,
                    support_plane: bool = True) -> list[Any]:
    """The experts of eq. 5.19 (:data:`DEFAULT_EXPERTS`) as specs for
    :func:`build_experts`, those that take a table plane (:func:`takes_table_plane`)
    keeping the hand above ``z = table_height`` (None: no table), in that order.
    ``support_plane=False`` leaves out the hard support plane (:func:`is_support_plane`):
    the thesis' eq. 5.19 alone, whose collision expert keeps the table soft."""
    names = [n for n in DEFAULT_EXPERTS if support_plane or not is_support_plane(n)]
    plain = [name for name in names if not takes_table_plane(name)]
    params = {} if table_height is None else {"table_height": table_height}
    return [*plain, *({"name": name, "params": dict(params)} for name in names
                      if takes_table_plane(name))]


class SynthesisConfig(Params):
    """Parameters of offline (Alg. 7) and online (Alg. 8) grasp synthesis: the one set.

    The same model is the ``synthesis:`` section of a grasp pipeline config
    (:class:`mantra.grasp.pipeline.GraspPipeline`), the ``config`` of :func:`synthesize`
    and the synthesis part of a campaign grasp trial's ``settings``
    (:mod:`mantra.eval.grasp_trial`). Every field has one default, that of thesis
    section 5.6 where the thesis gives one.

    Parameters
    ----------
    n_candidates : int, default 200
        N: grasps sampled before selection and optimisation (section 5.6).
    n_query_samples : int, default 300
        N_Q: samples drawn per link to fit each query density Q_i (Alg. 6).
    query_density : str, optional
        Density plugin of the Q_i (default: that of the contact models).
    query_density_params : dict, optional
        Its params, over :data:`mantra.grasp.query_density.DEFAULT_QUERY_PARAMS`
        (default: K_Q = 15 components for ``gmm``; section 5.6 uses 5, see
        :mod:`mantra.grasp.query_density` for why the default differs, and
        ``configs/campaign_thesis_fig5_9.yaml`` for the thesis setting).
    feature_radius : float, default 0.01
        Neighbourhood radius (m) of the curvature features (section 5.6.1).
    feature_resolution : float, default 0.25
        Resolution of the feature grid of the query densities.
    query_frame : {"contact", "link"}, default "contact"
        The frame each Q_i lives in: centred on the link's demonstrated contact
        (:attr:`mantra.grasp.contact_model.ContactModel.query_frame`), or the link's URDF
        frame. The thesis does not say; "link" is what mantra did before (a GMM with
        K_Q = 5 then lost 18 points to the KDE in Fig. 5.9's noise + opt condition).
    keep_fraction : float, default 0.05
        p: fraction of the chains kept at each selection step (Alg. 7 lines 16-18);
        with 200 candidates the top 10 are annealed.
    selection_steps : list of int, default [0]
        Annealing iterations at which the chains are ranked and cut to the top p
        (0: right after sampling).
    n_iterations : int, default 100
        K: simulated-annealing iterations (0: rank the candidates only; annealing is not
        run at all).
    initial_temperature, final_temperature : float, default 1.0 and 0.0
        Linear temperature decay of the annealing.
    position_step, rotation_step, joint_step : float, default 0.004, 0.04, 0.02
        Annealing proposal steps: wrist (m, rad) and joints (fraction of their range).
    n_results : int, default 10
        Grasps returned, best first.
    approach_axis : list of 3 floats, default [0, 0, 1]
        Approach direction in the wrist frame (pre-grasp waypoint).
    pregrasp_distance, lift_height : float, default 0.1 and 0.1
        Pre-grasp back-off and lift (m) of the grasp's reach trajectory.
    close_to_contact : bool, default True
        Close the final grasps until contact (beyond the thesis, which neither closes nor
        re-ranks: the thesis protocol sets it to False; timed as ``contact_closure_s``).
    sampling_rounds : int, default 1
        Beyond the thesis: while a hard expert rejects every grasp, Alg. 7 runs again on
        fresh samples, up to this many times in all (:func:`offline_synthesis`; 1: once).
    contact_tolerance : float, default 5e-4
        Penetration (m) counted as contact.
    final_experts : list, default []
        Beyond the thesis: experts (names or ``{name, params}``) evaluated on the final
        results of offline synthesis only (after the annealing and the contact closure):
        each result's ``log L`` gains their log-values (the product of eq. 5.21 with
        them as extra factors, on the shortlist) and the results are ranked again. An
        expert too costly for every annealing step belongs here: ``force_closure`` runs a
        6-D convex hull per grasp, ~10 grasps a trial here against ~1,200 in the product.
        A hard one that rejects a result drops it. Empty: the thesis' ranking.
    queue_size, samples_per_link, stable_rounds, refresh_points, max_rounds : int
        Online synthesis (Alg. 8, :mod:`mantra.grasp.online_queue`): queue size S (50),
        K_Q samples per link per round (20), rounds on top before returning (10), cloud
        change that rebuilds the object model (50 points), round limit (1000).
    refine_top, refine_iterations : int, default 0 and 3
        Online synthesis, beyond the thesis: anneal the ``refine_top`` best queued grasps
        for ``refine_iterations`` steps between rounds (0: off, Alg. 8 as published).
    """

    n_candidates: int = Field(200, ge=1, description="N: grasps sampled before optimisation")
    n_query_samples: int = Field(300, ge=10, description="N_Q: Alg. 6 samples per link")
    query_density: str | None = Field(
        None, description="density plugin of Q_i (default: that of the contact models)")
    query_density_params: dict[str, Any] | None = Field(
        None, description="params of the query density (default K_Q=15 for gmm)")
    feature_radius: float = Field(0.01, gt=0, description="curvature radius (m), sec. 5.6.1")
    feature_resolution: float = Field(0.25, ge=0)
    query_frame: Literal["contact", "link"] = "contact"
    keep_fraction: float = Field(0.05, gt=0, le=1, description="p: kept at selection steps")
    selection_steps: list[int] = Field(default_factory=lambda: [0],
                                       description="iterations with a selection step")
    n_iterations: int = Field(100, ge=0, description="K: simulated-annealing iterations")
    initial_temperature: float = Field(1.0, gt=0)
    final_temperature: float = Field(0.0, ge=0, description="linear decay target")
    position_step: float = Field(0.004, gt=0, description="SA wrist step (m)")
    rotation_step: float = Field(0.04, gt=0, description="SA wrist step (rad)")
    joint_step: float = Field(0.02, gt=0, description="SA joint step (fraction of range)")
    n_results: int = Field(10, ge=1, description="grasps returned, best first")
    approach_axis: list[float] = Field(default_factory=lambda: [0.0, 0.0, 1.0])
    pregrasp_distance: float = Field(0.1, ge=0)
    lift_height: float = Field(0.1, ge=0)
    close_to_contact: bool = Field(True, description="close the final grasps until contact")
    sampling_rounds: int = Field(
        1, ge=1, description="Alg. 7 runs on fresh samples while every grasp is rejected "
        "(1: once, the thesis)")
    project_samples: bool = Field(
        True, description="move the samples a hard expert rejects to grasps it accepts "
        "before ranking (ProjectsGrasps; offline Alg. 7)")
    contact_tolerance: float = Field(5e-4, gt=0, description="penetration counted as contact")
    final_experts: list[ExpertSpec] = Field(
        default_factory=list, description="experts evaluated on the final results only, "
        "their log-values added to log L before the results are ranked again (offline "
        "synthesis; beyond the thesis)")
    # online synthesis (Alg. 8)
    queue_size: int = Field(50, ge=1, description="S: priority-queue size")
    samples_per_link: int = Field(20, ge=1, description="K_Q: samples per link per round")
    stable_rounds: int = Field(10, ge=1, description="rounds on top before returning")
    refresh_points: int = Field(50, ge=1, description="cloud change that rebuilds O")
    max_rounds: int = Field(1000, ge=1)
    refine_top: int = Field(0, ge=0, description="queued grasps annealed per round (0: off)")
    refine_iterations: int = Field(3, ge=0, description="annealing steps per round")
    online_project_samples: bool = Field(
        False, description="project each round's samples too (off: on the SoftHand online "
        "20x3 campaign it lifted 24/60 against 36/60 without, 4 won / 16 lost)")

    @field_validator("final_experts")
    @classmethod
    def _final_experts(cls, v: list[ExpertSpec]) -> list[ExpertSpec]:
        check_experts(v, "final_experts: ")  # now, not at the first synthesis
        return v

    @field_validator("approach_axis")
    @classmethod
    def _axis(cls, v: list[float]) -> list[float]:
        a = np.asarray(v, dtype=float)
        if a.shape != (3,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) < 1e-9:
            raise ValueError(f"approach_axis must be a finite non-zero 3-vector (wrist frame); "
                             f"got {v}; the built-in hands approach along [0, 0, 1]")
        return v


@dataclass
class Grasp:
    """One synthesised grasp.

    Attributes
    ----------
    wrist_pose : array of shape (7,)
    joints : array of shape (n_joints,)
    log_value : float
        ``log L(h)`` of eq. 5.21.
    expert_log_values : dict of str -> float
    trajectory : array of shape (3, 7)
        Wrist waypoints pre-grasp, grasp, lift.
    pregrasp_joints : array of shape (n_joints,)
    hand : str
    model_index : int
        Which grasp model (demonstration) produced it.
    """

    wrist_pose: np.ndarray
    joints: np.ndarray
    log_value: float
    expert_log_values: dict[str, float]
    trajectory: np.ndarray
    pregrasp_joints: np.ndarray
    hand: str
    model_index: int = 0
    meta: dict[str, Any] = field(default_factory=dict)

    def execution_waypoints(self, approach_distance: float | None = None,
                            lift_height: float | None = None, reach_only: bool = False
                            ) -> list[tuple[np.ndarray, np.ndarray]]:
        """Dense ``(wrist pose, joints)`` waypoints of the reach-grasp-lift motion, from
        :func:`mantra.motion.reach.reach_trajectory` (``reach_only=True`` is what a
        simulation backend's ``execute_grasp`` takes). Distances default to those of
        :attr:`trajectory`."""
        d = float(np.linalg.norm(self.trajectory[1, :3] - self.trajectory[0, :3]))
        h = float(self.trajectory[2, 2] - self.trajectory[1, 2])
        return reach_trajectory(self.wrist_pose, self.pregrasp_joints, self.joints,
                           d if approach_distance is None else approach_distance,
                           h if lift_height is None else lift_height, reach_only=reach_only)

    def to_dict(self) -> dict[str, Any]:
        def num(x: float) -> float | str:
            return float(x) if np.isfinite(x) else ("-inf" if x < 0 else "inf")

        return {
            "hand": self.hand, "model_index": self.model_index,
            "wrist_pose": [float(x) for x in self.wrist_pose],
            "joints": [float(x) for x in self.joints],
            "pregrasp_joints": [float(x) for x in self.pregrasp_joints],
            "log_value": num(self.log_value),
            "expert_log_values": {k: num(v) for k, v in self.expert_log_values.items()},
            "trajectory": {n: [float(x) for x in w] for n, w in zip(WAYPOINTS, self.trajectory, strict=True)},
            **({"meta": self.meta} if self.meta else {}),
        }


def save_grasps(path: str | Path, grasps: Sequence[Grasp], meta: dict[str, Any] | None = None
                ) -> Path:
    """Write ranked grasps as JSON (``{"schema_version", "grasps": [...], ...meta}``)."""
    p = Path(path)
    doc = {"schema_version": 1, **(meta or {}),
           "grasps": [dict(rank=i, **g.to_dict()) for i, g in enumerate(grasps)]}
    p.write_text(json.dumps(doc, indent=2))
    return p


def load_grasps(path: str | Path) -> tuple[list[Grasp], dict[str, Any]]:
    """Read a file written by :func:`save_grasps`.

    Returns
    -------
    grasps : list of Grasp, best first
    meta : dict
        Everything else the file holds (``models``, ``cloud``, ``seed``, ``timings`` ...).
    """
    p = Path(path)
    if not p.is_file():
        raise ValidationError(f"grasps file {str(p)!r} does not exist; write one with "
                              "'mantra grasp synthesize'")

    def num(x: Any) -> float:
        return float(x)  # "inf"/"-inf" strings (to_dict) parse as floats too

    try:
        doc = json.loads(p.read_text())
        grasps = [Grasp(np.asarray(g["wrist_pose"], float), np.asarray(g["joints"], float),
                        num(g["log_value"]),
                        {k: num(v) for k, v in g.get("expert_log_values", {}).items()},
                        np.array([g["trajectory"][n] for n in WAYPOINTS], float),
                        np.asarray(g["pregrasp_joints"], float), str(g["hand"]),
                        int(g.get("model_index", 0)), dict(g.get("meta", {})))
                  for g in doc["grasps"]]
    except (json.JSONDecodeError, UnicodeDecodeError, KeyError, TypeError, ValueError) as exc:
        raise ValidationError(
            f"{str(p)!r} is not a grasps file ({type(exc).__name__}: {exc}); write one with "
            "'mantra grasp synthesize'") from None
    for i, g in enumerate(grasps):
        _check_loaded_grasp(p, i, g)
    meta = {k: v for k, v in doc.items() if k != "grasps"}
    return grasps, meta


def _check_loaded_grasp(p: Path, i: int, g: Grasp) -> None:
    """A grasp read from a file: finite numbers of the right shapes, and its wrist pose the
    grasp waypoint of its trajectory (the one executed), so that an edit of one alone is
    refused rather than silently ignored."""
    where = f"{str(p)!r}, grasp #{i}"
    shapes = {"wrist_pose": (g.wrist_pose, (7,)), "trajectory": (g.trajectory, (3, 7))}
    for name, (a, shape) in shapes.items():
        if a.shape != shape:
            raise ValidationError(f"{where}: {name} has shape {a.shape}, expected {shape}")
    for name, a in (("wrist_pose", g.wrist_pose), ("joints", g.joints),
                    ("pregrasp_joints", g.pregrasp_joints), ("trajectory", g.trajectory)):
        if not np.isfinite(a).all():
            raise ValidationError(f"{where}: {name} holds NaN or infinite values; give finite "
                                  "numbers (or synthesise the grasps again)")
    if len(g.joints) != len(g.pregrasp_joints):
        raise ValidationError(f"{where}: joints ({len(g.joints)}) and pregrasp_joints "
                              f"({len(g.pregrasp_joints)}) differ in length")
    for name, a in (("wrist_pose", g.wrist_pose), *(
            (f"trajectory.{n}", w) for n, w in zip(WAYPOINTS, g.trajectory, strict=True))):
        if abs(float(np.linalg.norm(a[3:])) - 1.0) > 1e-3:
            raise ValidationError(f"{where}: the quaternion of {name} has norm "
                                  f"{np.linalg.norm(a[3:]):.4f}; give a unit quaternion")
    gap = float(np.linalg.norm(g.wrist_pose[:3] - g.trajectory[1, :3]))
    turn = 1.0 - abs(float(np.dot(g.wrist_pose[3:], g.trajectory[1, 3:])))
    if gap > 1e-6 or turn > 1e-9:
        raise ValidationError(
            f"{where}: wrist_pose differs from trajectory.grasp ({1e3 * gap:.2f} mm apart), "
            "and the trajectory is what is executed; edit both the same way (pregrasp and "
            "lift too), or synthesise the grasps again")


# -- experts --------------------------------------------------------------------------


def build_experts(spec: Any = None) -> list[BaseExpert]:
    """Expert instances from instances, names, ``{"name", "params"}``, ``(name, params)`` or
    spec objects with ``name`` and ``params`` attributes; ``None`` or an empty list gives
    the experts of eq. 5.19 (:data:`DEFAULT_EXPERTS`)."""

    items = list(spec) if spec else list(DEFAULT_EXPERTS)
    out: list[BaseExpert] = []
    for it in items:
        if isinstance(it, BaseExpert):
            out.append(it)
        elif isinstance(it, str):
            out.append(registry.create("expert", it, {}))
        elif isinstance(it, dict) and "name" in it:
            out.append(registry.create("expert", it["name"], dict(it.get("params") or {})))
        elif isinstance(it, tuple) and len(it) == 2:
            out.append(registry.create("expert", it[0], dict(it[1] or {})))
        elif isinstance(getattr(it, "name", None), str) and hasattr(it, "params"):
            out.append(registry.create("expert", it.name, dict(it.params or {})))
        else:
            raise ValidationError(f"cannot build an expert from {it!r}; give a name, an "
                                  "expert instance or {'name': ..., 'params': {...}}")
    return out


def check_experts(specs: list[Any], what: str = "") -> None:
    """Build ``specs`` once (:func:`build_experts`) so that a config validator reports an
    unknown expert or bad params as a ``ValueError`` (prefixed by ``what``), one line."""
    try:
        build_experts(specs)
    except MantraError as exc:
        raise ValueError(what + " ".join(str(exc).split())) from None


class ProductOfExperts:
    """``log L(h) = sum_k log E_k(h)`` (eq. 5.21) with every expert's log-value kept."""

    def __init__(self, experts: Any = None) -> None:
        self.experts = build_experts(experts)
        names: list[str] = []
        for e in self.experts:
            base, k = e.name, 1
            while (e.name if k == 1 else f"{base}#{k}") in names:
                k += 1
            names.append(base if k == 1 else f"{base}#{k}")
        self.names = names
        self.n_evaluated = 0

    def project(self, grasps: GraspBatch, context: ExpertContext) -> GraspBatch:
        """``grasps`` moved into the feasible set of every hard expert that can project
        (:class:`~mantra.interfaces.expert.ProjectsGrasps`), in the set's order; the
        grasps themselves when none can. Synthesis applies it to the samples of the query
        density before ranking them (beyond the thesis, which only rejects)."""
        out = grasps
        for e, nm in zip(self.experts, self.names, strict=True):
            if not (e.hard and isinstance(e, ProjectsGrasps)):
                continue
            moved = e.project(out, context)
            if (len(moved) != len(out)
                    or np.shape(moved.joints) != np.shape(out.joints)
                    or not np.all(np.isfinite(moved.wrist_poses))):
                raise ValidationError(f"expert {nm!r}: project() must return {len(out)} "
                                      "finite grasps of the same hand")
            out = moved
        return out

    def evaluate(self, grasps: GraspBatch, context: ExpertContext
                 ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Total log-value ``(B,)`` and per-expert log-values ``{name: (B,)}``.

        Soft experts run first; hard experts only on grasps not yet rejected (the others
        get ``-inf`` from them too, which is what a rejection means), so an expensive hard
        constraint (IK) costs nothing for hopeless grasps.
        """
        B = len(grasps)
        total = np.zeros(B)
        per: dict[str, np.ndarray] = {}
        order = sorted(range(len(self.experts)), key=lambda i: self.experts[i].hard)
        for i in order:
            e, nm = self.experts[i], self.names[i]
            if e.hard:
                alive = np.isfinite(total)
                v = np.full(B, -np.inf)
                if np.any(alive):
                    v[alive] = e.log_value(grasps.subset(alive), context)
            else:
                v = np.asarray(e.log_value(grasps, context), dtype=float)
            if v.shape != (B,):
                raise ValidationError(f"expert {nm!r} returned shape {v.shape}; expected ({B},)")
            bad = np.isnan(v) | (v == np.inf)
            if np.any(bad):
                what = "NaN" if np.any(np.isnan(v)) else "+inf"
                raise ValidationError(
                    f"expert {nm!r} returned {what} log-values for {int(bad.sum())} of {B} "
                    "grasps: a log-value must be finite or -inf (a rejection); check the "
                    "object model (a degenerate or non-finite cloud) and the expert's params")
            per[nm] = v
            total = total + v
        self.n_evaluated += B
        return total, per


# -- simulated annealing and Alg. 7 ----------------------------------------------------


def perturb(grasps: GraspBatch, hand: Any, scale: float, config: SynthesisConfig,
            rng: np.random.Generator) -> GraspBatch:
    """Random neighbours: wrist moved in SE(3) (world frame), joints moved and projected
    onto the hand's coupling (:meth:`~mantra.interfaces.hand.BaseHand.project_to_coupling`:
    inside the limits, mimic joints and synergy ratios kept)."""
    B = len(grasps)
    W = grasps.wrist_poses.copy()
    W[:, :3] += rng.standard_normal((B, 3)) * config.position_step * scale
    rot = se3.exp_map(0.5 * rng.standard_normal((B, 3)) * config.rotation_step * scale)
    dR = np.concatenate([np.zeros((B, 3)), rot], axis=1)
    # rotate about the wrist position: left-multiply the orientation only
    W = np.concatenate([W[:, :3], se3.compose(dR, np.concatenate(
        [np.zeros((B, 3)), W[:, 3:]], axis=1))[:, 3:]], axis=1)
    lim = np.asarray(hand.joint_limits, dtype=float)
    span = np.maximum(lim[:, 1] - lim[:, 0], 1e-9)
    Q = grasps.joints + rng.standard_normal(grasps.joints.shape) * config.joint_step * span * scale
    return GraspBatch(W, hand.project_to_coupling(np.clip(Q, lim[:, 0], lim[:, 1])))


@dataclass
class ScoredGrasps:
    """A batch with its total and per-expert log-values."""

    grasps: GraspBatch
    values: np.ndarray
    per_expert: dict[str, np.ndarray]

    def subset(self, idx: Any) -> ScoredGrasps:
        return ScoredGrasps(self.grasps.subset(idx), self.values[idx],
                            {k: v[idx] for k, v in self.per_expert.items()})

    def ranked(self) -> ScoredGrasps:
        return self.subset(np.argsort(-self.values, kind="stable"))


def simulated_annealing(start: ScoredGrasps, poe: ProductOfExperts, context: ExpertContext,
                        config: SynthesisConfig, rng: np.random.Generator,
                        n_iterations: int | None = None,
                        selection_steps: Sequence[int] = ()) -> ScoredGrasps:
    """Vectorised simulated annealing on ``log L`` (eq. 5.21), one chain per grasp.

    The temperature decays linearly from ``initial_temperature`` to ``final_temperature``
    (section 5.6); step sizes shrink with it (down to 10%). A proposal is accepted with probability
    ``min(1, exp((L' - L) / T))``. At each iteration listed in ``selection_steps`` the chains
    are ranked and only the top ``keep_fraction`` continue (Alg. 7 lines 16-18). The best
    state each chain visited is returned.
    """
    hand = context.hand
    K = config.n_iterations if n_iterations is None else n_iterations
    cur, best = start, start
    T0 = config.initial_temperature
    for k in range(K):
        if k in selection_steps:
            keep = max(1, int(round(config.keep_fraction * len(best.values))))
            order = np.argsort(-best.values, kind="stable")[:keep]
            cur, best = cur.subset(order), best.subset(order)
        # linear decay (section 5.6) from T0 towards the final temperature
        T = max(T0 + (config.final_temperature - T0) * k / K, 1e-6 * T0)
        prop = perturb(cur.grasps, hand, 0.1 + 0.9 * T / T0, config, rng)
        v, per = poe.evaluate(prop, context)
        with np.errstate(over="ignore", invalid="ignore"):
            d = np.where(np.isfinite(v), v - cur.values, -np.inf)
            d = np.where(np.isnan(d), np.inf, d)  # from -inf to finite: always accept
            acc = (d >= 0) | (rng.random(len(v)) < np.exp(np.minimum(d, 0) / T))
        acc &= np.isfinite(v)
        if np.any(acc):
            new = ScoredGrasps(GraspBatch(prop.wrist_poses, prop.joints), v, per)
            cur = _merge(cur, new, acc)
        better = cur.values > best.values
        if np.any(better):
            best = _merge(best, cur, better)
    if K in selection_steps:
        keep = max(1, int(round(config.keep_fraction * len(best.values))))
        best = best.ranked().subset(np.arange(keep))
    return best


def _merge(a: ScoredGrasps, b: ScoredGrasps, mask: np.ndarray) -> ScoredGrasps:
    m = mask[:, None]
    g = GraspBatch(np.where(m, b.grasps.wrist_poses, a.grasps.wrist_poses),
                   np.where(m, b.grasps.joints, a.grasps.joints))
    return ScoredGrasps(g, np.where(mask, b.values, a.values),
                        {k: np.where(mask, b.per_expert[k], a.per_expert[k]) for k in a.per_expert})


def offline_synthesis(query: QueryModel, poe: ProductOfExperts, context: ExpertContext,
                      config: SynthesisConfig, rng: np.random.Generator,
                      timings: dict[str, float] | None = None) -> ScoredGrasps:
    """Alg. 7: sample ``N`` candidates, select the top ``p%`` and anneal; ranked output.

    Beyond the thesis, with ``config.sampling_rounds > 1``: while a hard expert rejects
    every grasp of a round, Alg. 7 runs again on fresh samples of the same query
    densities, up to ``sampling_rounds`` times in all (rejection sampling carried on until
    something is accepted; a round that accepts a grasp ends it, so the rounds change
    nothing where one round finds a grasp). ``timings["sampling_rounds"]`` counts them
    (when more than one is allowed).
    """
    out = _offline_round(query, poe, context, config, rng, timings)
    rounds = 1
    while rounds < config.sampling_rounds and not np.any(np.isfinite(out.values)):
        out = _offline_round(query, poe, context, config, rng, timings)
        rounds += 1
    if timings is not None and config.sampling_rounds > 1:
        timings["sampling_rounds"] = timings.get("sampling_rounds", 0.0) + rounds
    return out


def _offline_round(query: QueryModel, poe: ProductOfExperts, context: ExpertContext,
                   config: SynthesisConfig, rng: np.random.Generator,
                   timings: dict[str, float] | None = None) -> ScoredGrasps:
    """One run of Alg. 7 (see :func:`offline_synthesis`)."""
    t0 = time.perf_counter()
    H = sample_grasps(query, context.hand, config.n_candidates, rng)  # lines 8-14
    # beyond the thesis: samples a hard expert rejects but can repair (a finger in the
    # table) are moved to the nearest grasp it accepts before the ranking
    G = poe.project(H, context) if config.project_samples else H
    v, per = poe.evaluate(G, context)
    scored = ScoredGrasps(GraspBatch(G.wrist_poses, G.joints), v, per)
    steps = sorted(set(config.selection_steps))
    if 0 in steps:  # the selection at k = 0 is the ranking of the samples (Fig. 5.11)
        keep = max(1, int(round(config.keep_fraction * len(v))))
        scored = scored.ranked().subset(np.arange(keep))
        steps = [s for s in steps if s != 0]
    t1 = time.perf_counter()
    # without optimisation (K = 0) the ranked samples are the result: no annealing call
    out = (simulated_annealing(scored, poe, context, config, rng, selection_steps=steps)
           if config.n_iterations > 0 else scored)
    t2 = time.perf_counter()
    if config.close_to_contact:
        out = _close(out, poe, context, config)
    t3 = time.perf_counter()
    if timings is not None:
        # the three stages of Fig. 5.11 (query density is timed by the caller); contact
        # closure is beyond the thesis and timed on its own
        timings["sampling_ranking_s"] = timings.get("sampling_ranking_s", 0.0) + t1 - t0
        timings["optimisation_s"] = timings.get("optimisation_s", 0.0) + t2 - t1
        timings["contact_closure_s"] = timings.get("contact_closure_s", 0.0) + t3 - t2
    return out.ranked()


def _close(scored: ScoredGrasps, poe: ProductOfExperts, context: ExpertContext,
           config: SynthesisConfig) -> ScoredGrasps:
    """Close the grasps onto the object and score them again (see contact_closure)."""

    ok = np.isfinite(scored.values)
    if not np.any(ok):
        return scored
    col = next((e for e in poe.experts if isinstance(e, MeasuresPenetration)), None)
    closed = close_to_contact(scored.grasps.subset(ok), context, config.contact_tolerance,
                              collision=col)
    v, per = poe.evaluate(closed, context)
    done = ScoredGrasps(closed, v, per)
    if np.all(ok):
        return done
    return _concat([done, scored.subset(~ok)])


def pregrasps(poe: ProductOfExperts, grasps: GraspBatch, context: ExpertContext
              ) -> np.ndarray | None:
    """The pre-grasp joints ``(B, n_joints)`` chosen by the first expert of ``poe`` that
    chooses them (:class:`~mantra.interfaces.expert.ShapesPregrasp`, e.g. the support
    plane opening the hand less near the table), evaluated in ``context`` (the frame the
    experts scored the grasps in); ``None`` without one (:func:`to_grasps` then uses the
    demonstrated ``h^t``)."""
    shaper = next((e for e in poe.experts if isinstance(e, ShapesPregrasp)), None)
    if shaper is None or not len(grasps):
        return None
    chosen = np.asarray(shaper.pregrasp_joints(grasps, context), dtype=float)
    if chosen.shape != np.shape(grasps.joints) or not np.all(np.isfinite(chosen)):
        raise ValidationError(f"expert {shaper.name!r}: pregrasp_joints() must return "
                              f"finite joints of shape {np.shape(grasps.joints)}; got "
                              f"{chosen.shape}")
    return chosen


def to_grasps(scored: ScoredGrasps, query: QueryModel, hand: Any, config: SynthesisConfig,
              model_index: int = 0, pregrasp: np.ndarray | None = None) -> list[Grasp]:
    """Turn a ranked batch into :class:`Grasp` records with reach trajectories; the
    pre-grasp joints are ``pregrasp`` ``(B, n_joints)`` (:func:`pregrasps`) or the
    demonstrated ``h^t`` on the hand's coupling."""
    traj = reach_waypoints(scored.grasps.wrist_poses, config.approach_axis,
                           config.pregrasp_distance, config.lift_height)
    B = len(scored.values)
    pre = (np.repeat(hand.project_to_coupling(
        query.grasp_model.hand_configuration.pregrasp)[0][None], B, axis=0)
        if pregrasp is None else np.asarray(pregrasp, dtype=float))
    # the links the demonstration touched with (one contact model each): which fingers
    # take part in the grasp, for a guarded close (mantra.grasp.guarded_close)
    links = [str(x) for x in query.grasp_model.links]
    return [Grasp(scored.grasps.wrist_poses[i].copy(), scored.grasps.joints[i].copy(),
                  float(scored.values[i]),
                  {k: float(v[i]) for k, v in scored.per_expert.items()},
                  traj[i], pre[i].copy(), str(hand.name), model_index,
                  {"contact_links": list(links)})
            for i in range(B)]


def _prepare(models: Any, hand: Any) -> tuple[list[GraspModel], Any]:
    ms = [models] if isinstance(models, GraspModel) else list(models)
    if not ms:
        raise ValidationError("synthesize needs at least one GraspModel")
    hands = {m.hand for m in ms}
    if len(hands) != 1:
        raise ValidationError(f"all grasp models must be learnt with the same hand; got {hands}")
    if hand is None or isinstance(hand, str):
        hand = registry.create("hand", hand or ms[0].hand, {})
    if hand.name != ms[0].hand:
        raise ValidationError(f"the grasp models were learnt with hand {ms[0].hand!r}, "
                              f"not {hand.name!r}")
    return ms, hand


def synthesize(models: Any, cloud_or_object_model: Any, hand: Any = None, experts: Any = None,
               config: SynthesisConfig | dict[str, Any] | None = None, rng: Any = None,
               timings: dict[str, float] | None = None) -> list[Grasp]:
    """Offline grasp synthesis (Alg. 7) for one object from one or several grasp models.

    Parameters
    ----------
    models : GraspModel or sequence of GraspModel
    cloud_or_object_model : array of shape (N, 3), (points, normals) or ObjectModel
    hand : BaseHand or str, optional
        Default: the models' hand from the registry.
    experts : sequence, optional
        Expert instances/names/specs (default: contact_query, hand_configuration, collision, support_plane).
    config : SynthesisConfig or dict, optional
    rng : Generator or int, optional
        Same seed -> same grasps.
    timings : dict, optional
        Filled with the stages of Fig. 5.11, ``query_density_s``, ``sampling_ranking_s``,
        ``optimisation_s`` (annealing only), plus ``contact_closure_s`` and
        ``n_evaluated`` (product-of-experts evaluations).

    Returns
    -------
    list of Grasp, best first, at most ``config.n_results``; grasps rejected by a hard
    expert are left out (the list is empty when every candidate was rejected).
    """
    cfg = config if isinstance(config, SynthesisConfig) else SynthesisConfig(**(config or {}))
    g = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    ms, hand = _prepare(models, hand)
    om = as_object_model(cloud_or_object_model, radius=cfg.feature_radius)
    poe = ProductOfExperts(experts)
    final = ProductOfExperts(cfg.final_experts) if cfg.final_experts else None
    out: list[Grasp] = []
    for mi, m in enumerate(ms):
        t0 = time.perf_counter()
        query = fit_query_densities(m, om, cfg.n_query_samples, g, cfg.query_density_params,
                                    cfg.feature_resolution, cfg.query_density,
                                    cfg.query_frame)
        if timings is not None:
            timings["query_density_s"] = timings.get("query_density_s", 0.0) + (
                time.perf_counter() - t0)
        ctx = ExpertContext(hand=hand, object_model=om, query=query)
        scored = offline_synthesis(query, poe, ctx, cfg, g, timings)
        grasps = to_grasps(scored, query, hand, cfg, mi, pregrasps(poe, scored.grasps, ctx))
        if final is not None:
            t1 = time.perf_counter()
            _final_scores(grasps, scored, final, ctx)
            if timings is not None:
                timings["final_experts_s"] = timings.get("final_experts_s", 0.0) + (
                    time.perf_counter() - t1)
        out.extend(grasps)
    if timings is not None:
        timings["n_evaluated"] = float(poe.n_evaluated)
    # grasps a hard expert rejected (log L = -inf) are not grasps: drop them
    out = [gr for gr in out if np.isfinite(gr.log_value)]
    out.sort(key=lambda gr: -gr.log_value)
    return out[: cfg.n_results]


def _final_scores(grasps: list[Grasp], scored: ScoredGrasps, final: ProductOfExperts,
                  context: ExpertContext) -> None:
    """Add the log-values of the ``final_experts`` product to each finite grasp's
    ``log_value`` and ``expert_log_values`` in place; the caller ranks them again."""
    ok = np.flatnonzero([np.isfinite(gr.log_value) for gr in grasps])
    if not len(ok):
        return
    total, per = final.evaluate(scored.grasps.subset(ok), context)
    for j, i in enumerate(ok):
        grasps[i].log_value += float(total[j])
        for name, v in per.items():
            grasps[i].expert_log_values[name] = (
                grasps[i].expert_log_values.get(name, 0.0) + float(v[j]))


def _concat(batches: list[ScoredGrasps]) -> ScoredGrasps:
    g = GraspBatch(np.concatenate([b.grasps.wrist_poses for b in batches]),
                   np.concatenate([b.grasps.joints for b in batches]))
    keys = batches[0].per_expert.keys()
    return ScoredGrasps(g, np.concatenate([b.values for b in batches]),
                        {k: np.concatenate([b.per_expert[k] for b in batches]) for k in keys})
