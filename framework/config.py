"""Pipeline configuration: pydantic models, YAML loading, two-phase validation.

This module holds the machinery and the shared pieces (component specs, ``settings``);
each capability owns its pipeline model and a plugin registers it
(``registry.add_pipeline``, which calls :func:`register_pipeline`; the built-in ones:
``plugins/pipelines.py``): ``pipeline: grasp`` is
:class:`mantra.grasp.pipeline.GraspPipeline`.

Phase 1 (shape) validates the document against the pipeline model (``extra="forbid"``
everywhere). Phase 2 (resolution) looks up every component name in the registry and
validates its ``params`` against the component's ``Params``. All problems of both phases
are collected into one :class:`~mantra.errors.ConfigError`, one line per problem, each
naming the field (``density.params.n_components``) and what is allowed.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any, ClassVar, Union

import yaml
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, TypeAdapter, model_validator
from pydantic import ValidationError as PydanticValidationError

from mantra.component import format_pydantic_errors
from mantra.errors import ConfigError, ValidationError
from mantra.plugin_manager import load_plugins
from mantra.registry import Registry
from mantra.registry import registry as global_registry


class StrictModel(BaseModel):
    """Base of config models: unknown keys are errors."""

    model_config = ConfigDict(extra="forbid")


class ComponentSpec(StrictModel):
    """A component chosen by name, with its parameters; a bare name (``contact_query``)
    is the component with its default parameters."""

    kind: ClassVar[str] = ""
    name: str
    params: dict[str, Any] = Field(default_factory=dict)

    @model_validator(mode="before")
    @classmethod
    def _from_name(cls, value: Any) -> Any:
        return {"name": value} if isinstance(value, str) else value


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


class PipelineModel(StrictModel):
    """Base of pipeline config models: a ``pipeline:`` tag (a ``Literal`` in the
    subclass), the shared ``settings`` and the registry its components resolve in."""

    settings: Settings = Field(default_factory=lambda: Settings())

    _registry: Registry = PrivateAttr(default=None)  # type: ignore[assignment]

    @property
    def registry(self) -> Registry:
        return self._registry or global_registry


#: pipeline name -> pydantic model of its config (see :func:`register_pipeline`)
_PIPELINES: dict[str, type[PipelineModel]] = {}


def register_pipeline(name: str, model: type[PipelineModel], override: bool = False) -> None:
    """Make ``pipeline: <name>`` configs validate against ``model``.

    Each capability owns its pipeline model (grasp's is
    :class:`mantra.grasp.pipeline.GraspPipeline`); a plugin module registers it from its
    ``mantra_register`` hook with ``registry.add_pipeline(name, model)``, which calls
    this function (the built-in ones: ``plugins/pipelines.py``).

    Parameters
    ----------
    name : str
        The value of the config's ``pipeline:`` key.
    model : subclass of PipelineModel
        With a field ``pipeline: Literal[name]``.
    override : bool, default False
        Replace a model registered under the same name.

    Raises
    ------
    ConfigError
        ``model`` does not fit, or ``name`` is taken and ``override`` is False.
    """
    if not (isinstance(model, type) and issubclass(model, PipelineModel)
            and "pipeline" in model.model_fields):
        raise ConfigError(
            f"pipeline {name!r}: {model!r} must subclass mantra.config.PipelineModel and "
            "have a 'pipeline' field"
        )
    fields = model.model_fields
    if name not in getattr(fields["pipeline"].annotation, "__args__", ()):
        raise ConfigError(
            f"pipeline {name!r}: {model.__name__}.pipeline must be Literal[{name!r}]; got "
            f"{fields['pipeline'].annotation}"
        )
    old = _PIPELINES.get(name)
    if old is not None and old is not model and not override:
        raise ConfigError(
            f"pipeline {name!r} is already registered ({old.__module__}.{old.__name__}); "
            "pass override=True to replace it"
        )
    _PIPELINES[name] = model


def pipelines() -> dict[str, type[PipelineModel]]:
    """Registered pipeline models by name (the plugins are loaded on first use: their
    ``mantra_register`` hooks register them)."""
    from mantra.registry import registry

    registry._ensure_loaded()
    return dict(_PIPELINES)


def _adapter() -> TypeAdapter[Any]:
    models = tuple(pipelines().values())
    if not models:
        raise ConfigError("no pipeline is registered: the plugins did not load (is "
                          "MANTRA_DISABLE_PLUGIN_AUTOLOAD set? `mantra plugins` lists what "
                          "failed); reinstall mantra")
    return TypeAdapter(Annotated[Union[models], Field(discriminator="pipeline")])  # type: ignore[valid-type,arg-type]


def pipeline_schema() -> dict[str, Any]:
    """JSON Schema of every pipeline config."""
    return _adapter().json_schema()


def _read_source(source: Any) -> tuple[dict[str, Any], str | None]:
    if isinstance(source, dict):
        return source, None
    if isinstance(source, Path) or (isinstance(source, str) and "\n" not in source
                                    and source.endswith((".yaml", ".yml", ".json"))):
        path = Path(source)
        if not path.is_file():
            raise ConfigError(f"config file {str(path)!r} does not exist", source=str(path))
        if path.is_dir():
            raise ConfigError(f"{str(path)!r} is a folder; give a pipeline YAML file",
                              source=str(path))
        try:
            text, where = path.read_text(encoding="utf-8"), str(path)
        except UnicodeDecodeError:
            raise ConfigError(f"{str(path)!r} is not a YAML text file (it is not UTF-8 "
                              "text); give a pipeline YAML such as configs/grasp_wsg50_box.yaml",
                              source=str(path)) from None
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
    models = pipelines()
    if kind not in models:
        allowed = ", ".join(repr(p) for p in sorted(models))
        raise ConfigError(f"pipeline: unknown pipeline {kind!r}; allowed: {allowed}",
                          source=where)
    try:
        model = _adapter().validate_python(data)
    except PydanticValidationError as exc:
        problems = [ln.replace(f"{kind}.", "", 1) if ln.startswith(f"{kind}.") else ln
                    for ln in format_pydantic_errors(exc)]
        # shape errors do not stop resolution of the parts that did validate
        problems += _resolve_partial(data, registry)
        raise ConfigError(problems, source=where) from None
    reg = registry
    if reg is None:
        if model.settings.disabled_plugins:
            reg = Registry(autoload=False)
            load_plugins(reg, disabled=model.settings.disabled_plugins, force=True)
        else:
            reg = global_registry
    problems = resolve(model, reg)
    if problems:
        raise ConfigError(problems, source=where)
    if where is not None:
        model = _relative_to(model, Path(where).parent)
    model._registry = reg
    return model


def _relative_to(model: Any, folder: Path) -> Any:
    """Input paths of a config file (the fields its class lists in ``input_paths``) are
    relative to the file's folder; a relative path that names no file there keeps its
    meaning relative to the working directory (a bundled name, or a file made there)."""
    def fix(v: Any) -> Any:
        if isinstance(v, str) and v and not Path(v).is_absolute() and (folder / v).exists():
            return str(folder / v)
        return v

    upd = {}
    for name in getattr(type(model), "input_paths", ()):
        val = getattr(model, name, None)
        upd[name] = [fix(v) for v in val] if isinstance(val, list) else fix(val)
    return model.model_copy(update=upd) if upd else model


def _resolve_partial(data: dict[str, Any], registry: Registry | None) -> list[str]:
    """Resolve the component specs that are shaped correctly, for a complete report."""
    reg = registry or global_registry
    cls = pipelines()[data["pipeline"]]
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


def check_backend_params(backend: str, params: Any, where: str) -> None:
    """``params`` (a campaign's ``backend_params``) must be a mapping the backend plugin
    ``backend``'s ``Params`` accepts; else :class:`ValidationError` naming ``where``."""
    if params is None:
        return
    if not isinstance(params, dict):
        raise ValidationError(f"{where}: backend_params must be a mapping of {backend!r}'s "
                              f"parameters; got {params!r}")
    try:
        global_registry.get("backend", backend).Params(**params)
    except PydanticValidationError as exc:
        raise ValidationError(f"{where}: backend_params of backend {backend!r}: "
                              + "; ".join(format_pydantic_errors(exc))) from None
