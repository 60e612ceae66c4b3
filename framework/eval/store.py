"""Embedded SQLite result store: one row per trial, written as each trial ends.

Only the coordinating process writes; workers return results. Every write is its own
transaction (WAL journal), so a campaign killed at any point keeps every finished trial
and loses only the ones in flight, which ``resume`` runs again. The primary key on the
trial key makes a duplicate result impossible.

Every trial records the code that produced it (:func:`code_provenance`: the mantra
version, the git commit and whether the work tree was dirty, with a hash of the
uncommitted changes), so a store says which code its numbers come from and ``resume``
can refuse to mix results of different code. Stores of schema version 1 (no provenance
columns) are migrated in place; their trials' code is unknown.
"""

from __future__ import annotations

import json
import sqlite3
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mantra.errors import MantraError, ValidationError
from mantra.provenance import (  # noqa: F401  (re-exported: the store's provenance API)
    CODE_PATHS,
    CodeProvenance,
    code_provenance,
    current_code_provenance,
)

SCHEMA_VERSION = 2

_DDL = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS trials (
    key TEXT PRIMARY KEY,
    method TEXT NOT NULL,
    condition TEXT NOT NULL,
    object TEXT NOT NULL,
    trial INTEGER NOT NULL,
    seed INTEGER NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('ok', 'failed')),
    success INTEGER NOT NULL,
    metrics TEXT NOT NULL,
    error TEXT,
    finished REAL NOT NULL,
    code_version TEXT,
    code_commit TEXT,
    code_dirty INTEGER,
    code_id TEXT
);
CREATE INDEX IF NOT EXISTS trials_mc ON trials (method, condition);
"""


_PROVENANCE_COLUMNS = (("code_version", "TEXT"), ("code_commit", "TEXT"),
                       ("code_dirty", "INTEGER"), ("code_id", "TEXT"))


@dataclass(frozen=True)
class TrialRecord:
    key: str
    method: str
    condition: str
    object: str
    trial: int
    seed: int
    status: str
    success: bool
    metrics: dict[str, Any]
    error: str | None
    finished: float
    code_version: str | None = None
    code_commit: str | None = None
    code_dirty: bool | None = None
    code_id: str | None = None


class ResultStore:
    """Results of one campaign in an SQLite file.

    Parameters
    ----------
    path : str or Path
        The database file; created if missing.
    """

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self._db = sqlite3.connect(str(self.path), timeout=30, isolation_level=None)
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=NORMAL")
            self._db.executescript(_DDL)
            ver = self.get_meta("schema_version")
        except sqlite3.DatabaseError as exc:
            raise MantraError(
                f"{self.path} is not a mantra result store ({exc}); point --store at a new "
                "file or delete the corrupt one"
            ) from None
        if ver is None:
            self.set_meta("schema_version", SCHEMA_VERSION)
        elif int(ver) == 1:
            self._migrate_v1()
        elif int(ver) != SCHEMA_VERSION:
            raise MantraError(
                f"result store {self.path} has schema version {ver}; this mantra reads "
                f"version {SCHEMA_VERSION}"
            )

    def _migrate_v1(self) -> None:
        """Schema 1 -> 2: add the provenance columns (NULL: the code is unknown)."""
        have = {r[1] for r in self._db.execute("PRAGMA table_info(trials)")}
        for name, typ in _PROVENANCE_COLUMNS:
            if name not in have:
                self._db.execute(f"ALTER TABLE trials ADD COLUMN {name} {typ}")
        self.set_meta("schema_version", SCHEMA_VERSION)

    # -- metadata -----------------------------------------------------------------
    def get_meta(self, key: str) -> Any:
        row = self._db.execute("SELECT value FROM meta WHERE key=?", (key,)).fetchone()
        return None if row is None else json.loads(row[0])

    def set_meta(self, key: str, value: Any) -> None:
        self._db.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, json.dumps(value)))

    # -- trials -------------------------------------------------------------------
    def add(self, key: Any, seed: int, status: str, success: bool,
            metrics: dict[str, Any], error: str | None = None,
            code: CodeProvenance | None = None) -> None:
        """Record one finished trial (atomic). A second result for a key is an error.
        ``code`` defaults to the running code (:func:`code_provenance`)."""
        if status not in ("ok", "failed"):
            raise ValidationError(f"trial status must be 'ok' or 'failed'; got {status!r}")
        c = code or code_provenance()
        try:
            self._db.execute(
                "INSERT INTO trials (key, method, condition, object, trial, seed, status, "
                "success, metrics, error, finished, code_version, code_commit, code_dirty, "
                "code_id) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                (key.id, key.method, key.condition, key.object, key.trial, seed, status,
                 int(bool(success)), json.dumps(metrics, allow_nan=True), error,
                 time.time(), c.version, c.commit,
                 None if c.dirty is None else int(c.dirty), c.id),
            )
        except sqlite3.IntegrityError:
            raise MantraError(f"trial {key.id} already has a result in {self.path}") from None

    def done_keys(self) -> set[str]:
        return {r[0] for r in self._db.execute("SELECT key FROM trials")}

    def code_ids(self) -> dict[str | None, int]:
        """Trials per code id (``None``: written before provenance was recorded)."""
        return {r[0]: int(r[1]) for r in self._db.execute(
            "SELECT code_id, COUNT(*) FROM trials GROUP BY code_id")}

    def code_summary(self) -> list[tuple[str | None, str | None, str | None, bool | None, int]]:
        """``(code_id, version, commit, dirty, n_trials)`` of every code in the store."""
        rows = self._db.execute(
            "SELECT code_id, code_version, code_commit, code_dirty, COUNT(*) FROM trials "
            "GROUP BY code_id, code_version, code_commit, code_dirty ORDER BY MIN(finished)")
        return [(r[0], r[1], r[2], None if r[3] is None else bool(r[3]), int(r[4]))
                for r in rows]

    def delete_errors(self) -> int:
        """Delete the trials that ended in an error (status ``failed``: the trial could
        not run, not a failed grasp) so they run again; returns how many."""
        n = int(self._db.execute(
            "SELECT COUNT(*) FROM trials WHERE status='failed'").fetchone()[0])
        self._db.execute("DELETE FROM trials WHERE status='failed'")
        return n

    def count(self) -> int:
        return int(self._db.execute("SELECT COUNT(*) FROM trials").fetchone()[0])

    def records(self) -> list[TrialRecord]:
        rows = self._db.execute(
            "SELECT key, method, condition, object, trial, seed, status, success, metrics, "
            "error, finished, code_version, code_commit, code_dirty, code_id FROM trials "
            "ORDER BY method, condition, object, trial"
        ).fetchall()
        return [
            TrialRecord(r[0], r[1], r[2], r[3], int(r[4]), int(r[5]), r[6], bool(r[7]),
                        json.loads(r[8]), r[9], float(r[10]), r[11], r[12],
                        None if r[13] is None else bool(r[13]), r[14])
            for r in rows
        ]

    def size_bytes(self) -> int:
        """Bytes on disk, after folding the write-ahead log into the database."""
        self._db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
        return self.path.stat().st_size

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
