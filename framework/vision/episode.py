"""One active-vision grasping episode in simulation (thesis chapter 6, Alg. 13).

An object is placed on the table; the depth camera is moved to each chosen view of the
34-view set (:meth:`mantra.vision.views.ViewSet.thesis`) and senses the scene from that
pose; each scan is inserted into the occupancy map Lambda from the camera's optical
centre, and its segmented object points (table and far points removed) are fused into
Gamma (eq. 6.1). Grasps are synthesised on Gamma_t after every phase-1 view; the
planned contacts Omega (eq. 6.2-6.6) and the voxels the hand sweeps along the reach
(Lambda_c, eq. 6.15) come from the hand's link surfaces at the grasp and along the reach
trajectory (:mod:`mantra.vision.grasp_geometry`). The chosen trajectory is executed with
:func:`mantra.grasp.execution.grasp_trial`.

Two conditions (``ActiveVisionConfig.arm``): ``None``, the floating hand (teleported to
the pre-grasp; Lambda_c from the pre-grasp to the grasp), and an arm from pybullet_data
standing at the table's edge (``arm_base``) that carries the hand on its flange from its
home configuration (:func:`mantra.motion.arm_reach.plan_arm_reach`): Lambda_c is then the
arm's moving links and the hand at every step of the reach
(:func:`mantra.vision.grasp_geometry.arm_swept_points`), and the executed grasp is the
arm driven along that joint trajectory in the engine.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from pydantic import Field, field_validator, model_validator
from pydantic import ValidationError as PydanticValidationError

from mantra import registry
from mantra.component import format_pydantic_errors
from mantra.config import ExpertSpec, StrictModel
from mantra.errors import BackendError, MantraError, ValidationError
from mantra.geometry.pointcloud import remove_statistical_outliers, voxel_downsample
from mantra.grasp.pipeline import GraspRunner, expert_specs
from mantra.grasp.synthesis import SynthesisConfig, check_experts
from mantra.interfaces.view_utility import ROLES, CameraIntrinsics, ViewContext
from mantra.kinematics.arm import Arm
from mantra.motion.arm_reach import ArmReach, plan_arm_reach
from mantra.objects import get_object
from mantra.vision.grasp_geometry import (
    arm_swept_points,
    contact_regions,
    grasp_contacts,
    oriented_normals,
    swept_points,
    without_contact_region,
)
from mantra.vision.nbv import Candidate, Plan, Planner, active_grasp
from mantra.vision.occupancy import OccupancyMap
from mantra.vision.views import ViewSet


class ActiveVisionConfig(StrictModel):
    """Settings of an active-vision episode (``mantra vision run``, the ``active_grasp``
    campaign trial).

    Thresholds: ``alpha`` on the collision probability (Alg. 13), ``beta`` on the safety
    information gain in nats per visible voxel (Alg. 11); the thesis gives neither value.
    ``beta = 0``: explore while some view sees a swept voxel not yet cleared (the safety
    gain is the mean over the visible swept voxels, cleared ones adding 0 and an unknown
    one 0.041 nats), so a positive ``beta`` stops safety exploration while a view still
    sees unknown swept voxels if they are fewer than ``beta / 0.041`` of what it sees.
    """

    strategy: Literal["nbv", "random", "full"] = "nbv"
    hand: str = "wsg50"
    demonstration: str | None = Field(None, description="default: the hand's "
                                      "default_demonstration")
    density: str = "gmm"
    backend: str = "pybullet"
    backend_params: dict[str, Any] = Field(default_factory=dict, description="parameters "
                                           "of the backend plugin, e.g. {mimic_drive: servo}")
    camera: str = Field("depth_camera", description="sensor plugin (mantra.registry kind "
                        "'sensor') that captures the views")
    voxel_size: float = Field(0.0025, gt=0, description="m (section 6.2.1)")
    alpha: float = Field(0.5, ge=0, le=1)
    beta: float = Field(0.0, ge=0)
    min_views: int = Field(2, ge=1)
    max_views: int = Field(7, ge=1)
    max_safety_views: int = Field(5, ge=0)
    max_cycles: int = Field(3, ge=1)
    views_per_phase: list[tuple[int, int]] | None = None
    nbv_plan: dict[str, Any] = Field(
        default_factory=dict, description="random without views_per_phase: settings over "
        "this episode's for the nbv plan whose views per phase it copies, e.g. "
        "{min_link_contacts: 20} for an ungated baseline that takes the gated nbv's views")
    random_first_view: Literal["fixed", "random"] = Field(
        "fixed", description="the random baseline's first view: nbv's fixed first view "
        "(the thesis' baseline differs only in the later views) or a random one (how "
        "results/active_vision_table6_1 ran)")
    n_views: int = Field(34, ge=1)
    radii: list[float] = Field(default_factory=lambda: [0.45, 0.60])
    width: int = Field(640, ge=8)
    height: int = Field(480, ge=8)
    focal: float = Field(525.0, gt=0, description="px at 640 wide; scaled with width")
    noise: bool = True
    max_range: float = Field(1.0, gt=0, description="rays longer than this carve no hit (m)")
    ig_stride: int = Field(8, ge=1, description="ray stride (px) of the view utilities "
                           "whose Params have a 'stride' (those that cast rays)")
    utilities: dict[str, str] = Field(
        default_factory=lambda: {r: r for r in ROLES},
        description="the view utility of each role of Alg. 9-13 (contact, "
                    "information_gain, safety); each must declare that role")
    utility_params: dict[str, dict[str, Any]] = Field(
        default_factory=dict, description="parameters per view utility name, over its "
                                          "defaults (and the ig_stride)")
    workspace_radius: float = Field(0.25, gt=0)
    workspace_height: float = Field(
        0.3, gt=0, description="m above the table an object of the scene may reach "
        "(2.5 times the tallest object of Table 6.1's set, 0.12 m); only the arm "
        "condition's arm_clip: workspace uses it")
    table_height: float = 0.0
    contact_distance: float = Field(0.01, gt=0)
    free_voxels: Literal["cleared", "map_probability"] = Field(
        "cleared", description="p_s of a known free voxel in eq. 6.15: 'cleared' counts it "
        "as 0 (ours), 'map_probability' at its clamped map probability (>= 0.12; the "
        "equation as printed)")
    min_link_contacts: int = Field(
        20, ge=0, description="points of Gamma_t each demonstrated contact link must touch "
        "for a grasp to count as found (Alg. 9 line 10); 0: any synthesised grasp")
    lift_height: float = Field(0.2, gt=0)
    hold_s: float = Field(2.0, ge=0)
    synthesis: dict[str, Any] = Field(default_factory=dict)
    experts: list[ExpertSpec] | None = Field(
        None, description="the product of experts of eq. 5.19 (names or {name, params}); "
        "None: mantra.grasp.synthesis.default_experts. Every expert that takes a table "
        "plane keeps the hand above table_height, and a list without a hard support "
        "plane gets the default one (a known table is a hard constraint)")
    closing: Literal["linear", "guarded"] = Field(
        "linear", description="how the hand closes on the executed grasp: 'linear', every "
        "joint linearly in time (the thesis'); 'guarded' (mantra's, "
        "mantra.grasp.guarded_close), each finger of the grasp that touches the object "
        "waits for the others, for hands whose fingers move independently")
    arm: Literal["kuka_iiwa", "panda"] | None = Field(
        None, description="None: the floating hand (teleported to the pre-grasp; Lambda_c "
        "from the pre-grasp on); an arm of pybullet_data: the hand on its flange reaches "
        "from the arm's home configuration, and Lambda_c is the arm and hand swept from "
        "there")
    arm_base: list[float] = Field(
        default_factory=lambda: [-0.55, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], min_length=7,
        max_length=7, description="world pose of the arm's root: at the table's edge "
        "(the table spans x, y in [-0.5, 0.5]), facing the object at the origin")
    arm_home: list[float] | None = Field(
        None, description="the arm's home configuration (rad); default "
        "mantra.kinematics.arm.HOME_CONFIGURATIONS")
    arm_grasps: int = Field(5, ge=1, description="synthesised grasps tried, best first, "
                            "for one the arm reaches (rejection by reachability, the hard "
                            "kinematic-feasibility expert of section 5.2.4.3)")
    arm_clip: Literal["workspace", "map", "none"] = Field(
        "workspace", description="arm condition: which swept voxels eq. 6.15 leaves out "
        "(counted as swept_outside, never as free): 'workspace', those outside the "
        "objects' workspace (within workspace_radius of the centre, where the "
        "segmentation looks for Gamma, and at most workspace_height above the table: "
        "where an object can stand); 'map', "
        "those outside the map's box (the view sphere's); 'none', none: the ones outside "
        "the map count as unknown (p_s = 0.5)")

    @field_validator("nbv_plan")
    @classmethod
    def _plan_fields(cls, v: dict[str, Any]) -> dict[str, Any]:
        bad = sorted(set(v) - set(cls.model_fields) | set(v) & {"strategy", "nbv_plan",
                                                                 "views_per_phase"})
        if bad:
            raise ValueError(f"nbv_plan cannot set {bad}: it takes ActiveVisionConfig "
                             "settings other than strategy, views_per_phase and nbv_plan")
        try:
            cls(**v)
        except PydanticValidationError as exc:
            raise ValueError("nbv_plan: " + "; ".join(format_pydantic_errors(exc))) from None
        return v

    @model_validator(mode="after")
    def _backend_params(self) -> ActiveVisionConfig:
        if self.backend_params:
            from mantra.config import check_backend_params

            try:
                check_backend_params(self.backend, self.backend_params, "active vision")
            except (MantraError, KeyError) as exc:
                raise ValueError(" ".join(str(exc).split())) from None
        return self

    @model_validator(mode="after")
    def _closing(self) -> ActiveVisionConfig:
        if self.closing == "guarded":
            from mantra.grasp.guarded_close import check_closing

            try:
                check_closing(self.closing, registry.create("hand", self.hand, {}))
            except MantraError as exc:
                raise ValueError(" ".join(str(exc).split())) from None
        return self

    @field_validator("experts")
    @classmethod
    def _experts(cls, v: list[ExpertSpec] | None) -> list[ExpertSpec] | None:
        if v is None:
            return v
        if not v:
            raise ValueError("experts must list at least one expert; leave it out for "
                             "eq. 5.19's")
        check_experts(v)  # unknown names and bad params, before any episode runs
        return v

    def expert_specs(self) -> list[dict[str, Any]] | None:
        """The experts the episode's synthesis runs with (:attr:`experts` with the table
        plane, :func:`mantra.grasp.pipeline.expert_specs`); None: eq. 5.19's defaults."""
        if self.experts is None:
            return None
        return expert_specs(list(self.experts), self.table_height)

    @field_validator("utilities")
    @classmethod
    def _roles(cls, v: dict[str, str]) -> dict[str, str]:
        bad = sorted(set(v) - set(ROLES))
        if bad:
            raise ValueError(f"unknown roles {bad}; the roles of Alg. 9-13 are "
                             f"{', '.join(ROLES)}")
        return {**{r: r for r in ROLES}, **v}

    def intrinsics(self) -> CameraIntrinsics:
        f = self.focal * self.width / 640.0
        return CameraIntrinsics(self.width, self.height, f, f, (self.width - 1) / 2,
                                (self.height - 1) / 2, 0.05, 3.0)

    def synthesis_config(self) -> SynthesisConfig:
        from pydantic import ValidationError as PydanticValidationError


        try:
            return SynthesisConfig(**self.synthesis)
        except PydanticValidationError as exc:
            raise ValidationError("invalid synthesis settings of the active-vision episode: "
                                  + "; ".join(format_pydantic_errors(exc))) from None


