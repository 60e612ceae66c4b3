"""Pipeline configuration: pydantic models, YAML loading, two-phase validation.

Phase 1 (shape) validates the document against the pipeline model (``extra="forbid"``
everywhere). Phase 2 (resolution) looks up every component name in the registry and
validates its ``params`` against the component's ``Params``. All problems of both phases
are collected into one :class:`~mantra.errors.ConfigError`, one line per problem, each
naming the field (``density.params.n_components``) and what is allowed.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal, Union

import yaml
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, TypeAdapter
from pydantic import ValidationError as PydanticValidationError

from mantra.component import format_pydantic_errors
from mantra.errors import ConfigError
from mantra.registry import Registry
from mantra.registry import registry as global_registry


class StrictModel(BaseModel):
    """Base of config models: unknown keys are errors."""

    model_config = ConfigDict(extra="forbid")


class ComponentSpec(StrictModel):
    """A component chosen by name, with its parameters."""

    kind: ClassVar[str] = ""
    name: str
    params: dict[str, Any] = Field(default_factory=dict)


class HandSpec(ComponentSpec):
    kind: ClassVar[str] = "hand"


class DensitySpec(ComponentSpec):
    kind: ClassVar[str] = "density"


class ExpertSpec(ComponentSpec):
    kind: ClassVar[str] = "expert"


class SensorSpec(ComponentSpec):
    kind: ClassVar[str] = "sensor"


class BackendSpec(ComponentSpec):
    kind: ClassVar[str] = "backend"


class ForwardModelSpec(ComponentSpec):
    kind: ClassVar[str] = "forward_model"


class ViewUtilitySpec(ComponentSpec):
    kind: ClassVar[str] = "view_utility"


class Settings(StrictModel):
    """Settings shared by every pipeline."""

    seed: int = 0
    disabled_plugins: list[str] = Field(default_factory=list)
    output_dir: str = "runs"


class SynthesisSettings(StrictModel):
    """Offline grasp synthesis (Alg. 7) with the defaults of thesis section 5.6."""

    n_candidates: int = Field(200, ge=1, description="grasps generated before selection")
    selection_steps: int = Field(1, ge=0)
    keep_fraction: float = Field(0.05, gt=0, le=1, description="top p of each selection step")
    n_optimised: int = Field(10, ge=1, description="best candidates refined by annealing")
    annealing_iterations: int = Field(100, ge=0)
    initial_temperature: float = Field(1.0, gt=0)
    final_temperature: float = Field(0.0, ge=0, description="linear decay target")
    query_samples: int = Field(1000, ge=10, description="samples per query density Q_i")


class GraspPipeline(StrictModel):
    """Learn from a demonstration, synthesise grasps on a new object (chapter 5)."""

    pipeline: Literal["grasp"]
    settings: Settings = Field(default_factory=lambda: Settings())
    hand: HandSpec
    density: DensitySpec = Field(default_factory=lambda: DensitySpec(name="gmm"))
    query_density: DensitySpec | None = Field(
        None, description="density of the query densities Q_i; default: same as density"
    )
    experts: list[ExpertSpec] = Field(default_factory=list)
    synthesis: SynthesisSettings = Field(default_factory=lambda: SynthesisSettings())
    demonstrations: list[str] = Field(default_factory=list)

    _registry: Registry = PrivateAttr(default=None)  # type: ignore[assignment]

    @property
    def registry(self) -> Registry:
        return self._registry or global_registry


Pipeline = Annotated[Union[GraspPipeline], Field(discriminator="pipeline")]
_ADAPTER: TypeAdapter[Any] = TypeAdapter(Pipeline)
PIPELINES = ("grasp",)


def pipeline_schema() -> dict[str, Any]:
    """JSON Schema of every pipeline config."""
    return _ADAPTER.json_schema()


def _read_source(source: Any) -> tuple[dict[str, Any], str | None]:
    if isinstance(source, dict):
        return source, None
    if isinstance(source, Path) or (isinstance(source, str) and "\n" not in source
                                    and source.endswith((".yaml", ".yml", ".json"))):
        path = Path(source)
        if not path.is_file():
            raise ConfigError(f"config file {str(path)!r} does not exist", source=str(path))
        text, where = path.read_text(), str(path)
    elif isinstance(source, str):
        text, where = source, None
    else:
        raise ConfigError(f"expected a path, YAML text or a dict; got {type(source).__name__}")
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(f"not valid YAML{at}: {getattr(exc, 'problem', exc)}",
                          source=where) from None
    if not isinstance(data, dict):
        raise ConfigError("the top level must be a mapping with a 'pipeline:' key",
                          source=where)
    return data, where


def _specs(model: BaseModel, prefix: str = "") -> list[tuple[str, ComponentSpec]]:
    """Every ComponentSpec inside ``model``, with its dotted location."""
    out: list[tuple[str, ComponentSpec]] = []
    for fname in type(model).model_fields:
        val = getattr(model, fname)
        loc = f"{prefix}{fname}"
        items = list(enumerate(val)) if isinstance(val, list) else [(None, val)]
        for i, v in items:
            where = loc if i is None else f"{loc}.{i}"
            if isinstance(v, ComponentSpec):
                out.append((where, v))
            elif isinstance(v, BaseModel):
                out.extend(_specs(v, where + "."))
    return out


def resolve(model: BaseModel, reg: Registry) -> list[str]:
    """Phase 2: check every component name and its params; return the problems."""
    problems = []
    for where, spec in _specs(model):
        names = reg.names(spec.kind)
        if spec.name not in names:
            opts = ", ".join(repr(n) for n in names) or "none registered"
            problems.append(f"{where}.name: unknown {spec.kind} {spec.name!r}; allowed: {opts}")
            continue
        cls = reg.get(spec.kind, spec.name)
        try:
            cls.Params(**spec.params)
        except PydanticValidationError as exc:
            allowed = ", ".join(sorted(cls.Params.model_fields)) or "none"
            for line in format_pydantic_errors(exc, prefix=f"{where}.params"):
                if line.endswith("unknown parameter"):
                    line += f" of {spec.kind} {spec.name!r}; allowed: {allowed}"
                problems.append(line)
    return problems


def load_pipeline(source: Any, registry: Registry | None = None) -> Any:
    """Load, shape-check and resolve a pipeline config.

    Parameters
    ----------
    source : str, Path or dict
        A ``.yaml``/``.yml``/``.json`` path, YAML text, or an already-parsed mapping.
    registry : Registry, optional
        Where component names are resolved (default: the global registry, or a fresh one
        without ``settings.disabled_plugins``).

    Raises
    ------
    ConfigError
        Naming every bad field of both validation phases at once.
    """
    data, where = _read_source(source)
    kind = data.get("pipeline")
    if kind not in PIPELINES:
        allowed = ", ".join(repr(p) for p in PIPELINES)
        raise ConfigError(f"pipeline: unknown pipeline {kind!r}; allowed: {allowed}",
                          source=where)
    try:
        model = _ADAPTER.validate_python(data)
    except PydanticValidationError as exc:
        problems = [ln.replace(f"{kind}.", "", 1) if ln.startswith(f"{kind}.") else ln
                    for ln in format_pydantic_errors(exc)]
        # shape errors do not stop resolution of the parts that did validate
        problems += _resolve_partial(data, registry)
        raise ConfigError(problems, source=where) from None
    reg = registry
    if reg is None:
        if model.settings.disabled_plugins:
            from mantra.plugin_manager import load_plugins

            reg = Registry(autoload=False)
            load_plugins(reg, disabled=model.settings.disabled_plugins, force=True)
        else:
            reg = global_registry
    problems = resolve(model, reg)
    if problems:
        raise ConfigError(problems, source=where)
    model._registry = reg
    return model


def _resolve_partial(data: dict[str, Any], registry: Registry | None) -> list[str]:
    """Resolve the component specs that are shaped correctly, for a complete report."""
    reg = registry or global_registry
    cls = {"grasp": GraspPipeline}[data["pipeline"]]
    problems = []
    for fname, field in cls.model_fields.items():
        ann = field.annotation
        val = data.get(fname)
        if val is None:
            continue
        spec_types = [t for t in getattr(ann, "__args__", (ann,)) if isinstance(t, type)
                      and issubclass(t, ComponentSpec)]
        if not spec_types:  # list[ExpertSpec]
            spec_types = [t for t in getattr(ann, "__args__", ()) if isinstance(t, type)
                          and issubclass(t, ComponentSpec)]
        if not spec_types:
            continue
        st = spec_types[0]
        vals = val if isinstance(val, list) else [val]
        for i, v in enumerate(vals):
            try:
                spec = st.model_validate(v)
            except PydanticValidationError:
                continue
            holder = _Holder(spec=spec)
            prefix = fname if not isinstance(val, list) else f"{fname}.{i}"
            problems += [p.replace("spec", prefix, 1) for p in resolve(holder, reg)]
    return problems


class _Holder(StrictModel):
    spec: ComponentSpec


def dump_schema() -> str:
    return json.dumps(pipeline_schema(), indent=2)
