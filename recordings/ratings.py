"""Ratings of episodes: the downloadable ratings document, its validation, and crash-safe storage.

A rating is a `protocol.Rating` (session id, episode id, role, success, success step in episode steps,
rater, time). On disk each finished episode keeps its ratings in `ratings.json`; every change takes an
exclusive lock on the episode directory (`flock`, so the rating server, `playroom import ratings` and a
recorder can add ratings at once) and replaces the file atomically (tmp, fsync, rename, fsync of the
directory): a crash leaves the old list or the new one, never half of either. Adding a rating that is
already stored, field for field, does nothing, so a retried submission or a re-imported download is safe.

The document the rating page downloads (and POSTs to `playroom rate serve`):

    {"format": "playroom-ratings", "format_version": 1, "batch_id": str, "source_dir": str,
     "ratings": [{"session_id", "episode_id", "role", "success", "success_step", "rater", "time_unix_s"}]}
"""

from __future__ import annotations

import fcntl
import math
import os
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from recordings import schema
from recordings.protocol import ProtocolError, Rating, from_json_dict, to_json_dict

RATINGS_FORMAT = "playroom-ratings"
RATINGS_FORMAT_VERSION = 1
MAX_RATINGS_PER_DOCUMENT = 10_000
"""More than any one batch needs; a bound so a hostile document cannot make us write without end."""
MAX_RATER_CHARS = 100


class RatingError(ValueError):
    """A ratings document or rating is malformed; the text names the field and what is allowed."""


def ratings_document(ratings: Iterable[Rating], batch_id: str = "", source_dir: str = "") -> dict[str, Any]:
    """Returns the JSON-ready ratings document holding `ratings`."""
    return {
        "format": RATINGS_FORMAT,
        "format_version": RATINGS_FORMAT_VERSION,
        "batch_id": batch_id,
        "source_dir": source_dir,
        "ratings": [to_json_dict(r) for r in ratings],
    }


def parse_ratings_document(value: Any) -> list[Rating]:
    """Returns the ratings of a parsed ratings document; raises RatingError naming the first bad field.

    Checks the fields each rating carries on its own (types, role, rater, time, a success step only on a
    success); `SessionIndex.check` then checks them against the recordings.
    """
    if not isinstance(value, dict):
        raise RatingError(f"document: expected a JSON object, got {type(value).__name__}")
    if value.get("format") != RATINGS_FORMAT:
        raise RatingError(f"format: expected {RATINGS_FORMAT!r}, got {value.get('format')!r:.60}")
    if value.get("format_version") != RATINGS_FORMAT_VERSION:
        raise RatingError(
            f"format_version: this build reads {RATINGS_FORMAT_VERSION}, got {value.get('format_version')!r:.20}"
        )
    for name in ("batch_id", "source_dir"):
        if not isinstance(value.get(name, ""), str):
            raise RatingError(f"{name}: expected a string, got {value.get(name)!r:.60}")
    items = value.get("ratings")
    if not isinstance(items, list):
        raise RatingError(f"ratings: expected a list, got {type(items).__name__}")
    if len(items) > MAX_RATINGS_PER_DOCUMENT:
        raise RatingError(f"ratings: at most {MAX_RATINGS_PER_DOCUMENT} per document, got {len(items)}")
    return [parse_rating(item, f"ratings[{i}]") for i, item in enumerate(items)]


def parse_rating(value: Any, path: str = "rating") -> Rating:
    """Returns one rating from its JSON form; raises RatingError naming `path` and the bad field."""
    try:
        rating = from_json_dict(Rating, value)
    except ProtocolError as exc:
        raise RatingError(f"{path}: {exc}") from exc
    if not rating.session_id:
        raise RatingError(f"{path}.session_id: expected the session id, got ''")
    if rating.episode_id < 0:
        raise RatingError(f"{path}.episode_id: expected an int >= 0, got {rating.episode_id}")
    if not rating.rater.strip() or len(rating.rater) > MAX_RATER_CHARS:
        raise RatingError(
            f"{path}.rater: expected a rater id of 1..{MAX_RATER_CHARS} characters, got {rating.rater!r:.60}"
        )
    if not rating.rater.isprintable():
        raise RatingError(f"{path}.rater: control characters are not allowed, got {rating.rater!r:.60}")
    if not (math.isfinite(rating.time_unix_s) and rating.time_unix_s > 0):
        raise RatingError(
            f"{path}.time_unix_s: expected seconds since the Unix epoch, got {rating.time_unix_s}"
        )
    if not rating.success and rating.success_step is not None:
        raise RatingError(
            f"{path}.success_step: must be null when success is false, got {rating.success_step}"
        )
    return rating


