"""The answers of a study: `STUDY_DIR/answers.sqlite` (standard-library sqlite3, WAL).

Three tables:
- `participants`: a random 128-bit id (the cookie), when it started, how many questions;
- `assignments`: the questions drawn for a participant, in order, with which method's video
  was shown left and which right, and when the question was first served (`served_at`,
  Unix seconds; a reload keeps the first time);
- `answers`: one row per (participant, question), the first answer given: the choice
  (left, right, undecided), the method it names, the server-measured seconds from
  `served_at`, the seconds the browser measured, and when it was stored.

Every answer is committed before the server replies, so an acknowledged answer survives the
server being killed (SIGKILL included). WAL with `synchronous=NORMAL`, as the results store:
a commit costs microseconds instead of an fsync (about 1 ms here, on the event loop, for
every page that marks a question served); only a power cut could take the last commits.
One connection behind a lock: each call is a few small statements, so the server's
requests take turns rather than wait on SQLite's file lock.
"""

from __future__ import annotations

import sqlite3
import threading
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

from impact.errors import InputError
from impact.eval.store import utc_now

FORMAT = 1  # PRAGMA user_version
CHOICES = ("left", "right", "undecided")

_SCHEMA = f"""
CREATE TABLE IF NOT EXISTS participants (
    id TEXT PRIMARY KEY, created_at TEXT NOT NULL, questions INTEGER NOT NULL
);
CREATE TABLE IF NOT EXISTS assignments (
    participant TEXT NOT NULL REFERENCES participants(id), position INTEGER NOT NULL,
    question TEXT NOT NULL, scene TEXT NOT NULL, seed INTEGER NOT NULL, costs TEXT NOT NULL,
    method_a TEXT NOT NULL, method_b TEXT NOT NULL,
    left_method TEXT NOT NULL, right_method TEXT NOT NULL,
    left_video TEXT NOT NULL, right_video TEXT NOT NULL, served_at REAL,
    PRIMARY KEY (participant, position), UNIQUE (participant, question)
);
CREATE TABLE IF NOT EXISTS answers (
    participant TEXT NOT NULL, question TEXT NOT NULL, position INTEGER NOT NULL,
    left_method TEXT NOT NULL, right_method TEXT NOT NULL,
    choice TEXT NOT NULL CHECK (choice IN {CHOICES}), chosen_method TEXT,
    seconds REAL NOT NULL, client_seconds REAL, answered_at TEXT NOT NULL,
    PRIMARY KEY (participant, question),
    FOREIGN KEY (participant, question) REFERENCES assignments(participant, question)
);
"""
ANSWER_COLUMNS = (
    "participant",
    "position",
    "question",
    "scene",
    "seed",
    "costs",
    "method_a",
    "method_b",
    "left_method",
    "right_method",
    "choice",
    "chosen_method",
    "seconds",
    "client_seconds",
    "served_at",
    "answered_at",
)


@dataclass(frozen=True)
class Assignment:
    """One question as a participant sees it: its place, and which video is on which side."""

    participant: str
    position: int  # 0-based
    question: str
    scene: str
    seed: int
    costs: str
    method_a: str  # the pair, as in the manifest (A: provider costs, B: collision-free)
    method_b: str
    left_method: str
    right_method: str
    left_video: str  # video ids
    right_video: str
    served_at: float | None  # Unix seconds, first time served; None: not shown yet


@dataclass(frozen=True)
class Progress:
    answered: int
    total: int

    @property
    def done(self) -> bool:
        return self.answered >= self.total


class Outcome(StrEnum):
    """What became of an answer."""

    STORED = "stored"
    ALREADY_ANSWERED = "already_answered"  # the first answer stays
    NOT_ASSIGNED = "not_assigned"  # the question was not drawn for this participant
    NOT_SHOWN = "not_shown"  # drawn, but never served: nobody watched it


@dataclass(frozen=True)
class AnswerRow:
    """One stored answer with its question (ANSWER_COLUMNS, in order)."""

    participant: str
    position: int
    question: str
    scene: str
    seed: int
    costs: str
    method_a: str
    method_b: str
    left_method: str
    right_method: str
    choice: str
    chosen_method: str | None
    seconds: float
    client_seconds: float | None
    served_at: float
    answered_at: str