@dataclass
class Episode:
    """Result of :func:`run_episode`."""

    object: str
    strategy: str
    plan: Plan
    success: bool
    reason: str
    timings: dict[str, float]
    view_poses: np.ndarray
    center: np.ndarray
    cloud: np.ndarray
    occupancy: OccupancyMap
    execution: dict[str, Any] = field(default_factory=dict)
    executed: dict[str, Any] = field(default_factory=dict)
    rejected_views: list[tuple[int, str]] = field(default_factory=list)
    n_grasp_plans: int = 0
    #: grasps synthesised but not counted as found: a demonstrated contact link touched
    #: fewer than ``min_link_contacts`` points of Gamma_t
    n_without_contacts: int = 0
    #: the object model of Gamma (with outward normals in ``normals``), grasp model, hand
    object_model: Any = None
    normals: Any = None
    model: Any = None
    hand: Any = None
    #: the arm condition: phase-1 grasp plans none of whose first ``arm_grasps`` grasps
    #: the arm reaches
    n_unreachable: int = 0

    def metrics(self) -> dict[str, Any]:
        """Table 6.1's numbers of the episode and its timings: ``wall_<phase>_s`` per phase
        (``phase1``, ``phase2``, ``execution``, ``total``) and the non-overlapping stages
        ``time_<phase>_<stage>_s`` (sensing, mapping, synthesis, contacts, selection,
        collision)."""
        p = self.plan
        out: dict[str, Any] = {
            "views_phase1": p.n_phase1, "views_phase2": p.n_phase2,
            "views_total": len(p.views), "cycles": len(p.cycles),
            "grasp_views": p.chosen.n_views if p.chosen is not None else np.nan,
            "collision_probability": (p.collision_probability
                                      if p.collision_probability is not None else np.nan),
            "safe": bool(p.safe), "views": list(p.views),
            "grasps_without_contacts": self.n_without_contacts,
            # the arm condition's unreachable plans, also when no grasp was executed
            **({"arm_unreachable_plans": self.n_unreachable} if self.n_unreachable else {}),
            "views_per_phase": [list(x) for x in p.views_per_phase()],
            **self._swept_volume(),
            "cycle_collision_probabilities": [
                [None if x is None else float(x) for x in c]
                for c in p.cycle_collision_probabilities()],
        }
        out.update(self.timings)
        return out

    def _swept_volume(self) -> dict[str, Any]:
        """The executed trajectory's swept voxels Lambda_c by label, and eq. 6.15 both
        ways (ours and as printed), under the map it was last judged on."""
        c = self.plan.chosen
        est = getattr(c, "collision", None)
        if est is None:
            return {}
        out = {"swept_voxels": est.n_voxels, "swept_free": est.n_free,
               "swept_occupied": est.n_occupied, "swept_unknown": est.n_unknown,
               "collision_probability_cleared": est.probability,
               "collision_probability_as_printed": est.probability_as_printed}
        if c.motion is not None:  # the arm condition: what the arm adds, what was clipped
            out.update({"swept_arm": c.swept_arm, "swept_outside": c.swept_outside,
                        "arm_waypoints": c.motion.n_waypoints,
                        "arm_unreachable_plans": self.n_unreachable})
        return out


