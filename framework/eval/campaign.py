"""Campaigns: methods x conditions x objects x trials, declared in YAML.

A campaign enumerates trial keys in a fixed order, skips those already in the result
store, and runs the rest through an executor (``executor`` kind: ``local`` process pool or
``ray``). Each trial's seed depends only on the campaign seed, the condition, the object
and the trial index, so every method sees the same random draws (sensor noise...) for
the same (condition, object, trial): a paired design, as the paired t-test assumes, and
the same results whatever the executor or the order trials finish in.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import os
import resource
import time
import traceback
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from pydantic import Field, field_validator, model_validator
from pydantic import ValidationError as PydanticValidationError
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from mantra.component import format_pydantic_errors
from mantra.config import ComponentSpec, StrictModel
from mantra.errors import CodeChangedWarning, ConfigError, MantraError
from mantra.eval.store import (
    CodeProvenance,
    ResultStore,
    code_provenance,
    current_code_provenance,
)
from mantra.objects import load_manifest, object_set_ref
from mantra.registry import registry

#: trial functions shipped with mantra, by short name
TRIALS: dict[str, str] = {
    "grasp": "mantra.eval.grasp_trial:grasp_trial",
    "push": "mantra.eval.push_campaign:push_trial",
    "push_experiment": "mantra.eval.push_experiments:push_experiment_trial",
    "online_grasp": "mantra.eval.online_trial:online_grasp_trial",
    "active_grasp": "mantra.eval.active_grasp_trial:active_grasp_trial",
}


class MethodSpec(StrictModel):
    name: str
    params: dict[str, Any] = Field(default_factory=dict)


class ConditionSpec(StrictModel):
    name: str
    params: dict[str, Any] = Field(default_factory=dict)


class ExecutorSpec(ComponentSpec):
    kind = "executor"  # type: ignore[assignment]


class ObjectSet(StrictModel):
    """Objects from an object set (``mantra.objects``): ``manifest`` is ``default`` (the
    built-in set of the thesis protocol), a registered set's name (``mantra objects
    sets``) or a manifest YAML file (e.g. from ``mantra objects import``)."""

    manifest: str = "default"
    limit: int | None = Field(None, ge=1)
    ids: list[str] | None = None


class CampaignSpec(StrictModel):
    """A campaign file. See ``configs/campaign_*.yaml``."""

    campaign: str
    trial: str = Field(description="short name of a built-in trial or 'module:function'")
    methods: list[MethodSpec] = Field(min_length=1)
    conditions: list[ConditionSpec] = Field(
        default_factory=lambda: [ConditionSpec(name="default")], min_length=1)
    objects: list[str] | ObjectSet = Field(default_factory=ObjectSet)
    trials: int = Field(1, ge=1, le=10_000, description="trials per object x method x "
                        "condition (a trial is a simulated episode of seconds to minutes)")
    seed: int = Field(0, ge=0, le=2**32 - 1)
    executor: ExecutorSpec = Field(
        default_factory=lambda: ExecutorSpec(name="local", params={}))
    settings: dict[str, Any] = Field(default_factory=dict)

    @field_validator("methods", "conditions")
    @classmethod
    def _unique(cls, v: list[Any]) -> list[Any]:
        names = [x.name for x in v]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"names must be unique; repeated: {', '.join(dup)}")
        return v

    @model_validator(mode="after")
    def _trial_ref(self) -> CampaignSpec:
        if self.trial not in TRIALS and ":" not in self.trial:
            raise ValueError(
                f"trial {self.trial!r} is neither a built-in trial "
                f"({', '.join(sorted(TRIALS))}) nor a 'module:function' reference"
            )
        return self

    def fingerprint(self) -> str:
        """Hash of everything that changes results (the executor does not)."""
        d = self.model_dump(mode="json", exclude={"executor"})
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


@dataclass(frozen=True)
class TrialKey:
    method: str
    condition: str
    object: str
    trial: int

    @property
    def id(self) -> str:
        return f"{self.method}/{self.condition}/{self.object}/{self.trial}"


@dataclass
class TrialTask:
    """What a trial function receives."""

    key: TrialKey
    seed: int
    method: dict[str, Any]
    condition: dict[str, Any]
    settings: dict[str, Any]
    campaign: str
    #: the object manifest the object id refers to (None: the built-in one)
    manifest: str | None = None


@dataclass
class TrialResult:
    key: TrialKey
    seed: int
    status: str
    success: bool
    metrics: dict[str, Any] = field(default_factory=dict)
    error: str | None = None


def load_campaign(source: Any) -> CampaignSpec:
    """Load a campaign from a YAML path or a dict; one ConfigError lists all problems."""
    where = None
    if isinstance(source, (str, Path)):
        p = Path(source)
        if not p.is_file():
            raise ConfigError(f"campaign file {str(p)!r} does not exist", source=str(p))
        where = str(p)
        try:
            data = yaml.safe_load(p.read_text(encoding="utf-8"))
        except yaml.YAMLError as exc:
            raise ConfigError(f"not valid YAML: {exc}", source=where) from None
        except UnicodeDecodeError:
            raise ConfigError("not a YAML text file (not UTF-8 text); give a campaign YAML "
                              "such as configs/campaign_quick.yaml", source=where) from None
    else:
        data = source
    try:
        spec = CampaignSpec.model_validate(data)
    except PydanticValidationError as exc:
        raise ConfigError(format_pydantic_errors(exc), source=where) from None

    names = registry.names("executor")
    if spec.executor.name not in names:
        raise ConfigError(
            f"executor.name: unknown executor {spec.executor.name!r}; allowed: "
            + ", ".join(repr(n) for n in names), source=where)
    return spec


def resolve_trial_fn(ref: str) -> Callable[[TrialTask], dict[str, Any]]:
    target = TRIALS.get(ref, ref)
    mod, _, fn = target.partition(":")
    try:
        return getattr(importlib.import_module(mod), fn)
    except (ImportError, AttributeError) as exc:
        raise ConfigError(f"trial: cannot import {target!r}: {exc}") from None


def resolve_objects(spec: CampaignSpec) -> list[str]:
    """The object ids of a campaign, checked against the manifest up front: a campaign
    naming an object the manifest lacks is rejected before any trial runs (for the
    built-in ``grasp`` trial; a custom trial function's objects are its own)."""
    if isinstance(spec.objects, list):
        if not spec.objects:
            raise ConfigError("objects: the list is empty")
        dup = sorted({o for o in spec.objects if spec.objects.count(o) > 1})
        if dup:
            raise ConfigError(f"objects: repeated object ids {dup}; list each object once "
                              "(use trials: N for repeats)")
        if spec.trial in TRIALS:
            known = {o.id for o in load_manifest(None)}
            unknown = [o for o in spec.objects if o not in known]
            if unknown:
                raise ConfigError(
                    f"objects: {unknown} are not in the built-in object manifest "
                    f"({len(known)} objects, e.g. {', '.join(sorted(known)[:3])}); fix the "
                    "ids, or use objects: {manifest: FILE, ids: [...]} for your own "
                    "manifest")
        return list(spec.objects)

    manifest = None if spec.objects.manifest == "default" else spec.objects.manifest
    objs = [o.id for o in load_manifest(manifest)]
    if spec.objects.ids is not None:
        unknown = sorted(set(spec.objects.ids) - set(objs))
        if unknown:
            raise ConfigError(f"objects.ids: unknown object ids {unknown} (not in manifest "
                              f"{spec.objects.manifest!r}, {len(objs)} objects)")
        objs = [o for o in objs if o in set(spec.objects.ids)]
    if spec.objects.limit is not None:
        objs = objs[: spec.objects.limit]
    return objs


def validate_tasks(spec: CampaignSpec, tasks: list[TrialTask]) -> None:
    """Check each (method, condition) of a campaign with its trial function's
    ``validate(task)`` (when it has one, e.g. the built-in grasp trial) before anything
    runs: a bad setting is one :class:`ConfigError`, not a store full of failed trials."""
    fn = resolve_trial_fn(spec.trial)
    check = getattr(fn, "validate", None)
    if check is None:
        return
    seen: set[tuple[str, str]] = set()
    for t in tasks:
        mc = (t.key.method, t.key.condition)
        if mc in seen:
            continue
        seen.add(mc)
        try:
            check(t)
        except MantraError as exc:
            raise ConfigError(f"method {mc[0]!r}, condition {mc[1]!r}: {exc}") from None


def trial_seed(campaign_seed: int, key: TrialKey) -> int:
    """Seed shared by all methods for one (condition, object, trial): paired draws."""
    h = hashlib.sha256(f"{campaign_seed}|{key.condition}|{key.object}|{key.trial}".encode())
    return int.from_bytes(h.digest()[:4], "little")


def enumerate_tasks(spec: CampaignSpec) -> list[TrialTask]:
    objects = resolve_objects(spec)
    manifest = None
    if isinstance(spec.objects, ObjectSet):
        manifest = object_set_ref(spec.objects.manifest)
    tasks = []
    # trial-major: every object, condition and method of trial t before any of trial t + 1,
    # so that a campaign stopped part-way (or cut by --max-trials) holds whole trials of the
    # whole object set, not all trials of the first objects in the list
    for t in range(spec.trials):
        for c in spec.conditions:
            for o in objects:
                for m in spec.methods:
                    key = TrialKey(m.name, c.name, o, t)
                    tasks.append(TrialTask(key, trial_seed(spec.seed, key), dict(m.params),
                                           dict(c.params), dict(spec.settings),
                                           spec.campaign, manifest))
    return tasks


def execute_trial(payload: tuple[str, TrialTask]) -> TrialResult:
    """Run one trial in a worker; never raises (a crash becomes a failed trial)."""
    ref, task = payload
    t0 = time.perf_counter()
    try:
        fn = resolve_trial_fn(ref)
        out = fn(task)
        success = bool(out.get("success", False))
        metrics = dict(out.get("metrics", {}))
        status, error = "ok", None
    except MantraError as exc:
        success, metrics, status = False, {}, "failed"
        error = f"{type(exc).__name__}: {exc}"
    except Exception as exc:  # a bug or an engine crash: record and go on
        success, metrics, status = False, {}, "failed"
        tb = traceback.format_exc(limit=3)
        error = f"{type(exc).__name__}: {exc}\n{tb}"
    metrics["trial_wall_s"] = time.perf_counter() - t0
    # ru_maxrss is in KiB on Linux: peak resident memory of this worker so far
    metrics["worker_peak_rss_bytes"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    metrics["worker_pid"] = os.getpid()
    return TrialResult(task.key, task.seed, status, success, metrics, error)


@dataclass
class CampaignSummary:
    total: int
    done_before: int
    ran: int
    failed: int
    successes: int
    wall_s: float
    store: str


def check_code(store: ResultStore, allow_code_change: bool = False) -> None:
    """Refuse to add results of the running code to a store written by other code
    (or by code of unknown provenance) unless ``allow_code_change``."""
    here = code_provenance()
    other = {cid: n for cid, n in store.code_ids().items() if cid != here.id}
    if not other or allow_code_change:
        return
    cid, n = max(other.items(), key=lambda kv: kv[1])
    theirs = "unknown code (a store written before provenance was recorded)" \
        if cid is None else f"code {cid}"
    raise MantraError(
        f"store {store.path} holds {n} trials of {theirs}; this is code {here.id}; "
        "mixing them would mix results of different code: use a new --store, or pass "
        "--allow-code-change to resume anyway")


def run_campaign(spec: CampaignSpec, store_path: str | Path, *, resume: bool = False,
                 progress: bool = True, max_trials: int | None = None,
                 allow_code_change: bool = False, retry_errors: bool = False
                 ) -> CampaignSummary:
    """Run (or resume) a campaign, writing each result to the store as it ends.

    Parameters
    ----------
    spec : CampaignSpec
    store_path : path of the SQLite result store
    resume : continue a store that already holds results of this campaign
    progress : show a rich progress bar
    max_trials : stop after this many new trials (for profiling and tests)
    allow_code_change : resume a store written by other code (see :func:`check_code`)
    retry_errors : (resume) run again the trials that ended in an error (status
        ``failed``: the trial could not run), not those whose grasp failed
    """
    t0 = time.perf_counter()
    if retry_errors and not resume:
        raise MantraError("--retry-errors only applies to 'mantra campaign resume'")
    # the code at launch, which every trial is recorded with: taken now, before any trial
    # runs (taken at the first result, a commit or edit made meanwhile was recorded instead)
    launch_code = code_provenance()
    tasks = enumerate_tasks(spec)  # rejects unknown objects before the store is touched
    validate_tasks(spec, tasks)  # and bad methods, conditions and settings
    store = ResultStore(store_path)
    try:
        fp = store.get_meta("fingerprint")
        if fp is not None and fp != spec.fingerprint():
            raise MantraError(
                f"store {store_path} holds results of a different campaign spec "
                f"({store.get_meta('campaign')!r}); use a new --store path"
            )
        if store.count() and not resume:
            raise MantraError(
                f"store {store_path} already has {store.count()} results; continue it with "
                f"'mantra campaign resume' or choose a new --store path"
            )
        if resume:
            check_code(store, allow_code_change)
        store.set_meta("fingerprint", spec.fingerprint())
        store.set_meta("campaign", spec.campaign)
        store.set_meta("spec", spec.model_dump(mode="json"))
        if retry_errors:
            store.delete_errors()
        done = store.done_keys()
        todo = [t for t in tasks if t.key.id not in done]
        n_done_before = len(tasks) - len(todo)  # before --max-trials cuts the list
        if max_trials is not None:
            todo = todo[:max_trials]
        executor = registry.create("executor", spec.executor.name, spec.executor.params)
        n_fail = n_ok = n_succ = 0
        bar = _Progress(len(tasks), n_done_before, progress)
        try:
            payloads = [(spec.trial, t) for t in todo]
            for _payload, res in executor.imap_unordered(execute_trial, payloads):
                store.add(res.key, res.seed, res.status, res.success, res.metrics, res.error)
                n_fail += res.status == "failed"
                n_ok += 1
                n_succ += res.success
                bar.advance(res.success)
        finally:
            executor.close()
            bar.close()
            _warn_if_code_changed(launch_code)
        return CampaignSummary(len(tasks), n_done_before, n_ok, n_fail, n_succ,
                               time.perf_counter() - t0, str(store_path))
    finally:
        store.close()


def _warn_if_code_changed(launch: CodeProvenance) -> None:
    """Warn when the source tree changed while the campaign ran: workers started after
    the change (the local executor recycles them) may have imported the new code, while
    the store records the code at launch."""
    now = current_code_provenance()
    if now.id != launch.id:
        warnings.warn(
            f"the mantra source tree changed while the campaign ran (launch: {launch.id}, "
            f"now: {now.id}); the store records the code at launch, but workers started "
            "after the change may have run the new code: do not edit or commit the source "
            "tree during a campaign, or re-run its trials", CodeChangedWarning, stacklevel=3)


class _Progress:
    """A rich progress bar: trials done, success so far, time left."""

    def __init__(self, total: int, done: int, enabled: bool):
        self.enabled = enabled
        self.succ = 0
        self.ran = 0
        if not enabled:
            return

        self.p = Progress(TextColumn("[bold]trials"), BarColumn(), MofNCompleteColumn(),
                          TextColumn("success {task.fields[rate]}"), TimeElapsedColumn(),
                          TextColumn("left"), TimeRemainingColumn())
        self.p.start()
        self.task = self.p.add_task("trials", total=total, completed=done, rate="-")

    def advance(self, success: bool) -> None:
        self.ran += 1
        self.succ += bool(success)
        if self.enabled:
            self.p.update(self.task, advance=1, rate=f"{100.0 * self.succ / self.ran:.0f}%")

    def close(self) -> None:
        if self.enabled:
            self.p.stop()
