"""Check that requirements.lock agrees with pyproject.toml (and with an installed venv).

    python scripts/check_lock.py              # pyproject.toml vs requirements.lock
    python scripts/check_lock.py --installed  # also: this interpreter's packages == the lock

Agreement means: every requirement pyproject.toml declares (core and every extra) is
pinned in the lock at a version that satisfies it, and the lock's direct requirements
("# via mantra") are exactly those. Exit status 1 lists each disagreement and says to run
``bash scripts/lock.sh``. tests/test_lock.py runs the same checks.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parent.parent
FIX = "regenerate it with 'bash scripts/lock.sh' and commit requirements.lock"


def declared_requirements(pyproject_text: str) -> dict[str, list[Requirement]]:
    """Every requirement of the project, core and extras, by canonical name (the
    self-references of ``all`` and ``bench``, ``mantra[...]``, left out)."""
    doc = tomllib.loads(pyproject_text)
    proj = doc["project"]
    own = canonicalize_name(proj["name"])
    reqs = list(proj.get("dependencies", []))
    for extra in proj.get("optional-dependencies", {}).values():
        reqs += extra
    out: dict[str, list[Requirement]] = {}
    for r in map(Requirement, reqs):
        name = canonicalize_name(r.name)
        if name != own:
            out.setdefault(name, []).append(r)
    return out


def parse_lock(lock_text: str) -> tuple[dict[str, Version], set[str]]:
    """The pins of a pip-compile lock, and the names annotated as direct ('via mantra')."""
    pins: dict[str, Version] = {}
    direct: set[str] = set()
    current: str | None = None
    for line in lock_text.splitlines():
        m = re.match(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==(\S+)", line)
        if m:
            current = canonicalize_name(m.group(1))
            pins[current] = Version(m.group(2))
            continue
        if line.strip() and not line.lstrip().startswith("#"):
            current = None  # a line that is not a pin (a direct reference) ends the entry
            continue
        if current and re.match(r"^\s+#\s+(via\s+)?mantra(\s|$)", line):
            direct.add(current)
    return pins, direct


def lock_problems(pyproject_text: str, lock_text: str) -> list[str]:
    """Every way the lock disagrees with pyproject.toml; empty when they agree."""
    declared = declared_requirements(pyproject_text)
    pins, direct = parse_lock(lock_text)
    problems = []
    for name, reqs in sorted(declared.items()):
        if name not in pins:
            problems.append(f"{name} is declared in pyproject.toml but not pinned in the lock")
            continue
        for r in reqs:
            if not r.specifier.contains(pins[name], prereleases=True):
                problems.append(f"the lock pins {name}=={pins[name]}, which does not satisfy "
                                f"pyproject.toml's '{r}'")
    for name in sorted(direct - set(declared)):
        problems.append(f"the lock has {name} as a requirement of mantra, but pyproject.toml "
                        "no longer declares it")
    if re.search(r"^mantra\s*@", lock_text, re.M):
        problems.append("the lock pins mantra itself to a path; scripts/lock.sh removes it")
    if "--extra=all" not in lock_text and "--extra all" not in lock_text:
        problems.append("the lock was not resolved with --extra=all")
    return problems


def installed_problems(lock_text: str) -> list[str]:
    """Packages of this interpreter that differ from the lock (missing, extra, other version)."""
    import importlib.metadata as md

    pins, _ = parse_lock(lock_text)
    have: dict[str, Version] = {}
    dists = list(md.distributions())
    inside = _metadata_shipped_inside_another(dists)
    for dist in dists:
        name = dist.metadata["Name"]
        if name and str(getattr(dist, "_path", "")) not in inside:
            have[canonicalize_name(name)] = Version(dist.version)
    problems = []
    for name, v in sorted(have.items()):
        if name == "mantra":
            continue
        if name not in pins:
            problems.append(f"{name}=={v} is installed but not in the lock")
        elif v != pins[name]:
            problems.append(f"{name}=={v} is installed; the lock pins {pins[name]}")
    for name in sorted(set(pins) - set(have)):
        problems.append(f"{name}=={pins[name]} is in the lock but not installed")
    return problems


def _metadata_shipped_inside_another(dists) -> set[str]:
    """Metadata folders (paths) that are files of another installed distribution: the
    ROS 2 wheels (ros-rclpy, ros-sensor-msgs, ...) carry their package's own egg-info
    (rclpy-9.1.2-py3.11.egg-info), which is part of that wheel, not an install of its own."""
    folders = {str(p): Path(str(p)) for d in dists if (p := getattr(d, "_path", None))}
    out: set[str] = set()
    for d in dists:
        own = str(getattr(d, "_path", ""))
        if not own.endswith(".dist-info"):
            continue
        base = Path(own).parent
        tops = {f.parts[0] for f in d.files or () if f.parts}
        for key, folder in folders.items():
            if key != own and folder.parent == base and folder.name in tops:
                out.add(key)
    return out


def main(argv: list[str]) -> int:
    lock = (ROOT / "requirements.lock").read_text()
    problems = lock_problems((ROOT / "pyproject.toml").read_text(), lock)
    if "--installed" in argv:
        problems += [f"installed: {p}" for p in installed_problems(lock)]
    for p in problems:
        print(f"requirements.lock: {p}", file=sys.stderr)
    if problems:
        print(f"requirements.lock disagrees ({len(problems)} problems): {FIX}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
