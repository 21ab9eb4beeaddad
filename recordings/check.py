"""The session checker and repairer behind `playroom recordings check` and `playroom recordings repair`.

Episode ids are numbered in one of two ways, and the gap checks accept both: from 0 within each session
(`playroom serve --record`), or across the sessions of one run (`playroom generate` writes episodes 0-24
into session-0000, 25-49 into session-0001, ...). `check_session` finds the holes between a session's first
and last id; `check_numbering` finds, over the sessions of one directory, the ids missing before them.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

from recordings import schema
from recordings.protocol import EpisodeEnd
from recordings.reader import EpisodeReader, Problem, read_chunk_table
from recordings.schema import FormatError
from recordings.writer import finish_episode, index_entry, load_start, write_index


def check_session(root: str | Path, decode_frames: bool = False) -> list[Problem]:
    """Returns every problem in a session: index, versions, gaps, chunk files, frame and step counts."""
    root = Path(root)
    problems: list[Problem] = []
    index_path = root / schema.SESSION_INDEX
    indexed: dict[int, dict] = {}
    index_ok = True
    try:
        index = schema.load_json(index_path, schema.SESSION_FORMAT)
        for entry in index["episodes"]:
            indexed[int(entry["episode_id"])] = entry
    except (FormatError, KeyError, TypeError, ValueError) as exc:
        problems.append(Problem(index_path, f"{exc}; `playroom recordings repair` rebuilds it"))
        index_ok = False
    finished: dict[int, Path] = {}
    for partial in schema.partial_episode_dirs(root):
        problems.append(Problem(partial, "unfinished episode; `playroom recordings repair` finishes it"))
    for directory in schema.episode_dirs(root):
        try:
            episode = EpisodeReader(directory)
            episode.verify(decode_frames=decode_frames)
        except FormatError as exc:
            problems.append(Problem(directory, str(exc)))
            continue
        if directory.name != schema.episode_dir_name(episode.start.episode_id):
            problems.append(Problem(directory, f"holds episode_id {episode.start.episode_id}; name mismatch"))
        finished[episode.start.episode_id] = directory
        entry = indexed.get(episode.start.episode_id)
        if not index_ok:
            continue
        if entry is None:
            problems.append(
                Problem(index_path, f"episode {episode.start.episode_id} is missing from the index")
            )
        elif entry.get("num_steps") != episode.num_steps:
            problems.append(
                Problem(
                    index_path,
                    f"episode {episode.start.episode_id}: index says {entry.get('num_steps')} steps, "
                    f"the episode has {episode.num_steps}",
                )
            )
    for episode_id in sorted(set(indexed) - set(finished)):
        directory = root / schema.episode_dir_name(episode_id)
        if not directory.exists():
            problems.append(Problem(directory, "listed in the index but the directory is missing"))
    on_disk = episode_ids_on_disk(root)
    # From the session's first id, not from 0: a run's later sessions start where the one before ended.
    missing = sorted(set(range(min(on_disk), max(on_disk) + 1)) - on_disk) if on_disk else []
    if missing:
        problems.append(Problem(root, f"episode ids have gaps: {missing[:20]} are absent"))
    return problems


def episode_ids_on_disk(root: Path) -> set[int]:
    """Returns the ids of a session's episode directories, finished or partial."""
    return {
        int(d.name[len("episode-") :][:6])
        for d in schema.episode_dirs(root) + schema.partial_episode_dirs(root)
    }


def check_numbering(sessions: dict[Path, set[int]]) -> list[Problem]:
    """Returns the episodes missing before the sessions' first ids, given each session's ids on disk.

    Sessions whose ids overlap are numbered each from 0, so each must start at 0; sessions whose ids are
    disjoint are one run numbered across them (`playroom generate`), so together they must cover 0 to
    their last id. One session alone is numbered either way: only `check_session`'s gaps apply.
    """
    sessions = {root: ids for root, ids in sessions.items() if ids}
    if len(sessions) < 2:
        return []
    every = [i for ids in sessions.values() for i in ids]
    if len(every) != len(set(every)):  # per-session numbering
        return [
            Problem(
                root, f"episode ids start at {min(ids)}: episodes {list(range(min(ids)))[:20]} are absent"
            )
            for root, ids in sessions.items()
            if min(ids) > 0
        ]
    missing = sorted(set(range(max(every) + 1)) - set(every))
    if not missing:
        return []
    parent = next(iter(sessions)).parent
    return [
        Problem(
            parent,
            f"episode ids have gaps across its {len(sessions)} sessions (numbered across sessions, as "
            f"`playroom generate` writes them): {missing[:20]} are absent",
        )
    ]


@dataclass
class RepairReport:
    """What `repair_session` did."""

    finished: list[int] = field(default_factory=list)
    """Episodes recovered from `.partial` directories."""
    steps_recovered: dict[int, int] = field(default_factory=dict)
    """Steps kept per recovered episode."""
    set_aside: list[Path] = field(default_factory=list)
    """Files renamed to `*.corrupt` (kept, never deleted)."""
    unrecoverable: list[Problem] = field(default_factory=list)
    """Partial episodes without a readable start.json, left as they are."""


def repair_session(root: str | Path) -> RepairReport:
    """Finishes episodes a crash cut off (keeping every whole chunk) and rebuilds the session index."""
    root = Path(root)
    report = RepairReport()
    for partial in schema.partial_episode_dirs(root):
        if not (partial / schema.START_HEADER).exists() and all(
            p.suffix == ".tmp" for p in partial.iterdir()
        ):
            # Killed before start.json became durable: no step was written yet, so there is nothing to keep.
            for tmp in partial.iterdir():
                tmp.unlink()
            partial.rmdir()
            continue
        try:
            start, codec = load_start(partial)
        except FormatError as exc:
            report.unrecoverable.append(Problem(partial, str(exc)))
            continue
        for tmp in partial.glob("*.tmp"):  # a write the crash interrupted; never renamed, so never valid
            tmp.unlink()
        expected = schema.step_schema(start)
        chunks, first, index = [], 0, 0
        while (path := partial / schema.chunk_file_name(index)).exists():
            try:
                table = read_chunk_table(path, expected, first)
            except FormatError:
                break
            chunks.append(
                {
                    "file": path.name,
                    "first_step": first,
                    "num_steps": table.num_rows,
                    "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
                }
            )
            first += table.num_rows
            index += 1
        # Chunks after a bad one cannot be placed in the step sequence; keep them aside for inspection.
        for later in sorted(partial.glob("chunk-*.arrow")):
            if later.name not in {c["file"] for c in chunks}:
                aside = later.with_name(later.name + ".corrupt")
                later.rename(aside)
                report.set_aside.append(aside)
        end = EpisodeEnd(episode_id=start.episode_id, num_steps=first, reason="crashed")
        final = partial.with_name(schema.episode_dir_name(start.episode_id))
        finish_episode(partial, final, start, end, chunks, codec, repaired=True)
        report.finished.append(start.episode_id)
        report.steps_recovered[start.episode_id] = first
    rebuild_index(root)
    return report


def rebuild_index(root: Path) -> None:
    """Rewrites the session index from the readable finished episodes."""
    entries, session_id = [], None
    for directory in schema.episode_dirs(root):
        try:
            episode = EpisodeReader(directory)
        except FormatError:
            continue
        session_id = session_id or episode.start.session_id
        entries.append(index_entry(episode.start.episode_id, episode.end))
    if session_id is None:
        try:
            session_id = schema.load_json(root / schema.SESSION_INDEX)["session_id"]
        except (FormatError, KeyError):
            session_id = root.name
    write_index(root, session_id, entries)