class SimulatedWorld:
    """The :class:`mantra.vision.nbv.World` of a simulated scene.

    Parameters
    ----------
    backend : SimulationBackend
        With the object loaded.
    views : ViewSet
    config : ActiveVisionConfig
    model : GraspModel
    hand : BaseHand
    rng : numpy.random.Generator
    on_event : callable, optional
        Called with a dict after every view (``index``, ``phase``, ``n_points``...).
    """

    def __init__(self, backend: Any, views: ViewSet, config: ActiveVisionConfig, model: Any,
                 hand: Any, rng: np.random.Generator,
                 on_event: Callable[[dict[str, Any]], None] | None = None,
                 runner: GraspRunner | None = None) -> None:
        c = config
        self.backend, self.views, self.cfg = backend, views, c
        self.model, self.hand, self.rng = model, hand, rng
        #: the grasp pipeline's steps (object model, synthesis with the table plane)
        self.runner = runner or GraspRunner(hand, density=c.density,
                                            synthesis=c.synthesis_config(),
                                            table_height=c.table_height,
                                            closing=c.closing)
        self.on_event = on_event
        self.n_views = len(views)
        self.intrinsics = c.intrinsics()
        self.camera = registry.create("sensor", c.camera, {
            "width": c.width, "height": c.height, "fx": self.intrinsics.fx,
            "fy": self.intrinsics.fy, "noise": c.noise, "remove_table": False,
            "workspace_radius": None})
        self.occupancy = OccupancyMap(c.voxel_size)
        self.center = views.center
        self._points: list[np.ndarray] = []
        self._origins: list[np.ndarray] = []
        self._cloud: np.ndarray | None = None
        self._om: Any = None
        self._normals = np.zeros((0, 3))
        self.synthesis = self.runner.synthesis
        self.timings: dict[str, float] = {}
        self.n_grasp_plans = 0
        self.n_without_contacts = 0
        self._phase = "phase1"
        self._utilities: dict[str, Any] = {}
        #: the arm condition: the arm at its base with the hand on its flange
        self.arm: Arm | None = None
        if c.arm is not None:
            self.arm = Arm.from_pybullet_data(c.arm, mount=hand.flange_mount_pose(),
                                              base=np.asarray(c.arm_base, dtype=float))
            if c.arm_home is not None:
                if len(c.arm_home) != self.arm.n_joints:
                    raise ValidationError(
                        f"arm_home has {len(c.arm_home)} values; arm {c.arm!r} has "
                        f"{self.arm.n_joints} joints ({', '.join(self.arm.joint_names)})")
                self.arm.home = np.asarray(c.arm_home, dtype=float)
        self.n_unreachable = 0

    def _tick(self, key: str, t0: float) -> None:
        k = f"time_{self._phase}_{key}_s"
        self.timings[k] = self.timings.get(k, 0.0) + time.perf_counter() - t0

    # -- World ----------------------------------------------------------------------

    def capture(self, view: int, phase: str) -> None:
        self._phase = phase
        t0 = time.perf_counter()
        pose = self.views[view]
        scan = self.camera.observe(self.backend, self.rng, poses=pose[None])
        self._tick("sensing", t0)
        t0 = time.perf_counter()
        if len(scan.points):
            self.occupancy.insert_point_cloud(scan, max_range=self.cfg.max_range)
        P = np.asarray(scan.points, dtype=float)
        keep = (P[:, 2] >= self.cfg.table_height + 0.005) & (
            np.linalg.norm(P[:, :2] - self.center[:2], axis=1) <= self.cfg.workspace_radius)
        seg = P[keep]  # segmented(gamma): the table and far points removed
        self._points.append(seg)
        self._origins.append(np.repeat(pose[None, :3], len(seg), axis=0))
        self._cloud, self._om = None, None
        self._tick("mapping", t0)
        if self.on_event is not None:
            self.on_event({"kind": "view", "index": int(view), "phase": phase,
                           "n_points": int(len(seg)), "n_cloud": int(sum(map(len, self._points)))})

    def cloud(self) -> tuple[np.ndarray, np.ndarray]:
        """Gamma_t (eq. 6.1): the union of the segmented clouds, outliers removed and
        thinned to the map's voxel size; ``(points (N, 3), origins (N, 3))``."""
        if self._cloud is None:
            P = np.concatenate(self._points) if self._points else np.zeros((0, 3))
            orig = np.concatenate(self._origins) if self._origins else np.zeros((0, 3))
            if len(P) > 50:
                k = remove_statistical_outliers(P, k=20, std_ratio=2.0)
                P, orig = P[k], orig[k]
            if len(P):
                P2, _ = voxel_downsample(P, self.cfg.voxel_size)
                from scipy.spatial import cKDTree

                orig = orig[cKDTree(P).query(P2)[1]]
                P = P2
            self._cloud = np.concatenate([P, orig], axis=1)
        return self._cloud[:, :3], self._cloud[:, 3:]

    def object_model(self) -> Any:
        if self._om is None:
            P, orig = self.cloud()
            om = self.runner.object_model(P)
            self._normals = oriented_normals(om.points, om.normals, orig)
            self._om = om
        return self._om

    def _object_model_if_dense(self) -> Any:
        """The object model, or None while Gamma_t is too sparse for surface features
        (fewer than 50 points, or too few within the feature radius)."""
        P, _ = self.cloud()
        if len(P) < 50:
            return None
        try:
            return self.object_model()
        except ValidationError as exc:
            if "too small for this cloud" not in str(exc):
                raise
            return None

    def find_grasp(self) -> Candidate | None:
        t0 = time.perf_counter()
        om = self._object_model_if_dense()
        if om is None:
            return None  # no grasp yet
        grasps = self.runner.synthesize(self.model, om, self.rng)
        self.n_grasp_plans += 1
        self._tick("synthesis", t0)
        if not grasps:
            return None
        t0 = time.perf_counter()  # Omega, the link-contact test and Lambda_c of the grasp
        g, motion = grasps[0], None
        if self.arm is not None:
            g, motion = self._reachable_grasp(grasps)
            if g is None:
                self._tick("contacts", t0)
                return None  # no grasp the arm reaches
        on_all_links = self._has_link_contacts(g, om.points)
        self.n_without_contacts += int(not on_all_links)
        contacts = grasp_contacts(self.hand, g, om.points, self._normals,
                                  self.cfg.contact_distance)
        is_arm = None
        if motion is None:
            reach = swept_points(self.hand, g, None, table_height=self.cfg.table_height,
                                 margin=self.cfg.contact_distance)
        else:
            reach, is_arm = arm_swept_points(self.hand, g, motion,
                                             table_height=self.cfg.table_height,
                                             margin=self.cfg.contact_distance,
                                             voxel=self.cfg.voxel_size)
            reach, is_arm = voxel_centres(reach, self.cfg.voxel_size, is_arm)
        swept = without_contact_region(reach, None if contacts is None else contacts.points,
                                       self.cfg.contact_distance)
        if motion is not None:
            swept = swept[self._kept(swept)]
        self._tick("contacts", t0)
        return Candidate(g, len(self._points), contacts, swept, reach=reach,
                         contacts_on_all_links=on_all_links, motion=motion,
                         reach_is_arm=is_arm)

    def _reachable_grasp(self, grasps: list[Any]) -> tuple[Any, ArmReach | None]:
        """The best of the first ``arm_grasps`` synthesised grasps whose arm reach
        (:func:`mantra.motion.arm_reach.plan_arm_reach`, from the home configuration)
        is feasible, and that reach; ``(None, None)`` if none is."""
        assert self.arm is not None
        for g in grasps[: self.cfg.arm_grasps]:
            T = np.asarray(g.trajectory, dtype=float)
            motion = plan_arm_reach(self.arm, T[0], T[1], lift_height=self.cfg.lift_height,
                                    table_height=self.cfg.table_height)
            if motion.reachable:
                return g, motion
        self.n_unreachable += 1
        return None, None

    def _map_box(self) -> np.ndarray:
        """The map's workspace ``(2, 3)``: the box of the view sphere around the object."""
        r = max(self.cfg.radii)
        return np.stack([self.center - r, self.center + r])

    def _inside_map(self, S: np.ndarray) -> np.ndarray:
        lo, hi = self._map_box()
        return ~np.any((S < lo) | (S > hi), axis=1)

    def _kept(self, S: np.ndarray) -> np.ndarray:
        """Which swept voxels ``(K, 3)`` of an arm reach eq. 6.15 counts (``arm_clip``)."""
        inside = self._inside_map(S)
        if self.cfg.arm_clip == "workspace":
            inside &= ((np.linalg.norm(S[:, :2] - self.center[:2], axis=1)
                        <= self.cfg.workspace_radius)
                       & (S[:, 2] <= self.cfg.table_height + self.cfg.workspace_height))
        return inside

    def _has_link_contacts(self, grasp: Any, points: np.ndarray) -> bool:
        """Whether ``grasp`` has planned contacts Omega on every link that touched the
        object in the demonstration (the links with a contact model): at least
        ``min_link_contacts`` points of Gamma_t within ``contact_distance`` of each.

        Alg. 9 stops once |V| >= 2 and a grasp was found, and section 6.2 reads the
        test as "a grasp trajectory and contacts are found". A grasp synthesised on two
        views often places a finger on the side the cameras have not seen (a thumb under
        a sphere, behind a box): it has contacts for some links only, and executed it
        slips. Such a grasp is not counted as found (``Candidate.contacts_on_all_links``),
        so Alg. 10 keeps selecting views (information gain, no contacts yet). With the
        DLR/HIT II tripod, nbv lifted 10/14 Table 6.1 objects (one trial each) against 6/14
        counting any grasp, and 67.9% over 4 trials against 42.9% for random views
        (results/active_vision_table6_1/README.md)."""
        m = self.cfg.min_link_contacts
        if m <= 0:
            return True
        regions = contact_regions(self.hand, grasp, points, self.cfg.contact_distance)
        links = list(getattr(self.model, "contact_models", None) or self.hand.contact_links)
        return all(len(regions.get(ln, ())) >= m for ln in links)

    def _contact_region(self, candidate: Candidate) -> np.ndarray:
        """The object points the contact links touch at the grasp pose: the planned
        contacts Omega and, on the cloud as it is now, the points within
        ``contact_distance`` of the contact links. Views taken after planning reveal more
        of the surface the fingers close on; touching it at the grasp pose is the grasp,
        not an unexpected collision (a WSG 50 pad closing on a mug wall seen only later
        otherwise put p = 1 on a grasp that succeeded)."""
        parts = [] if candidate.contacts is None else [np.asarray(candidate.contacts.points)]
        g = candidate.grasp
        om = self._object_model_if_dense() if hasattr(g, "wrist_pose") else None
        now = None if om is None else grasp_contacts(
            self.hand, g, om.points, self._normals, self.cfg.contact_distance)
        if now is not None:
            parts.append(np.asarray(now.points))
        return np.concatenate(parts) if parts else np.zeros((0, 3))

    def collision_probability(self, candidate: Candidate) -> float:
        """eq. 6.15 over the voxels ``candidate.swept`` falls in
        (:meth:`mantra.vision.occupancy.OccupancyMap.collision_estimate`: occupied voxels
        count with their probability, unknown ones with 0.5, cleared ones with 0, or with
        their map probability if ``free_voxels`` is ``map_probability``); the estimate is
        kept in ``candidate.collision``."""
        t0 = time.perf_counter()
        if candidate.motion is not None:
            return self._arm_collision_probability(candidate, t0)
        if candidate.reach is not None:  # Lambda_c without the contact region as now seen
            candidate.swept = without_contact_region(
                candidate.reach, self._contact_region(candidate), self.cfg.contact_distance)
        S = candidate.swept if candidate.swept is not None else np.zeros((0, 3))
        if len(S) == 0:
            return 0.0
        # the map is the workspace inside the view sphere: a trajectory leaving it is an
        # error; inside it, space no ray has crossed yet is unknown
        r = max(self.cfg.radii)
        lo, hi = self.center - r, self.center + r
        out = np.any((S < lo) | (S > hi), axis=1)
        if out.any():
            raise ValidationError(
                f"cannot judge the grasp trajectory: it leaves the workspace of the map "
                f"({int(out.sum())} of {len(S)} swept points outside "
                f"{np.round(np.stack([lo, hi]), 3).tolist()}, first "
                f"{np.round(S[np.argmax(out)], 3).tolist()})")
        est = self.occupancy.collision_estimate(S, workspace=np.stack([lo, hi]))
        candidate.collision = est
        self._tick("collision", t0)
        if self.cfg.free_voxels == "map_probability":
            return est.probability_as_printed
        return est.probability

    def _arm_collision_probability(self, candidate: Candidate, t0: float) -> float:
        """Eq. 6.15 over the arm + hand swept volume of an arm reach.

        The swept voxels (``candidate.reach``, voxel centres) without the contact region
        as now seen. With ``arm_clip: workspace`` (default) those farther than
        ``workspace_radius`` from the centre or higher than ``workspace_height`` above
        the table are left out and counted in ``candidate.swept_outside``: the object
        stands within that radius (the episode's segmentation of Gamma assumes it) and
        below that height, the table is known and no reach goes below it
        (:func:`mantra.motion.arm_reach.plan_arm_reach`), so there the arm can hit
        nothing, while the views, all aimed at the object, never observe most of that
        space (the arm's shoulder and elbow are outside the view sphere's box, and the
        wrist comes down from the cameras' own height, where no ray passes): counted as
        unknown voxels it holds every arm reach at p = 1 whatever the safety views saw
        (``arm_clip: map``, seed 2019, nbv: mug, box_025_060_120 and cylinder_030_090
        with the WSG 50 and the mug with the DLR/HIT II all ended at p = 1 after 3 cycles
        and 9-15 safety views, 100,000-221,000 swept voxels still unknown; on the mug with
        the WSG 50, 82,000 of its 99,800 were 0.4-0.6 m above the table). ``arm_clip: map`` leaves out only what is outside the map's box; ``none``
        counts those voxels as unknown, each adding ln(1 - 0.5) to kappa (eq. 6.16)."""
        from scipy.spatial import cKDTree

        R = np.asarray(candidate.reach, dtype=float)
        flags = (np.zeros(len(R), bool) if candidate.reach_is_arm is None
                 else np.asarray(candidate.reach_is_arm, bool))
        C = self._contact_region(candidate)
        keep = (np.ones(len(R), bool) if len(C) == 0
                else cKDTree(C).query(R)[0] > self.cfg.contact_distance)
        R, flags = R[keep], flags[keep]
        inside = self._kept(R)
        candidate.swept_outside = int((~inside).sum())
        candidate.swept = R[inside]
        candidate.swept_arm = int(flags[inside].sum())
        if not len(candidate.swept):
            return 0.0
        est = self.occupancy.collision_estimate(candidate.swept, workspace=self._map_box())
        candidate.collision = est
        self._tick("collision", t0)
        extra = (np.log(0.5) * candidate.swept_outside if self.cfg.arm_clip == "none"
                 else 0.0)  # eq. 6.16: each voxel outside the map at the unknown prior
        kappa = (est.kappa_as_printed if self.cfg.free_voxels == "map_probability"
                 else est.kappa) + extra
        return max(0.0, float(-np.expm1(kappa)))

    def score(self, role: str, views: np.ndarray, candidate: Candidate | None,
              taken: list[int]) -> np.ndarray:
        """The utility of ``views`` by the view utility that fills ``role`` (ROLES)."""
        t0 = time.perf_counter()
        if role not in self._utilities:
            self._utilities[role] = view_utility_for(self.cfg, role)
        P, _ = self.cloud()
        region = (np.stack([P.min(axis=0), P.max(axis=0)]) if len(P)
                  else np.stack([self.center - 0.05, self.center + 0.05]))
        ctx = ViewContext(
            occupancy=self.occupancy, intrinsics=self.intrinsics, region=region,
            grasp=candidate.contacts if candidate is not None else None,
            trajectory=(candidate.swept if candidate is not None and candidate.swept is not None
                        and len(candidate.swept) else None),
            views_taken=self.views[taken] if taken else np.zeros((0, 7)))
        util = self._utilities[role]
        if any(getattr(ctx, need) is None for need in util.requires):
            return np.zeros(len(views))  # e.g. safety before a swept volume exists
        out = util.score(self.views[views], ctx)
        self._tick("selection", t0)
        return out


