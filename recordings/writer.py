"""The streaming session writer: episodes as durable chunks, each episode finished atomically.

Durability contract: every chunk (at most `chunk_steps` steps or `max_chunk_s` seconds of steps) is written
to a temporary file, fsynced and renamed, so a SIGKILL loses at most the chunk being filled and the chunks
still queued for encoding (`max_pending_chunks`). An episode is finished by writing its header into the
`.partial` directory and renaming the directory; the session index is replaced last. `repair_session`
(recordings.check) finishes episodes a crash cut off.
"""

from __future__ import annotations

import copy
import json
import os
import queue
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import pyarrow as pa

from recordings import schema
from recordings.chunks import codec_to_json, raw_chunk_table, write_chunk
from recordings.codec import CodecConfig
from recordings.encoder_process import write_frame
from recordings.protocol import (
    PROTOCOL_VERSION,
    EpisodeEnd,
    EpisodeStart,
    Message,
    ProtocolError,
    Rating,
    Step,
    TaskCheck,
    Utterance,
    from_json_dict,
    to_json_dict,
)
from recordings.ratings import add_ratings

ENCODERS = ("process", "thread", "inline")


@dataclass(frozen=True)
class WriterConfig:
    """How a session is written."""

    chunk_steps: int = 15
    """Steps per durable chunk (0.5 s at the 30 Hz recording rate). A crash loses the chunk being filled and
    the one being encoded: at most 2 x 15 steps, the last second."""
    max_chunk_s: float = 0.5
    """A chunk is also flushed once its first step is this many wall-clock seconds old (slow or paused sims)."""
    codec: CodecConfig = field(default_factory=CodecConfig)
    """How camera frames are compressed."""
    encoder: str = "process"
    """Where chunks are encoded and written: "process" (a child process, so PyAV's hold on the GIL never
    stalls the caller), "thread" (a background thread of this process) or "inline" (in `add_step`)."""
    max_pending_chunks: int = 1
    """Chunks that may wait for the background thread before `add_step` blocks; bounds memory and loss."""

    def __post_init__(self) -> None:
        if self.chunk_steps < 1:
            raise ValueError(f"WriterConfig.chunk_steps: expected >= 1, got {self.chunk_steps}")
        if self.max_chunk_s <= 0:
            raise ValueError(f"WriterConfig.max_chunk_s: expected > 0, got {self.max_chunk_s}")
        if self.encoder not in ENCODERS:
            raise ValueError(f"WriterConfig.encoder: expected one of {ENCODERS}, got {self.encoder!r}")
        if self.max_pending_chunks < 1:
            raise ValueError(f"WriterConfig.max_pending_chunks: expected >= 1, got {self.max_pending_chunks}")


class _EncoderProcess:
    """A child process that encodes and writes chunks (see recordings.encoder_process)."""

    def __init__(self) -> None:
        self._process = subprocess.Popen(
            [sys.executable, "-m", "recordings.encoder_process", str(os.getpid())],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
        )
        # Wait out the child's imports here, not in the first add_step that flushes a chunk.
        if self._process.stdout.readline() != b"ready\n":
            raise RuntimeError(f"the encoder process failed to start (exit code {self._process.wait()})")

    @property
    def pid(self) -> int:
        return self._process.pid

    def write_chunk(
        self, partial_dir: Path, index: int, start: EpisodeStart, steps: list[Step], codec: CodecConfig
    ) -> dict:
        table = raw_chunk_table(start, steps)
        sink = pa.BufferOutputStream()
        with pa.ipc.new_stream(sink, table.schema) as stream:
            stream.write_table(table)
        control = {
            "dir": str(partial_dir),
            "index": index,
            "start": to_json_dict(start),
            "codec": codec_to_json(codec),
        }
        try:
            write_frame(self._process.stdin, json.dumps(control).encode())
            write_frame(self._process.stdin, sink.getvalue().to_pybytes())
            self._process.stdin.flush()
            line = self._process.stdout.readline()
        except (BrokenPipeError, OSError) as exc:
            raise RuntimeError(f"the encoder process died (exit code {self._process.poll()})") from exc
        if not line:
            raise RuntimeError(f"the encoder process died (exit code {self._process.wait()})")
        reply = json.loads(line)
        if "error" in reply:
            raise RuntimeError(
                f"the encoder process failed on {partial_dir / schema.chunk_file_name(index)}: "
                f"{reply['error']}"
            )
        return reply["ok"]

    def close(self) -> None:
        self._process.stdin.close()
        self._process.wait()
        self._process.stdout.close()


