"""The results store: one SQLite file per bench run folder, one row per finished trial.

`DIR/results.sqlite` holds two tables (see docs/architecture.md, "Benchmark runs"):

- `trials`: one row per trial, primary key (scene, method, seed, costs, config_hash). Its
  columns are every `TrialResult` field (dicts and lists as JSON text) plus the provenance
  of the row (`git_revision`, `versions` as JSON, `finished_at`, `run_id`). Two names differ
  from the model: `costs` is the *requested* cost provider, part of the key ("" for methods
  that take no provider costs), and `provider` is `TrialResult.costs`, what the trial
  reports it used (it can name a fallback).
- `runs`: one row per `impact bench` invocation: its arguments, provenance, host cores,
  start and end, how many trials it planned, skipped, ran and how many were errors.

The file is in WAL mode and written by one process, one commit per trial, so a run killed
at any moment (SIGKILL included) keeps every trial that finished before it. `impact report`
opens it read-only (`readonly=True`: SQLite's `mode=ro`, no schema setup, nothing written).
A file that is not SQLite, or whose pages are damaged (`PRAGMA quick_check`), is refused
with an InputError naming it, before anything is written to it.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, TypeVar, get_origin

from impact.errors import InputError
from impact.eval.result import WALL_CLOCK_LIMIT, TrialResult

DB_NAME = "results.sqlite"
FORMAT = 1  # PRAGMA user_version; bump when a column changes meaning

KEY_COLUMNS = ("scene", "method", "seed", "costs", "config_hash")
# TrialResult fields stored under another column name, and the fields the key supplies.
_RENAMED = {"costs": "provider"}
_FROM_KEY = ("scene", "method", "seed")
_JSON_FIELDS = {  # dicts and lists are stored as JSON text
    name
    for name, field in TrialResult.model_fields.items()
    if get_origin(field.annotation) in (dict, list)
}
_SQL_TYPES = {bool: "INTEGER", int: "INTEGER", float: "REAL", str: "TEXT"}
PROVENANCE_COLUMNS = {
    "git_revision": "TEXT",
    "versions": "TEXT",
    "finished_at": "TEXT",
    "run_id": "INTEGER",
    "config": "TEXT",  # the trial's resolved TrialConfig as JSON (NULL: written before)
}


def _result_columns() -> dict[str, str]:
    """Column name -> SQL type for every TrialResult field the key does not supply."""
    out = {}
    for name, field in TrialResult.model_fields.items():
        if name in _FROM_KEY:
            continue
        column = _RENAMED.get(name, name)
        if name in _JSON_FIELDS:
            out[column] = "TEXT"
        else:
            out[column] = _SQL_TYPES.get(field.annotation, "TEXT")  # enums, str | None
    return out


RESULT_COLUMNS = _result_columns()


def utc_now() -> str:
    """An ISO 8601 UTC timestamp, to the microsecond."""
    return datetime.now(UTC).isoformat(timespec="microseconds")


@dataclass(frozen=True, order=True)
class TrialKey:
    """What identifies a trial's row: the same key always means the same result."""

    scene: str  # the scene's name (SceneSpec.name)
    method: str  # a METHODS id
    seed: int  # the trial seed
    costs: str  # requested cost provider; "" for methods that take no provider costs
    config_hash: str  # see impact.eval.bench.config_hash


@dataclass(frozen=True)
class StoredTrial:
    """One row of `trials`: the key, the result, and where the row came from."""

    key: TrialKey
    result: TrialResult
    git_revision: str
    versions: dict[str, str]
    finished_at: str  # ISO 8601 UTC
    run_id: int | None
    config: dict[str, Any] | None = None  # the resolved TrialConfig; None in older rows


@dataclass(frozen=True)
class RunRecord:
    """One row of `runs`: an `impact bench` invocation."""

    id: int
    started_at: str
    ended_at: str | None  # None while running, or when the run was killed
    status: str  # running, finished, interrupted (Ctrl-C), killed (found dead on the next start)
    arguments: dict[str, Any]
    provenance: dict[str, Any]
    host_cores: int | None
    planned: int
    skipped: int
    ran: int
    errors: int


