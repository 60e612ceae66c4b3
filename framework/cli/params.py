"""What every command does with the paths and values a user gives it (issue 20).

Each option of a command names one of the parsers here (``typer.Option(..., parser=...)``),
so that every value is checked while the command line is parsed, before any work starts,
and a bad one ends in one usage error that names the option, the value and the fix
(exit status 2, no traceback).

**The rule for outputs.** An output file or folder may be new or existing; its missing
parent folders are created (as ``mkdir -p`` would). Before any work the nearest existing
ancestor must be a folder this process can write in (a file there, a read-only folder or
file system is refused), an output file must not be an existing folder and an output folder
must not be an existing file, and a file's extension must be one the command writes. If the
command then fails (a bad input found later, an error, Ctrl-C), :func:`rollback` removes
what it created: new files and folders, with the parents it made, and new entries of an
existing output folder. Existing files are never removed. Campaign stores are the one
exception to the rollback: an interrupted campaign resumes from its store.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import typer

#: the largest seed numpy's generators take (SeedSequence entropy is non-negative, and
#: the legacy RandomState, which pybullet-side code still uses, takes 32 bits)
SEED_MAX = 2**32 - 1

_created: list[Path] = []                  # outputs (and their parents) that were new
_snapshots: dict[Path, set[str]] = {}     # existing output folders: entries when checked


def reset() -> None:
    """Forget the outputs of a previous command (the CLI calls it before each one)."""
    _created.clear()
    _snapshots.clear()


def rollback() -> list[Path]:
    """Remove what the failed command created among its declared outputs; return it."""
    removed = []
    for d, before in list(_snapshots.items()):
        if d.is_dir():
            for entry in d.iterdir():
                if entry.name not in before:
                    _remove(entry)
                    removed.append(entry)
    for p in reversed(_created):  # deepest first
        if p.exists() or p.is_symlink():
            _remove(p)
            removed.append(p)
    reset()
    return removed


def _remove(p: Path) -> None:
    try:
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        else:
            p.unlink()
    except OSError:
        pass


def _fail(value: str, problem: str, fix: str) -> typer.BadParameter:
    return typer.BadParameter(f"{value!r} {problem}; {fix}")


def _nearest_existing(p: Path) -> Path:
    q = p
    while not q.exists() and q != q.parent:
        q = q.parent
    return q


def _check_writable_folder(value: str, folder: Path) -> None:
    if not folder.is_dir():
        raise _fail(value, f"cannot be written: {str(folder)!r} is a file, not a folder",
                    "choose a path whose parents are folders")
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".mantra-write-check-")
    except OSError as exc:
        raise _fail(value, f"cannot be written: the folder {str(folder)!r} is not writable "
                    f"({exc.strerror or exc})", "choose a folder you can write to") from None
    os.close(fd)
    os.unlink(probe)


def _missing_parents(p: Path) -> list[Path]:
    out = []
    q = p.parent
    while not q.exists() and q != q.parent:
        out.append(q)
        q = q.parent
    return list(reversed(out))


def check_output_file(value: str, suffixes: Sequence[str] = (), *, track: bool = True) -> str:
    """Check an output file path (see the module's rule); return it unchanged."""
    if not value:
        raise _fail(value, "is empty", "give a file path")
    p = Path(value).expanduser()
    if suffixes and p.suffix.lower() not in suffixes:
        raise _fail(value, f"has the extension {p.suffix or '(none)'!r}, which this command "
                    "does not write", f"use one of {', '.join(suffixes)}")
    if p.is_dir():
        raise _fail(value, "is an existing folder, and a file is expected here",
                    "give a file path (for example " + str(p / ("out" + (suffixes[0] if
                                                                        suffixes else ""))) + ")")
    _check_writable_folder(value, _nearest_existing(p.parent))
    if p.exists():
        try:
            with open(p, "ab"):
                pass
        except OSError as exc:
            raise _fail(value, f"exists and cannot be overwritten ({exc.strerror or exc})",
                        "choose another path or make it writable") from None
    else:
        _make_parents(value, p)
        if track:
            _created.append(p)
    return value


def _make_parents(value: str, p: Path) -> None:
    """Create the missing parent folders of ``p`` now (removed again by :func:`rollback`)."""
    for q in _missing_parents(p):
        try:
            q.mkdir()
        except OSError as exc:
            raise _fail(value, f"cannot be written: the folder {str(q)!r} cannot be created "
                        f"({exc.strerror or exc})", "choose a folder you can write to") from None
        _created.append(q)


def check_output_folder(value: str, *, track: bool = True) -> str:
    """Check an output folder path (see the module's rule); return it unchanged."""
    if not value:
        raise _fail(value, "is empty", "give a folder path")
    p = Path(value).expanduser()
    if p.exists() and not p.is_dir():
        raise _fail(value, "is an existing file, and a folder is expected here",
                    "give a folder path (it is created if missing)")
    _check_writable_folder(value, _nearest_existing(p))
    if p.is_dir():
        if track:
            _snapshots.setdefault(p, {e.name for e in p.iterdir()})
    else:
        _make_parents(value, p / "x")
        if not track:  # the folder stays, only its new parents went into the rollback
            _created.remove(p)
    return value


def out_file(*suffixes: str) -> Callable[[str], str]:
    """Parser of an output-file option whose extension must be one of ``suffixes``."""
    sfx = tuple(s.lower() for s in suffixes)
    return lambda v: check_output_file(v, sfx)


def out_folder() -> Callable[[str], str]:
    """Parser of an output-folder option."""
    return lambda v: check_output_folder(v)


def out_store() -> Callable[[str], str]:
    """Parser of a campaign store to write: checked like an output file (.sqlite/.db), never
    rolled back (an interrupted campaign resumes from it)."""
    return lambda v: check_output_file(v, (".sqlite", ".db", ".sqlite3"), track=False)


def check_input_file(value: str, what: str = "file", suffixes: Sequence[str] = ()) -> str:
    """An input file: it exists, is a file (not a folder) and can be read."""
    p = Path(value).expanduser()
    if not p.exists():
        raise _fail(value, "does not exist", f"give an existing {what}")
    if p.is_dir():
        raise _fail(value, "is a folder", f"give a {what}, not a folder")
    if suffixes and p.suffix.lower() not in suffixes:
        raise _fail(value, f"has the extension {p.suffix or '(none)'!r}",
                    f"give a {what} ({', '.join(suffixes)})")
    try:
        with open(p, "rb") as fh:
            fh.read(1)
    except OSError as exc:
        raise _fail(value, f"cannot be read ({exc.strerror or exc})",
                    "check its permissions") from None
    return value


def in_file(what: str = "file", *suffixes: str) -> Callable[[str], str]:
    """Parser of an input-file option."""
    sfx = tuple(s.lower() for s in suffixes)
    return lambda v: check_input_file(v, what, sfx)


def in_folder(what: str = "folder") -> Callable[[str], str]:
    """Parser of an input folder: it exists, is a folder (not a file) and can be listed."""
    def parse(v: str) -> str:
        p = Path(v).expanduser()
        if not p.exists():
            raise _fail(v, "does not exist", f"give an existing {what}")
        if not p.is_dir():
            raise _fail(v, "is a file, not a folder", f"give the {what} it is in")
        try:
            next(iter(p.iterdir()), None)
        except OSError as exc:
            raise _fail(v, f"cannot be read ({exc.strerror or exc})",
                        "check its permissions") from None
        return v
    return parse


#: help of every ``--objects`` option (and of ``mantra objects list --set``)
OBJECT_SET_HELP = ("object set the object id is from: a registered set ('mantra objects "
                   "sets') or a manifest YAML, e.g. from 'mantra objects import' (default: "
                   "the built-in set)")


def object_set() -> Callable[[str], str]:
    """Parser of an object set: the name of a registered set or a manifest YAML file."""
    def parse(v: str) -> str:
        from mantra.errors import MantraError
        from mantra.objects import object_set_path

        try:
            object_set_path(v)
        except MantraError as exc:
            msg = " ".join(str(exc).split()).removeprefix("invalid configuration: ")
            raise typer.BadParameter(msg) from None
        return v
    return parse


def in_store() -> Callable[[str], str]:
    """Parser of a result store to read: an existing SQLite file (never created)."""
    def parse(v: str) -> str:
        check_input_file(v, "result store (.sqlite, from 'mantra campaign run')")
        with open(Path(v).expanduser(), "rb") as fh:
            head = fh.read(16)
        if head != b"SQLite format 3\x00":
            raise _fail(v, "is not a SQLite result store",
                        "give the .sqlite store a 'mantra campaign run' wrote")
        return v
    return parse


def count(lo: int, hi: int, why: str) -> Callable[[str], int]:
    """Parser of an integer count in ``[lo, hi]``; ``why`` says what the upper limit is."""
    def parse(v: Any) -> int:
        n = _int(v)
        if n < lo:
            raise _fail(str(v), f"is below {lo}", f"give an integer >= {lo}")
        if n > hi:
            raise _fail(str(v), f"is above the limit {hi} ({why})",
                        f"give an integer <= {hi}")
        return n
    return parse


def seed() -> Callable[[str], int]:
    """Parser of a random seed: an integer in ``[0, 2**32 - 1]``."""
    def parse(v: Any) -> int:
        n = _int(v)
        if not 0 <= n <= SEED_MAX:
            raise _fail(str(v), "is not a valid seed",
                        f"give an integer from 0 to {SEED_MAX} (numpy's seeds are "
                        "non-negative 32-bit)")
        return n
    return parse


def port() -> Callable[[str], int]:
    """Parser of a TCP port (0: any free port)."""
    return count(0, 65535, "TCP ports are 16-bit")


def real(lo: float | None = None, hi: float | None = None, *, lo_open: bool = False,
         unit: str = "") -> Callable[[str], float]:
    """Parser of a finite float in ``[lo, hi]`` (``(lo, hi]`` when ``lo_open``)."""
    u = f" {unit}" if unit else ""

    def parse(v: Any) -> float:
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise _fail(str(v), "is not a number", "give a number") from None
        if not math.isfinite(x):
            raise _fail(str(v), "is not finite", "give a finite number")
        if lo is not None and (x <= lo if lo_open else x < lo):
            raise _fail(str(v), f"is {'at or ' if lo_open else ''}below {lo:g}{u}",
                        f"give a number {'>' if lo_open else '>='} {lo:g}{u}")
        if hi is not None and x > hi:
            raise _fail(str(v), f"is above {hi:g}{u}", f"give a number <= {hi:g}{u}")
        return x
    return parse


def _finite_numbers(v: str, n: int, fix: str) -> list[float]:
    """The ``n`` finite numbers of a comma- or space-separated option value."""
    parts = [p for p in str(v).replace(",", " ").split() if p]
    if len(parts) != n:
        raise _fail(v, f"has {len(parts)} numbers, not {n}", fix)
    try:
        x = [float(p) for p in parts]
    except ValueError:
        raise _fail(v, "is not a list of numbers", fix) from None
    if not all(math.isfinite(a) for a in x):
        raise _fail(v, "has a value that is not finite", fix)
    return x


def _checked_text(values: Callable[[str], list[float]]) -> Callable[[str], str]:
    """A parser that checks the value with ``values`` and keeps the text given."""
    def parse(v: str) -> str:
        values(v)
        return v
    return parse


def pose() -> Callable[[str], str]:
    """Parser of a pose ``tx,ty,tz,qx,qy,qz,qw`` (m; a quaternion, normalised later): seven
    finite numbers, the quaternion not zero. The value stays the text given (read it with
    :func:`pose_values`)."""
    return _checked_text(pose_values)


def pose_values(v: str) -> list[float]:
    """The seven numbers of a pose option's value (see :func:`pose`)."""
    x = _finite_numbers(v, 7, "give tx,ty,tz,qx,qy,qz,qw, e.g. 0,0,0.5,0,0,0,1 (m; "
                              "quaternion x, y, z, w)")
    if math.hypot(*x[3:]) < 1e-9:
        raise _fail(v, "has a zero quaternion", "give a rotation, e.g. qx,qy,qz,qw = 0,0,0,1 "
                    "for none")
    return x


def box() -> Callable[[str], str]:
    """Parser of an axis-aligned box ``xmin,ymin,zmin,xmax,ymax,zmax`` (m): six finite
    numbers, each minimum at most its maximum (read it with :func:`box_values`)."""
    return _checked_text(box_values)


def box_values(v: str) -> list[float]:
    """The six numbers of a box option's value (see :func:`box`)."""
    fix = "give xmin,ymin,zmin,xmax,ymax,zmax in m, e.g. -0.2,-0.2,0.005,0.2,0.2,0.4"
    x = _finite_numbers(v, 6, fix)
    if any(x[k] > x[k + 3] for k in range(3)):
        raise _fail(v, "has a minimum above its maximum", fix)
    return x


def in_bag() -> Callable[[str], str]:
    """Parser of a recorded ROS bag: a ROS 1 ``.bag`` file, a ROS 2 bag folder (with
    ``metadata.yaml``) or a ROS 2 ``.mcap``/``.db3`` file."""
    def parse(v: str) -> str:
        from mantra.ros.bag import BAG_FORMS, check_bag_path

        problem = check_bag_path(v)
        if problem:
            raise _fail(v, problem, f"give {', '.join(BAG_FORMS[:-1])} or {BAG_FORMS[-1]}")
        return v
    return parse


def choice(*options: str) -> Callable[[str], str]:
    """Parser of one of ``options``."""
    def parse(v: str) -> str:
        if v not in options:
            raise _fail(v, "is not a choice", f"choose one of {', '.join(options)}")
        return v
    return parse


def _help_requested() -> bool:
    import sys

    return "--help" in sys.argv[1:]


def plugin_help(kind: str, text: str, *, extra: Sequence[str] = ()) -> str:
    """Help of an option naming a ``kind`` plugin: ``text`` and the registry's names.

    The names need every plugin loaded (about 1.5 s), so they are listed only when the
    command line asks for ``--help``; otherwise (the help is then never shown) the text
    points at ``mantra plugins``. ``extra`` are values that are not plugins (e.g.
    ``synthetic``)."""
    if _help_requested():
        from mantra.registry import registry

        return f"{text}: one of {', '.join([*extra, *registry.names(kind)])}"
    return f"{text} (a {kind} plugin; `mantra plugins` lists them)"


def plugin(kind: str, *, extra: Sequence[str] = ()) -> Callable[[str], str]:
    """Parser of the name of a registered ``kind`` plugin (or one of ``extra``)."""
    def parse(v: str) -> str:
        if v in extra:
            return v
        from mantra.registry import registry

        names = registry.names(kind)
        if v not in names:
            raise _fail(v, f"is not a {kind} plugin",
                        f"choose one of {', '.join([*extra, *names])} (`mantra plugins` "
                        "lists them; a package of yours adds more)")
        return v
    return parse


def _int(v: Any) -> int:
    if isinstance(v, int) and not isinstance(v, bool):
        return v
    s = str(v).strip()
    try:
        return int(s)
    except ValueError:
        pass
    try:
        x = float(s)
    except ValueError:
        raise _fail(s, "is not an integer", "give a whole number") from None
    if math.isfinite(x) and x == int(x):
        return int(x)  # 1e3 -> 1000 (then the range decides)
    raise _fail(s, "is not an integer", "give a whole number")


class progress_bar:  # noqa: N801 - used as a context manager, like open()
    """A progress bar on stderr for work that reports ``(done, total)`` (any unit: the bar
    shows the fraction and the time left); the context value
    is the callback. Nothing is drawn until the first report, so quick work stays quiet."""

    def __init__(self, description: str, unit: str = "") -> None:
        self.description, self.unit = description, unit
        self._prog: Any = None
        self._task: Any = None

    def __enter__(self) -> Callable[[float, float], None]:
        return self._advance

    def _advance(self, done: float, total: float) -> None:
        if self._prog is None:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                Progress,
                TaskProgressColumn,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._prog = Progress(TextColumn(self.description), BarColumn(),
                                  TaskProgressColumn(), TextColumn(self.unit),
                                  TimeElapsedColumn(), TimeRemainingColumn(),
                                  console=Console(stderr=True), transient=False)
            self._prog.start()
            self._task = self._prog.add_task("", total=total)
        self._prog.update(self._task, completed=done, total=total)

    def __exit__(self, *exc: Any) -> None:
        if self._prog is not None:
            self._prog.stop()