class AnswerStore:
    """The answers database of one study folder; safe to call from several threads."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self._lock = threading.Lock()
        try:
            self._db = sqlite3.connect(self.path, timeout=30.0, check_same_thread=False)
        except sqlite3.Error as exc:
            raise InputError(f"{self.path}: cannot open the answers database ({exc})") from None
        try:
            self._setup()
        except (sqlite3.Error, InputError) as exc:
            self._db.close()
            if isinstance(exc, InputError):
                raise
            raise InputError(f"{self.path}: not an answers database ({exc})") from None

    def _setup(self) -> None:
        db = self._db
        version = db.execute("PRAGMA user_version").fetchone()[0]
        tables = {r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        if tables and version != FORMAT:
            raise InputError(f"{self.path}: answers format {version}, this impact reads {FORMAT}")
        db.execute("PRAGMA journal_mode=WAL")
        db.execute("PRAGMA synchronous=NORMAL")
        db.execute("PRAGMA foreign_keys=ON")
        with db:
            db.executescript(_SCHEMA)
            db.execute(f"PRAGMA user_version = {FORMAT}")

    def close(self) -> None:
        with self._lock:
            self._db.close()

    def __enter__(self) -> AnswerStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ---- participants
    def add_participant(self, participant: str, assignments: list[Assignment]) -> None:
        """Store a new participant and the questions drawn for them, in order."""
        rows = [
            (
                participant,
                a.position,
                a.question,
                a.scene,
                a.seed,
                a.costs,
                a.method_a,
                a.method_b,
                a.left_method,
                a.right_method,
                a.left_video,
                a.right_video,
            )
            for a in assignments
        ]
        with self._lock, self._db:
            self._db.execute(
                "INSERT INTO participants VALUES (?, ?, ?)", (participant, utc_now(), len(rows))
            )
            self._db.executemany(
                "INSERT INTO assignments VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, NULL)", rows
            )

    def progress(self, participant: str) -> Progress | None:
        """How far a participant is; None for an id this study never gave out."""
        with self._lock:
            row = self._db.execute(
                "SELECT questions, (SELECT count(*) FROM answers WHERE participant = ?) "
                "FROM participants WHERE id = ?",
                (participant, participant),
            ).fetchone()
        return None if row is None else Progress(answered=row[1], total=row[0])

    def next_question(self, participant: str, now: float) -> Assignment | None:
        """The participant's first unanswered question, marked served at `now` (Unix
        seconds) unless it was served before; None when every question is answered."""
        with self._lock, self._db:
            row = self._db.execute(
                "SELECT a.* FROM assignments a LEFT JOIN answers b "
                "ON b.participant = a.participant AND b.question = a.question "
                "WHERE a.participant = ? AND b.question IS NULL ORDER BY a.position LIMIT 1",
                (participant,),
            ).fetchone()
            if row is None:
                return None
            if row[-1] is None:
                self._db.execute(
                    "UPDATE assignments SET served_at = ? WHERE participant = ? AND position = ?",
                    (now, participant, row[1]),
                )
                row = (*row[:-1], now)
        return Assignment(*row)

    # ---- answers
    def answer(
        self,
        participant: str,
        question: str,
        choice: str,
        client_seconds: float | None,
        now: float,
    ) -> Outcome:
        """Store a participant's answer to a question they were shown; the first one stays."""
        if choice not in CHOICES:
            raise ValueError(f"choice {choice!r}: expected one of {', '.join(CHOICES)}")
        with self._lock, self._db:
            row = self._db.execute(
                "SELECT position, left_method, right_method, served_at FROM assignments "
                "WHERE participant = ? AND question = ?",
                (participant, question),
            ).fetchone()
            if row is None:
                return Outcome.NOT_ASSIGNED
            position, left, right, served_at = row
            if served_at is None:
                return Outcome.NOT_SHOWN
            chosen = {"left": left, "right": right}.get(choice)
            cursor = self._db.execute(
                "INSERT OR IGNORE INTO answers VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (
                    participant,
                    question,
                    position,
                    left,
                    right,
                    choice,
                    chosen,
                    max(0.0, now - served_at),
                    client_seconds,
                    utc_now(),
                ),
            )
        return Outcome.STORED if cursor.rowcount > 0 else Outcome.ALREADY_ANSWERED

    def answers(self) -> list[AnswerRow]:
        """Every stored answer with its question, by participant and position."""
        with self._lock:
            rows = self._db.execute(
                "SELECT b.participant, b.position, b.question, a.scene, a.seed, a.costs, "
                "a.method_a, a.method_b, b.left_method, b.right_method, b.choice, "
                "b.chosen_method, b.seconds, b.client_seconds, a.served_at, b.answered_at "
                "FROM answers b JOIN assignments a "
                "ON a.participant = b.participant AND a.question = b.question "
                "ORDER BY b.participant, b.position"
            ).fetchall()
        return [AnswerRow(*r) for r in rows]

    def participant_count(self) -> int:
        with self._lock:
            return self._db.execute("SELECT count(*) FROM participants").fetchone()[0]
