"""Reading sessions: iterate episodes, random access to steps and frames, corrupt episodes skipped."""

from __future__ import annotations

import hashlib
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

from recordings import schema
from recordings.codec import decode_chunk
from recordings.protocol import EpisodeEnd, EpisodeStart, ProtocolError, Rating, Step, from_json_dict
from recordings.ratings import read_ratings
from recordings.schema import FormatError


@dataclass(frozen=True)
class Problem:
    """Something wrong in a session, and the file it is in."""

    path: Path
    """The bad file or directory."""
    message: str
    """What is wrong and, where possible, how to fix it."""

    def __str__(self) -> str:
        return f"{self.path}: {self.message}"


def read_chunk_table(path: Path, expected: pa.Schema, first_step: int, sha256: str | None = None) -> pa.Table:
    """Returns a chunk's table after checking its checksum, schema and step numbers; raises FormatError."""
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise FormatError(f"{path}: cannot be read ({exc})") from exc
    if sha256 is not None and hashlib.sha256(data).hexdigest() != sha256:
        raise FormatError(f"{path}: SHA-256 differs from episode.json: the file is corrupt")
    try:
        table = pa.ipc.open_file(pa.BufferReader(data)).read_all()
    except (pa.ArrowInvalid, OSError) as exc:
        raise FormatError(f"{path}: not a readable Arrow IPC file ({exc})") from exc
    if not table.schema.equals(expected, check_metadata=False):
        raise FormatError(
            f"{path}: schema differs from the one episode.json implies:\n{table.schema}\nexpected\n{expected}"
        )
    for name in table.column_names:
        if name.startswith("frame."):
            column = table.column(name)
            if column.null_count or (len(column) and pc.min(pc.binary_length(column)).as_py() == 0):
                raise FormatError(
                    f"{path}: {name}: a step has no frame (frame count differs from step count)"
                )
    steps = table.column("step").to_numpy()
    if not np.array_equal(steps, np.arange(first_step, first_step + len(steps))):
        raise FormatError(f"{path}: steps are not consecutive from {first_step}: {steps[:5]}...")
    return table


class EpisodeReader:
    """One finished episode: its header, per-step table and frames, read lazily chunk by chunk."""

    def __init__(self, directory: str | Path) -> None:
        self.path = Path(directory)
        header_path = self.path / schema.EPISODE_HEADER
        header = schema.load_json(header_path, schema.EPISODE_FORMAT)
        try:
            self.start: EpisodeStart = from_json_dict(EpisodeStart, header["start"])
            self.end: EpisodeEnd = from_json_dict(EpisodeEnd, header["end"])
            self.codec: str = header["codec"]["name"]
            self.chunks: list[dict] = list(header["chunks"])
            self.num_steps: int = int(header["num_steps"])
            self.repaired: bool = bool(header.get("repaired", False))
        except (KeyError, TypeError, ProtocolError) as exc:
            raise FormatError(f"{header_path}: {exc}") from exc
        first = 0
        for i, chunk in enumerate(self.chunks):
            if chunk.get("first_step") != first or not isinstance(chunk.get("num_steps"), int):
                raise FormatError(f"{header_path}: chunks[{i}]: expected first_step {first}, got {chunk}")
            first += chunk["num_steps"]
        if first != self.num_steps or self.end.num_steps != self.num_steps:
            raise FormatError(
                f"{header_path}: chunks hold {first} steps, num_steps says {self.num_steps}, "
                f"end.num_steps {self.end.num_steps}"
            )
        self._starts = np.array([c["first_step"] for c in self.chunks], np.int64)
        self._cache: dict[int, pa.Table] = {}

    def __len__(self) -> int:
        return self.num_steps

    @cached_property
    def schema(self) -> pa.Schema:
        """The Arrow schema of this episode's per-step table."""
        return schema.step_schema(self.start)

    @property
    def ratings(self) -> list[Rating]:
        """The ratings given to this episode so far (both roles; see `Rating.role`)."""
        return read_ratings(self.path, self.start.session_id)

    def chunk_table(self, index: int) -> pa.Table:
        """Returns chunk `index`'s table (checked, cached: the last two chunks read)."""
        if index not in self._cache:
            chunk = self.chunks[index]
            table = read_chunk_table(
                self.path / chunk["file"], self.schema, chunk["first_step"], chunk.get("sha256")
            )
            if table.num_rows != chunk["num_steps"]:
                raise FormatError(
                    f"{self.path / chunk['file']}: {table.num_rows} rows, episode.json says "
                    f"{chunk['num_steps']}"
                )
            if len(self._cache) >= 2:
                self._cache.pop(next(iter(self._cache)))
            self._cache[index] = table
        return self._cache[index]

    def _locate(self, step: int) -> tuple[int, int]:
        if not 0 <= step < self.num_steps:
            raise IndexError(f"step: expected 0..{self.num_steps - 1}, got {step}")
        index = int(np.searchsorted(self._starts, step, side="right") - 1)
        return index, step - int(self._starts[index])

    def table(self, columns: list[str] | None = None) -> pa.Table:
        """Returns the whole per-step table (by default without the frame columns)."""
        if columns is None:
            columns = [n for n in self.schema.names if not n.startswith("frame.")]
        tables = [self.chunk_table(i).select(columns) for i in range(len(self.chunks))]
        return pa.concat_tables(tables) if tables else self.schema.empty_table().select(columns)

    def frame(self, camera: str, step: int) -> np.ndarray:
        """Returns uint8 (H, W, 3): `camera`'s frame at `step`."""
        index, row = self._locate(step)
        return self._decode(camera, index, row + 1)[row]

    def frames(self, camera: str) -> np.ndarray:
        """Returns uint8 (num_steps, H, W, 3): every frame of `camera`."""
        out = np.empty((self.num_steps, self.start.frame_height, self.start.frame_width, 3), np.uint8)
        for index, chunk in enumerate(self.chunks):
            first = chunk["first_step"]
            out[first : first + chunk["num_steps"]] = self._decode(camera, index, None)
        return out

    def _decode(self, camera: str, index: int, count: int | None) -> np.ndarray:
        if camera not in self.start.cameras:
            raise KeyError(f"camera: expected one of {self.start.cameras}, got {camera!r}")
        packets = self.chunk_table(index).column(f"frame.{camera}").to_pylist()
        try:
            return decode_chunk(self.codec, packets, self.start.frame_height, self.start.frame_width, count)
        except ValueError as exc:
            raise FormatError(f"{self.path / self.chunks[index]['file']}: frame.{camera}: {exc}") from exc

    def step(self, step: int) -> Step:
        """Returns step `step` as the protocol message, frames decoded."""
        index, row = self._locate(step)
        table = self.chunk_table(index).slice(row, 1)
        frames = {
            camera: self._decode(camera, index, row + 1)[row : row + 1] for camera in self.start.cameras
        }
        return schema.table_to_steps(self.start, table, frames)[0]

    def __iter__(self) -> Iterator[Step]:
        """Yields every step, decoding each chunk once."""
        for index in range(len(self.chunks)):
            frames = {camera: self._decode(camera, index, None) for camera in self.start.cameras}
            yield from schema.table_to_steps(self.start, self.chunk_table(index), frames)

    def verify(self, decode_frames: bool = False) -> None:
        """Checks every chunk (checksum, schema, steps; optionally that frames decode); raises FormatError."""
        for index in range(len(self.chunks)):
            self.chunk_table(index)
            if decode_frames:
                for camera in self.start.cameras:
                    self._decode(camera, index, None)
        self.ratings  # noqa: B018 - parsing is the check