class _Worker:
    """Runs jobs in order on one background thread; re-raises its first failure in the caller."""

    def __init__(self, max_pending: int) -> None:
        self._jobs: queue.Queue = queue.Queue()
        # Counts the job being run too (a Queue's maxsize would not), so at most `max_pending` chunks are
        # in memory and not yet durable.
        self._slots = threading.BoundedSemaphore(max_pending)
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="recordings-writer", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while True:
            job = self._jobs.get()
            try:
                if job is None:
                    return
                if self._error is None:
                    job()
            except BaseException as exc:  # noqa: BLE001 - handed to the caller by raise_error()
                self._error = exc
            finally:
                if job is not None:
                    self._slots.release()
                self._jobs.task_done()

    def submit(self, job: Callable[[], None]) -> None:
        self.raise_error()
        self._slots.acquire()
        self._jobs.put(job)

    def drain(self) -> None:
        self._jobs.join()
        self.raise_error()

    def raise_error(self) -> None:
        if self._error is not None:
            raise RuntimeError(f"the recordings writer thread failed: {self._error}") from self._error

    def close(self) -> None:
        self._jobs.put(None)
        self._thread.join()


class EpisodeWriter:
    """Writes one episode: `add_step` for each step, then `end`."""

    def __init__(self, session: SessionWriter, start: EpisodeStart) -> None:
        self._session = session
        self._config = session.config
        self.start = start
        self.final_dir = session.root / schema.episode_dir_name(start.episode_id)
        self.partial_dir = self.final_dir.with_name(self.final_dir.name + schema.PARTIAL_SUFFIX)
        if self.final_dir.exists() or self.partial_dir.exists():
            raise FileExistsError(
                f"{self.final_dir}: episode {start.episode_id} already exists; use a new episode_id"
            )
        self.partial_dir.mkdir()
        schema.fsync_dir(session.root)
        header = {
            "format": schema.EPISODE_FORMAT,
            "format_version": schema.FORMAT_VERSION,
            "protocol_version": PROTOCOL_VERSION,
            "start": to_json_dict(start),
            "codec": codec_to_json(self._config.codec),
        }
        schema.write_atomic(self.partial_dir / schema.START_HEADER, schema.dump_json(header))
        self._buffer: list[Step] = []
        self._buffer_t0 = 0.0
        self._chunks: list[dict] = []
        self._submitted = 0
        self._next_step = 0
        self._done = False

    def add_step(self, step: Step) -> None:
        """Appends the next step; its frames must hold every camera of the EpisodeStart."""
        if self._done:
            raise RuntimeError(f"episode {self.start.episode_id}: add_step after end()")
        self._validate(step)
        # Copy: the caller (the simulator) may reuse its arrays for the next step. The step was validated
        # when it was built and by _validate, so the copy skips Step's checks.
        step = copy.copy(step)
        object.__setattr__(step, "qpos", step.qpos.copy())
        object.__setattr__(step, "qvel", step.qvel.copy())
        object.__setattr__(
            step, "frames", {camera: step.frames[camera].copy() for camera in self.start.cameras}
        )
        if not self._buffer:
            self._buffer_t0 = time.monotonic()
        self._buffer.append(step)
        self._next_step += 1
        if (
            len(self._buffer) >= self._config.chunk_steps
            or time.monotonic() - self._buffer_t0 >= self._config.max_chunk_s
        ):
            self._flush()

    def _validate(self, step: Step) -> None:
        start = self.start
        if step.episode_id != start.episode_id:
            raise ProtocolError(f"Step.episode_id: expected {start.episode_id}, got {step.episode_id}")
        if step.step != self._next_step:
            raise ProtocolError(
                f"Step.step: expected {self._next_step} (steps are consecutive), got {step.step}"
            )
        if step.qpos.shape != (start.nq,) or step.qvel.shape != (start.nv,):
            raise ProtocolError(
                f"Step.qpos/qvel: expected shapes ({start.nq},)/({start.nv},) from EpisodeStart, got "
                f"{step.qpos.shape}/{step.qvel.shape}"
            )
        if set(step.frames) != set(start.cameras):
            raise ProtocolError(f"Step.frames: expected cameras {start.cameras}, got {tuple(step.frames)}")
        shape = (start.frame_height, start.frame_width, 3)
        for camera, frame in step.frames.items():
            if frame.shape != shape:
                raise ProtocolError(f"Step.frames[{camera!r}]: expected shape {shape}, got {frame.shape}")

    def _flush(self) -> None:
        if not self._buffer:
            return
        steps, self._buffer = self._buffer, []
        index = self._submitted
        self._submitted += 1
        args = (self.partial_dir, index, self.start, steps, self._config.codec)

        encoder = self._session._encoder

        def job() -> None:
            # One worker thread runs jobs in order, so chunks are appended in index order.
            self._chunks.append(encoder.write_chunk(*args) if encoder else write_chunk(*args))

        self._session._run(job)

    def end(self, end: EpisodeEnd) -> Path:
        """Finishes the episode atomically and adds it to the session index; returns its directory."""
        if self._done:
            raise RuntimeError(f"episode {self.start.episode_id}: end() called twice")
        if end.episode_id != self.start.episode_id:
            raise ProtocolError(
                f"EpisodeEnd.episode_id: expected {self.start.episode_id}, got {end.episode_id}"
            )
        if end.num_steps != self._next_step:
            raise ProtocolError(
                f"EpisodeEnd.num_steps: expected {self._next_step} (steps written), got {end.num_steps}"
            )
        self._flush()
        self._session._drain()
        self._done = True
        finish_episode(self.partial_dir, self.final_dir, self.start, end, self._chunks, self._config.codec)
        self._session._episode_finished(self.start.episode_id, end)
        return self.final_dir


