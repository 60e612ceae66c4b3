"""The code a result came from: mantra's version, the git commit of its source tree and
whether that tree had uncommitted changes to the code (:data:`CODE_PATHS`), with a hash of
them. One rule for every result mantra writes: campaign stores
(:mod:`mantra.eval.store`), the glove report, imported object sets.
"""

from __future__ import annotations

import functools
import hashlib
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class CodeProvenance:
    """The code a trial ran: ``version`` (mantra's), ``commit`` (git HEAD of the source
    tree, None outside a git checkout), ``dirty`` (tracked files modified) and ``id``,
    which identifies the code exactly: the commit, plus a hash of the uncommitted diff
    when dirty (``"<commit>+dirty.<hash12>"``), or ``"version:<v>"`` without git."""

    version: str
    commit: str | None
    dirty: bool | None
    id: str

    def record(self) -> dict[str, Any]:
        """As plain JSON data (what a trial's metrics or a report's JSON keep)."""
        return {"mantra_version": self.version, "commit": self.commit, "dirty": self.dirty,
                "code_id": self.id}

    def describe(self) -> str:
        if self.commit is None:
            return f"mantra {self.version} (no git checkout)"
        state = ", uncommitted changes " + self.id.rpartition(".")[2] if self.dirty else ""
        return f"mantra {self.version}, commit {self.commit[:12]}{state}"


def _git(args: list[str], cwd: Path) -> str | None:
    try:
        r = subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True,
                           timeout=20, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return r.stdout if r.returncode == 0 else None


@functools.lru_cache(maxsize=1)
def code_provenance() -> CodeProvenance:
    """The provenance of the running mantra (computed once per process: call it before
    the work whose code it records, as ``run_campaign`` does at launch)."""
    return current_code_provenance()


#: what counts as the code in a checkout: an edit elsewhere (a results README, a test)
#: does not change what a trial runs, so it does not make the tree "dirty". A campaign's
#: config is recorded in its store's spec.
CODE_PATHS = ("framework", "plugins", "pyproject.toml", "setup.py", "requirements.lock")


def current_code_provenance() -> CodeProvenance:
    """The provenance of the source tree now (uncached: a commit or an edit since the
    process started shows); ``dirty`` means uncommitted edits under :data:`CODE_PATHS`."""
    import mantra

    version = str(getattr(mantra, "__version__", "unknown"))
    src = Path(mantra.__file__).resolve().parent
    head = _git(["rev-parse", "HEAD"], src)
    if head is None:
        return CodeProvenance(version, None, None, f"version:{version}")
    commit = head.strip()
    diff = _git(["diff", "HEAD", "--no-color", "--", *CODE_PATHS], src.parent) or ""
    dirty = bool(diff.strip())
    cid = commit
    if dirty:
        cid += "+dirty." + hashlib.sha256(diff.encode()).hexdigest()[:12]
    return CodeProvenance(version, commit, dirty, cid)
