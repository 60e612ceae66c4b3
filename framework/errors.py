"""One exception hierarchy for mantra.

Every error a user can cause derives from :class:`MantraError`. Messages follow one
template: what failed, where, what came in, what is allowed, how to fix it. The CLI
prints ``str(error)`` as one line per problem and exits with status 2.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence


class MantraError(Exception):
    """Base class of every error raised by mantra on bad input or bad state."""


class ConfigError(MantraError, ValueError):
    """A configuration (YAML pipeline, component parameters) is invalid.

    Parameters
    ----------
    problems : sequence of str
        One human-readable line per problem, each naming the field at fault.
    """

    def __init__(self, problems: Sequence[str] | str, *, source: str | None = None):
        if isinstance(problems, str):
            problems = [problems]
        self.problems = list(problems)
        self.source = source
        head = f"invalid configuration{f' in {source}' if source else ''}"
        if len(self.problems) == 1:
            msg = f"{head}: {self.problems[0]}"
        else:
            msg = head + f" ({len(self.problems)} problems):\n" + "\n".join(
                f"  - {p}" for p in self.problems
            )
        super().__init__(msg)


class UnknownComponentError(MantraError, KeyError):
    """No component of the given kind and name is registered."""

    def __init__(self, kind: str, name: str, available: Iterable[str]):
        self.kind, self.name, self.available = kind, name, sorted(available)
        opts = ", ".join(repr(a) for a in self.available) or "none registered"
        super().__init__(
            f"unknown {kind} {name!r}; available {kind} components: {opts}. "
            f"Check the spelling, or install the plugin that provides it "
            f"('mantra plugins' lists what is loaded)."
        )

    def __str__(self) -> str:  # KeyError would add quotes around the message
        return str(self.args[0])


class PluginError(MantraError):
    """A plugin failed to load or registered something invalid."""


class NotFittedError(MantraError, AttributeError):
    """A model was used before ``fit`` was called."""


class ValidationError(MantraError, ValueError):
    """An array or file given to mantra has the wrong shape, values or contents."""


class BackendError(MantraError, RuntimeError):
    """A simulation or compute backend failed (missing asset, exploding simulation...)."""


class ModelFileError(MantraError, ValueError):
    """A saved model file is missing, corrupt or of an unsupported schema version."""


class CloudFileError(ValidationError, ModelFileError):
    """A point-cloud file is missing, unreadable, or holds no usable ``points``.

    Both a :class:`ValidationError` (a file given to mantra with the wrong contents) and a
    :class:`ModelFileError` (a saved file a model or demonstration refers to is missing
    or corrupt), so every reader of clouds raises the same class for the same fault.
    """


class PredictionError(MantraError, RuntimeError):
    """A fitted model produced an invalid prediction (NaN, infinite, non-positive variance)."""


class KinematicsError(MantraError, ValueError):
    """A hand/arm model or a joint vector is invalid (malformed URDF, wrong length, NaN)."""


class MantraWarning(UserWarning):
    """Base class of mantra's warnings."""


class ConvergenceWarning(MantraWarning):
    """An iterative fit stopped before converging."""


class CodeChangedWarning(MantraWarning):
    """The source tree changed while a campaign ran (its store records the code at launch)."""


class SensorError(MantraError, RuntimeError):
    """A sensor or its stream failed: disconnected, timed out, or sent unreadable data."""


class SensorWarning(MantraWarning):
    """A sensor reading is suspect (out of range, stuck, dropped samples)."""