def finish_episode(
    partial_dir: Path,
    final_dir: Path,
    start: EpisodeStart,
    end: EpisodeEnd,
    chunks: list[dict],
    codec: CodecConfig | dict,
    repaired: bool = False,
) -> None:
    """Writes the episode header into `partial_dir` and renames it to `final_dir`, durably."""
    header = {
        "format": schema.EPISODE_FORMAT,
        "format_version": schema.FORMAT_VERSION,
        "protocol_version": PROTOCOL_VERSION,
        "start": to_json_dict(start),
        "end": to_json_dict(end),
        "codec": codec if isinstance(codec, dict) else codec_to_json(codec),
        "num_steps": sum(c["num_steps"] for c in chunks),
        "chunks": chunks,
        "repaired": repaired,
    }
    schema.write_atomic(partial_dir / schema.EPISODE_HEADER, schema.dump_json(header))
    partial_dir.rename(final_dir)
    schema.fsync_dir(final_dir.parent)


def write_index(root: Path, session_id: str, entries: list[dict]) -> None:
    """Replaces the session index atomically."""
    index = {
        "format": schema.SESSION_FORMAT,
        "format_version": schema.FORMAT_VERSION,
        "protocol_version": PROTOCOL_VERSION,
        "session_id": session_id,
        "episodes": sorted(entries, key=lambda e: e["episode_id"]),
    }
    schema.write_atomic(root / schema.SESSION_INDEX, schema.dump_json(index))


def index_entry(episode_id: int, end: EpisodeEnd) -> dict:
    """Returns a session index entry."""
    return {
        "episode_id": episode_id,
        "dir": schema.episode_dir_name(episode_id),
        "num_steps": end.num_steps,
        "reason": end.reason,
    }