def _json(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


T = TypeVar("T")
_KEEP = "left unchanged; move it away to start a new one"


def _unreadable(path: Path, exc: Exception) -> InputError:
    """The one-line InputError for a file SQLite (or this format) cannot read."""
    text = " ".join(str(exc).split())  # one line (a pydantic error spans several)
    if hasattr(exc, "errors"):  # a row that does not read as a TrialResult: its first problem
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"]) or "row"
        text = f"a stored trial has {where}: {first['msg']}"
    if "file is not a database" in text:
        return InputError(f"{path}: not a results database: not an SQLite database ({_KEEP})")
    if "malformed" in text or "corrupt" in text:
        return InputError(f"{path}: damaged results database: {text} ({_KEEP})")
    return InputError(f"{path}: cannot read the results database: {text} ({_KEEP})")


class ResultStore:
    """The SQLite file of a bench run folder. Use as a context manager, from one process.

    `create=False`: the file must exist. `readonly=True` (implies it): open with SQLite's
    `mode=ro` and write nothing, not even the schema; a file without tables reads as empty.
    """

    def __init__(self, path: Path, create: bool = True, readonly: bool = False):
        self.path = Path(path)
        self.readonly = readonly
        if (readonly or not create) and not self.path.is_file():
            raise InputError(f"{self.path}: no results database (run `impact bench` first)")
        try:
            if readonly:
                uri = f"{self.path.resolve().as_uri()}?mode=ro"
                self._db = sqlite3.connect(uri, uri=True, timeout=30.0)
            else:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                self._db = sqlite3.connect(self.path, timeout=30.0)
        except (OSError, sqlite3.Error) as exc:
            raise _unreadable(self.path, exc) from None
        try:
            self._setup()
        except (sqlite3.Error, InputError) as exc:
            self._db.close()
            if isinstance(exc, InputError):
                raise
            raise _unreadable(self.path, exc) from None

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._db.close()

    def _reading(self, what: Callable[[], T]) -> T:
        """`what()`, with a damaged file's sqlite3 or JSON error as one InputError line."""
        try:
            return what()
        except (sqlite3.DatabaseError, ValueError) as exc:  # ValueError: JSON, validation
            raise _unreadable(self.path, exc) from None

    # ---- schema
    def _setup(self) -> None:
        db = self._db
        version = db.execute("PRAGMA user_version").fetchone()[0]
        self._tables = {
            r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type='table'")
        }
        if self._tables and version != FORMAT:
            raise InputError(
                f"{self.path}: written in store format {version}, this impact reads format "
                f"{FORMAT}; use another --out folder"
            )
        # Before anything is written: a damaged page would take the rows after it with it.
        problems = [r[0] for r in db.execute("PRAGMA quick_check")]
        if problems != ["ok"]:
            raise sqlite3.DatabaseError(f"database disk image is malformed: {problems[0]}")
        if self.readonly:
            return
        db.execute("PRAGMA journal_mode=WAL")
        db.execute("PRAGMA synchronous=NORMAL")  # WAL + NORMAL: a commit survives a crash
        key = "scene TEXT NOT NULL, method TEXT NOT NULL, seed INTEGER NOT NULL, "
        key += "costs TEXT NOT NULL, config_hash TEXT NOT NULL"
        rest = ", ".join(f"{c} {t}" for c, t in {**RESULT_COLUMNS, **PROVENANCE_COLUMNS}.items())
        with db:
            db.execute(
                f"CREATE TABLE IF NOT EXISTS trials ({key}, {rest}, "
                f"PRIMARY KEY ({', '.join(KEY_COLUMNS)}))"
            )
            db.execute(
                "CREATE TABLE IF NOT EXISTS runs (id INTEGER PRIMARY KEY AUTOINCREMENT, "
                "started_at TEXT NOT NULL, ended_at TEXT, status TEXT NOT NULL, "
                "arguments TEXT NOT NULL, provenance TEXT NOT NULL, host_cores INTEGER, "
                "planned INTEGER NOT NULL DEFAULT 0, skipped INTEGER NOT NULL DEFAULT 0, "
                "ran INTEGER NOT NULL DEFAULT 0, errors INTEGER NOT NULL DEFAULT 0)"
            )
            # A TrialResult field added after the file was made: add its column (NULL before).
            have = {r[1] for r in db.execute("PRAGMA table_info(trials)")}
            for column, sql_type in {**RESULT_COLUMNS, **PROVENANCE_COLUMNS}.items():
                if column not in have:
                    db.execute(f"ALTER TABLE trials ADD COLUMN {column} {sql_type}")
            if version != FORMAT:
                db.execute(f"PRAGMA user_version = {FORMAT}")
        self._tables = {"trials", "runs"}

    @property
    def journal_mode(self) -> str:
        return self._db.execute("PRAGMA journal_mode").fetchone()[0]

    # ---- trials
    def _keys(self, where: str = "", *args: object) -> set[TrialKey]:
        if "trials" not in self._tables:
            return set()
        query = f"SELECT {', '.join(KEY_COLUMNS)} FROM trials {where}"
        return self._reading(lambda: {TrialKey(*r) for r in self._db.execute(query, args)})

    def finished_keys(self) -> set[TrialKey]:
        """Keys of every stored trial."""
        return self._keys()

    def error_keys(self) -> set[TrialKey]:
        """Keys of stored trials that ended in an error."""
        return self._keys("WHERE ended='error'")

    def time_limited_keys(self) -> set[TrialKey]:
        """Keys of stored trials stopped at the wall-clock limit (`--trial-time-limit`)."""
        return self._keys("WHERE status=?", WALL_CLOCK_LIMIT)

    def add(
        self,
        key: TrialKey,
        result: TrialResult,
        *,
        git_revision: str,
        versions: dict[str, str],
        run_id: int | None = None,
        replace: bool = False,
        config: str | None = None,
    ) -> bool:
        """Store one finished trial and commit; False when the key was already stored.

        The key's scene, method and seed are the row's (a failed trial's result may carry
        the scene as the path it was asked for); `replace` overwrites an existing row.
        """
        values: dict[str, Any] = dict(zip(KEY_COLUMNS, _key_tuple(key), strict=True))
        data = result.model_dump(mode="json")
        for name in TrialResult.model_fields:
            if name not in _FROM_KEY:
                value = data[name]
                values[_RENAMED.get(name, name)] = _json(value) if name in _JSON_FIELDS else value
        values |= {
            "git_revision": git_revision,
            "versions": _json(versions),
            "finished_at": utc_now(),
            "run_id": run_id,
            "config": config,
        }
        verb = "INSERT OR REPLACE" if replace else "INSERT OR IGNORE"
        names = ", ".join(values)
        marks = ", ".join(f":{n}" for n in values)
        with self._db:
            cursor = self._db.execute(f"{verb} INTO trials ({names}) VALUES ({marks})", values)
        return cursor.rowcount > 0

    def trials(self) -> list[StoredTrial]:
        """Every stored trial, in key order."""
        if "trials" not in self._tables:
            return []
        return self._reading(lambda: list(self._iter_trials()))

    def _iter_trials(self) -> Iterator[StoredTrial]:
        self._db.row_factory = sqlite3.Row
        try:
            rows = self._db.execute(f"SELECT * FROM trials ORDER BY {', '.join(KEY_COLUMNS)}")
            for row in rows:
                yield _stored(row)
        finally:
            self._db.row_factory = None

    # ---- runs
    def start_run(self, arguments: dict[str, Any], provenance: dict[str, Any]) -> int:
        """Record an invocation; runs still marked running belong to a dead process."""
        host = provenance.get("host", {})
        with self._db:
            self._db.execute("UPDATE runs SET status='killed' WHERE status='running'")
            cursor = self._db.execute(
                "INSERT INTO runs (started_at, status, arguments, provenance, host_cores) "
                "VALUES (?, 'running', ?, ?, ?)",
                (utc_now(), _json(arguments), _json(provenance), host.get("cores")),
            )
        return int(cursor.lastrowid)

    def update_run(
        self,
        run_id: int,
        *,
        planned: int,
        skipped: int,
        ran: int,
        errors: int,
        status: str | None = None,
    ) -> None:
        """Record a run's counts, and with `status` its end."""
        with self._db:
            self._db.execute(
                "UPDATE runs SET planned=?, skipped=?, ran=?, errors=? WHERE id=?",
                (planned, skipped, ran, errors, run_id),
            )
            if status is not None:
                self._db.execute(
                    "UPDATE runs SET status=?, ended_at=? WHERE id=?", (status, utc_now(), run_id)
                )

    def runs(self) -> list[RunRecord]:
        """Every recorded invocation, oldest first."""
        if "runs" not in self._tables:
            return []

        def read() -> list[RunRecord]:
            rows = self._db.execute(
                "SELECT id, started_at, ended_at, status, arguments, provenance, host_cores, "
                "planned, skipped, ran, errors FROM runs ORDER BY id"
            )
            return [
                RunRecord(r[0], r[1], r[2], r[3], json.loads(r[4]), json.loads(r[5]), *r[6:])
                for r in rows
            ]

        return self._reading(read)


def _key_tuple(key: TrialKey) -> tuple[str, str, int, str, str]:
    return (key.scene, key.method, key.seed, key.costs, key.config_hash)


def _stored(row: sqlite3.Row) -> StoredTrial:
    key = TrialKey(*(row[c] for c in KEY_COLUMNS))
    fields: dict[str, Any] = {"scene": key.scene, "method": key.method, "seed": key.seed}
    have = set(row.keys())
    for name in TrialResult.model_fields:
        column = _RENAMED.get(name, name)
        if name in _FROM_KEY or column not in have:
            continue  # a column newer than the file (read-only: not added): the default
        value = row[column]
        if value is None:
            continue  # a column added after this row was written: the model's default
        fields[name] = json.loads(value) if name in _JSON_FIELDS else value
    return StoredTrial(
        key=key,
        result=TrialResult.model_validate(fields),
        git_revision=(row["git_revision"] if "git_revision" in have else None) or "unknown",
        versions=json.loads((row["versions"] if "versions" in have else None) or "{}"),
        finished_at=(row["finished_at"] if "finished_at" in have else None) or "",
        run_id=row["run_id"] if "run_id" in have else None,
        config=json.loads(row["config"]) if "config" in have and row["config"] else None,
    )
