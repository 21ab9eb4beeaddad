"""Importing ratings into recordings: the sessions under a directory by id, each rating checked against its
episode, then stored (`recordings.ratings.add_ratings`: locked, atomic, idempotent).

Above both `recordings.reader` (which finds the sessions) and `recordings.ratings` (which reads and stores
an episode's ratings), so neither imports the other's caller.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from recordings import schema
from recordings.protocol import Rating
from recordings.ratings import RatingError, add_ratings, parse_ratings_document
from recordings.reader import iter_sessions


class SessionIndex:
    """The sessions under a directory by session id: where a rating goes and whether its episode exists."""

    def __init__(self, root: str | Path) -> None:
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