def voxel_centres(points: np.ndarray, voxel: float, flags: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The centres ``(V, 3)`` of the voxels (of the map's grid, size ``voxel``) the
    ``points`` ``(K, 3)`` fall in, each once, and whether any of a voxel's points has
    ``flags`` ``(K,)`` set. Lambda_c is a set of voxels (eq. 6.15): an arm sweep of
    several hundred thousand surface samples is a few tens of thousands of voxels."""
    P = np.asarray(points, dtype=float)
    if not len(P):
        return P.reshape(0, 3), np.zeros(0, bool)
    k = np.floor(P / voxel).astype(np.int64)
    lo = k.min(axis=0)
    k -= lo
    span = k.max(axis=0) + 1
    packed = (k[:, 0] * span[1] + k[:, 1]) * span[2] + k[:, 2]
    u, inv = np.unique(packed, return_inverse=True)
    out = np.zeros(len(u), bool)
    np.logical_or.at(out, inv, np.asarray(flags, bool))
    ijk = np.stack([u // (span[1] * span[2]), (u // span[2]) % span[1], u % span[2]], 1)
    return (ijk + lo + 0.5) * voxel, out


def view_utility_for(cfg: ActiveVisionConfig, role: str) -> Any:
    """The view utility ``cfg.utilities`` names for ``role``, built with
    ``cfg.utility_params`` (and ``ig_stride`` for utilities with a ``stride``).

    Raises
    ------
    ValidationError
        No utility for the role, or one that does not declare it.
    """
    name = cfg.utilities.get(role)
    if name is None:
        raise ValidationError(f"no view utility for the role {role!r}: set utilities."
                              f"{role} (roles: {', '.join(ROLES)})")
    cls = registry.get("view_utility", name)
    if getattr(cls, "role", "") != role:
        raise ValidationError(
            f"view utility {name!r} declares the role {getattr(cls, 'role', '')!r}, not "
            f"{role!r}; utilities.{role} needs a utility of that role (set its class "
            "attribute role)")
    params = {"stride": cfg.ig_stride} if "stride" in cls.Params.model_fields else {}
    params.update(cfg.utility_params.get(name, {}))
    return cls(**params)


def _views(backend: Any, cfg: ActiveVisionConfig, center: np.ndarray
           ) -> tuple[ViewSet, list[tuple[int, str]]]:
    vs = ViewSet.thesis(center, cfg.radii, cfg.n_views, cfg.intrinsics())
    return vs.filter_free(meshes=backend)


def run_episode(object_id: str, config: ActiveVisionConfig | dict[str, Any] | None = None, *,
                seed: int = 0, manifest: str | None = None,
                on_event: Callable[[dict[str, Any]], None] | None = None,
                execute: bool = True) -> Episode:
    """One active-vision grasp of object ``object_id`` (Alg. 13 and its baselines).

    Parameters
    ----------
    object_id : str
        An id of the object manifest.
    config : ActiveVisionConfig or dict
    seed : int
        Drives the sensor noise, the synthesis and the random selection.
    on_event : callable, optional
        Progress callback, one dict per view.
    execute : bool, default True
        Execute the chosen grasp (False: plan only, e.g. to count an nbv run's views).
    """
    cfg = config if isinstance(config, ActiveVisionConfig) else ActiveVisionConfig(
        **(config or {}))
    if cfg.min_views > cfg.max_views:
        raise ValidationError(f"min_views ({cfg.min_views}) must be <= max_views "
                              f"({cfg.max_views})")
    rng = np.random.default_rng(seed)
    runner = GraspRunner(registry.create("hand", cfg.hand, {}), density=cfg.density,
                         synthesis=cfg.synthesis_config(), experts=cfg.expert_specs(),
                         table_height=cfg.table_height, closing=cfg.closing)
    model = runner.learn(cfg.demonstration)
    hand = runner.hand
    spec = get_object(object_id, manifest)
    backend = registry.create("backend", cfg.backend, dict(cfg.backend_params))
    t_all = time.perf_counter()
    try:
        backend.reset()
        oid = backend.load_object(spec)
        center = np.asarray(backend.get_object_pose(oid), dtype=float)[:3]
        views, rejected = _views(backend, cfg, center)
        world = SimulatedWorld(backend, views, cfg, model, hand, rng, on_event, runner)
        planner = Planner(world, cfg.strategy, alpha=cfg.alpha, beta=cfg.beta,
                          min_views=cfg.min_views, max_views=cfg.max_views,
                          max_safety_views=cfg.max_safety_views, max_cycles=cfg.max_cycles,
                          views_per_phase=cfg.views_per_phase,
                          random_first_view=cfg.random_first_view, rng=rng)
        plan = active_grasp(planner)
        timings = dict(world.timings)
        for ph in ("phase1", "phase2"):
            timings[f"wall_{ph}_s"] = sum(v for k, v in world.timings.items()
                                          if k.startswith(f"time_{ph}_"))
        success, reason = False, plan.reason
        execution: dict[str, Any] = {}
        executed: dict[str, Any] = {}
        if plan.chosen is not None and execute:
            g = plan.chosen.grasp
            # executed as the grasp trial does (mantra.eval.grasp_trial): reach the
            # synthesised pre-grasp h^t, joints to the synthesised h^f, squeeze, lift, hold
            took: dict[str, float] = {}
            out, executed = runner.execute(backend, spec, g, lift_height=cfg.lift_height,
                                           hold_s=cfg.hold_s, timings=took,
                                           arm=plan.chosen.motion)
            timings["time_execution_s"] = timings["wall_execution_s"] = took["execution_s"]
            execution = out.to_dict()
            success = bool(out.success)
            reason = out.reason if not out.success else (
                "" if plan.safe else f"succeeded although unsafe: {plan.reason}")
            if out.error:

                raise BackendError(out.reason)
        elif plan.chosen is None:
            reason = plan.reason or "no grasp found"
            if world.n_unreachable:  # the arm condition: say what set the grasps aside
                reason += (f" (the arm reached none of the first {cfg.arm_grasps} grasps of "
                           f"{world.n_unreachable} plan(s))")
        timings["wall_total_s"] = time.perf_counter() - t_all
        P, _ = world.cloud()
        try:
            om = world.object_model() if len(P) >= 50 else None
        except ValidationError:  # too sparse for features: no model to draw
            om = None
        return Episode(object_id, cfg.strategy, plan, success, reason, timings, views.poses,
                       center, P, world.occupancy, execution, executed, rejected,
                       world.n_grasp_plans, world.n_without_contacts, om, world._normals,
                       model, hand, world.n_unreachable)
    finally:
        backend.close()