class SessionIndex:
    """The sessions under a directory by session id: where a rating goes and whether its episode exists."""

    def __init__(self, root: str | Path) -> None:
        from recordings.reader import iter_sessions

        self.root = Path(root)
        self.sessions: dict[str, Path] = {}
        for session in iter_sessions(self.root):
            if session.session_id is None:
                continue  # no readable index: `playroom recordings check` reports it
            if session.session_id in self.sessions:
                raise ValueError(
                    f"session_id: {session.session_id!r} is in both {self.sessions[session.session_id]} and "
                    f"{session.root}; ratings could not say which one they belong to"
                )
            self.sessions[session.session_id] = session.root
        self._num_steps: dict[tuple[str, int], int] = {}

    def episode_dir(self, session_id: str, episode_id: int) -> Path:
        """Returns the directory of a finished episode; raises RatingError naming what is unknown."""
        if session_id not in self.sessions:
            known = sorted(self.sessions)[:10]
            raise RatingError(
                f"session_id: {session_id!r:.80} is not a session under {self.root}; known: {known}"
            )
        return self.sessions[session_id] / schema.episode_dir_name(episode_id)

    def num_steps(self, session_id: str, episode_id: int) -> int:
        """Returns the length of a finished episode; raises RatingError if there is no such episode."""
        key = (session_id, episode_id)
        if key not in self._num_steps:
            header = self.episode_dir(session_id, episode_id) / schema.EPISODE_HEADER
            try:
                self._num_steps[key] = int(schema.load_json(header, schema.EPISODE_FORMAT)["num_steps"])
            except (schema.FormatError, KeyError, TypeError, ValueError) as exc:
                raise RatingError(
                    f"episode_id: {episode_id} is not a readable finished episode of session {session_id!r}: {exc}"
                ) from exc
        return self._num_steps[key]

    def check(self, ratings: list[Rating]) -> None:
        """Raises RatingError naming the first rating whose session, episode or success step is not there."""
        for i, rating in enumerate(ratings):
            try:
                num_steps = self.num_steps(rating.session_id, rating.episode_id)
            except RatingError as exc:
                raise RatingError(f"ratings[{i}].{exc}") from exc
            step = rating.success_step
            if step is not None and not 0 <= step < num_steps:
                raise RatingError(
                    f"ratings[{i}].success_step: expected an episode step in 0..{num_steps - 1}, got {step}"
                )

    def store(self, ratings: list[Rating]) -> tuple[int, int]:
        """Checks then stores `ratings` in their episodes; returns (stored, already present).

        Nothing is written unless every rating passes `check`.
        """
        self.check(ratings)
        by_episode: dict[tuple[str, int], list[Rating]] = {}
        for rating in ratings:
            by_episode.setdefault((rating.session_id, rating.episode_id), []).append(rating)
        stored = 0
        for (session_id, episode_id), group in by_episode.items():
            stored += add_ratings(self.episode_dir(session_id, episode_id), group)
        return stored, len(ratings) - stored


@contextmanager
def _locked(directory: Path) -> Iterator[None]:
    fd = os.open(directory, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # closing releases the lock


def add_ratings(episode_dir: str | Path, ratings: Iterable[Rating]) -> int:
    """Adds ratings to a finished episode's ratings.json (locked, atomic); returns how many were new."""
    directory = Path(episode_dir)
    if not (directory / schema.EPISODE_HEADER).exists():
        raise RatingError(f"episode_id: {directory} is not a finished episode")
    with _locked(directory):
        path = directory / schema.RATINGS
        stored = schema.load_json(path)["ratings"] if path.exists() else []
        new = 0
        for rating in ratings:
            record = to_json_dict(rating)
            if record not in stored:
                stored.append(record)
                new += 1
        if new:
            schema.write_atomic(path, schema.dump_json({"ratings": stored}))
    return new


def read_ratings(episode_dir: str | Path, session_id: str) -> list[Rating]:
    """Returns the ratings stored in a finished episode; raises FormatError naming a malformed file.

    Ratings written before ratings carried a role and a session id are solver ratings of `session_id`.
    """
    path = Path(episode_dir) / schema.RATINGS
    if not path.exists():
        return []
    try:
        records = schema.load_json(path)["ratings"]
        return [from_json_dict(Rating, {"role": "solver", "session_id": session_id} | r) for r in records]
    except (KeyError, TypeError, ProtocolError) as exc:
        raise schema.FormatError(f"{path}: {exc}") from exc


@dataclass(frozen=True)
class ImportReport:
    """What `import_ratings` did."""

    stored: int
    """Ratings added to episodes."""
    duplicates: int
    """Ratings that were already stored (a re-import, or the page both posted and downloaded them)."""


def import_ratings(document: Any, into: str | Path) -> ImportReport:
    """Validates a parsed ratings document against the sessions under `into`, then stores every rating."""
    ratings = parse_ratings_document(document)
    stored, duplicates = SessionIndex(into).store(ratings)
    return ImportReport(stored, duplicates)