class SessionWriter:
    """Writes a session directory, creating it or appending to an existing one.

    Usage::

        with SessionWriter(root, "s0") as session:
            episode = session.start_episode(start)   # EpisodeStart
            for step in steps:
                episode.add_step(step)               # Step with frames of every camera
            episode.end(end)                         # EpisodeEnd
            session.add_rating(rating)               # any time later

    Or feed it the live message stream: `session.write(protocol.decode(payload))`.
    """

    def __init__(self, root: str | Path, session_id: str, config: WriterConfig | None = None) -> None:
        self.root = Path(root)
        self.session_id = session_id
        self.config = config or WriterConfig()
        self.root.mkdir(parents=True, exist_ok=True)
        index_path = self.root / schema.SESSION_INDEX
        self._entries: list[dict] = []
        if index_path.exists():
            index = schema.load_json(index_path, schema.SESSION_FORMAT)
            if index.get("session_id") != session_id:
                raise ValueError(
                    f"{index_path}: holds session {index.get('session_id')!r}, not {session_id!r}; "
                    "pick another directory or the same session id"
                )
            self._entries = list(index["episodes"])
        else:
            write_index(self.root, session_id, [])
        self._worker = _Worker(self.config.max_pending_chunks) if self.config.encoder != "inline" else None
        self._encoder = _EncoderProcess() if self.config.encoder == "process" else None
        self._episode: EpisodeWriter | None = None

    def start_episode(self, start: EpisodeStart) -> EpisodeWriter:
        """Begins an episode; the previous one must have ended."""
        if start.session_id != self.session_id:
            raise ProtocolError(
                f"EpisodeStart.session_id: expected {self.session_id!r}, got {start.session_id!r}"
            )
        if self._episode is not None:
            raise RuntimeError(f"episode {self._episode.start.episode_id} has not ended; call end() first")
        self._episode = EpisodeWriter(self, start)
        return self._episode

    def add_rating(self, rating: Rating) -> None:
        """Stores a rating of a finished episode (`recordings.ratings.add_ratings`: locked, atomic)."""
        directory = self.root / schema.episode_dir_name(rating.episode_id)
        if not (directory / schema.EPISODE_HEADER).exists():
            raise ValueError(
                f"Rating.episode_id: episode {rating.episode_id} is not a finished episode of {self.root}"
            )
        if rating.session_id not in ("", self.session_id):
            raise ProtocolError(f"Rating.session_id: expected {self.session_id!r}, got {rating.session_id!r}")
        add_ratings(directory, [replace(rating, session_id=self.session_id)])

    def write(self, message: Message) -> None:
        """Records one live protocol message (the recorder's entry point)."""
        if isinstance(message, EpisodeStart):
            self.start_episode(message)
        elif isinstance(message, Step):
            self._current("Step").add_step(message)
        elif isinstance(message, EpisodeEnd):
            self._current("EpisodeEnd").end(message)
        elif isinstance(message, Rating):
            self.add_rating(message)
        elif isinstance(message, Utterance | TaskCheck):
            # Both live in the per-step table: Step.avatars[speaker].say and Step.task_check.
            pass
        else:
            raise ProtocolError(f"message: a recorder does not store {type(message).__name__}")

    def _current(self, what: str) -> EpisodeWriter:
        if self._episode is None:
            raise ProtocolError(f"{what}: received outside an episode (no EpisodeStart before it)")
        return self._episode

    def _run(self, job: Callable[[], None]) -> None:
        if self._worker is None:
            job()
        else:
            self._worker.submit(job)

    def _drain(self) -> None:
        if self._worker is not None:
            self._worker.drain()

    def _episode_finished(self, episode_id: int, end: EpisodeEnd) -> None:
        self._entries = [e for e in self._entries if e["episode_id"] != episode_id] + [
            index_entry(episode_id, end)
        ]
        write_index(self.root, self.session_id, self._entries)
        self._episode = None

    def close(self) -> None:
        """Stops the background thread; an episode not ended stays `.partial` for `repair`."""
        try:
            if self._worker is not None:
                self._drain()
        finally:
            if self._worker is not None:
                self._worker.close()
                self._worker = None
            if self._encoder is not None:
                self._encoder.close()
                self._encoder = None

    @property
    def encoder_pid(self) -> int | None:
        """The encoder child process's id (None without one), for supervisors and tests."""
        return self._encoder.pid if self._encoder else None

    def __enter__(self) -> SessionWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def load_start(partial_or_final_dir: Path) -> tuple[EpisodeStart, dict]:
    """Returns the EpisodeStart and codec settings from an episode's start.json or episode.json."""
    path = partial_or_final_dir / schema.EPISODE_HEADER
    if not path.exists():
        path = partial_or_final_dir / schema.START_HEADER
    header = schema.load_json(path, schema.EPISODE_FORMAT)
    try:
        return from_json_dict(EpisodeStart, header["start"]), header["codec"]
    except (KeyError, ProtocolError) as exc:
        raise schema.FormatError(f"{path}: start: {exc}") from exc