class SessionReader:
    """A session directory: its finished episodes, with corrupt ones skipped and listed in `problems`."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.problems: list[Problem] = []
        index_path = self.root / schema.SESSION_INDEX
        self.session_id: str | None = None
        try:
            index = schema.load_json(index_path, schema.SESSION_FORMAT)
            self.session_id = index["session_id"]
        except (FormatError, KeyError) as exc:
            self.problems.append(Problem(index_path, f"{exc}; run `playroom recordings repair {self.root}`"))
        # Directories, not the index, are the truth: the index may lag one episode after a crash.
        self.episode_dirs = sorted(
            p
            for p in self.root.glob("episode-*")
            if p.is_dir() and not p.name.endswith(schema.PARTIAL_SUFFIX)
        )
        for partial in sorted(self.root.glob(f"episode-*{schema.PARTIAL_SUFFIX}")):
            self.problems.append(
                Problem(
                    partial, f"unfinished episode (a crash?); run `playroom recordings repair {self.root}`"
                )
            )

    def __iter__(self) -> Iterator[EpisodeReader]:
        """Yields each finished, verified episode; a corrupt one is skipped and added to `problems`."""
        for directory in self.episode_dirs:
            episode = self._open(directory)
            if episode is not None:
                yield episode

    def _open(self, directory: Path) -> EpisodeReader | None:
        try:
            episode = EpisodeReader(directory)
            episode.verify()
            return episode
        except FormatError as exc:
            self.problems.append(Problem(directory, str(exc)))
            return None

    def ratings(self) -> list[Rating]:
        """Returns every rating of every finished episode, in episode order (reads only the ratings files).

        Raises FormatError naming a malformed ratings file.
        """
        ratings: list[Rating] = []
        for directory in self.episode_dirs:
            ratings += read_ratings(directory, self.session_id or "")
        return ratings

    def episode(self, episode_id: int) -> EpisodeReader:
        """Returns episode `episode_id`; raises FormatError if it is corrupt, KeyError if absent."""
        directory = self.root / schema.episode_dir_name(episode_id)
        if not directory.is_dir():
            raise KeyError(f"episode_id: {episode_id} is not a finished episode in {self.root}")
        return EpisodeReader(directory)


def iter_sessions(root: str | Path) -> Iterator[SessionReader]:
    """Yields every session under `root` (a session directory or a directory of sessions)."""
    root = Path(root)
    if (root / schema.SESSION_INDEX).exists() or schema.episode_dirs(root):
        yield SessionReader(root)
        return
    for child in sorted(root.iterdir()):
        if child.is_dir() and ((child / schema.SESSION_INDEX).exists() or schema.episode_dirs(child)):
            yield SessionReader(child)
