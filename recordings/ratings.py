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
    success); `recordings.rating_import.SessionIndex.check` then checks them against the recordings.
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
