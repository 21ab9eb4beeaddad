"""`Recorder`: a session's recording written on its own thread, so the 30 Hz stepper never waits on a disk.

Finishing an episode drains the writer's encoder and fsyncs its header and the session index (tens of
milliseconds); starting one writes and fsyncs a header. On the shared stepper thread that stalled every
session; here the stepper only queues messages (`start_episode`, `add_step`, `end_episode`) and this thread
hands them to the `SessionWriter` in order. The queued `Step`s own their arrays (`step_message` copies
qpos/qvel and every rendered frame is a fresh array), so nothing changes under the writer.

A failure of the writer (a full disk) is logged and ends the session's recording (the writer's errors are
sticky); the session plays on, and what was finished before stays intact. A SIGKILL loses what the queue held (normally nothing: the thread keeps
up) plus what the writer's durability contract allows; `playroom recordings repair` finishes the rest.
"""

from __future__ import annotations

import logging
import queue
import threading
from pathlib import Path

from recordings import protocol, schema
from recordings.writer import SessionWriter

log = logging.getLogger("agent_server")


class Recorder:
    """Writes one session's episodes through a `SessionWriter` on a background thread."""

    def __init__(self, writer: SessionWriter, name: str = "recorder") -> None:
        self.writer = writer
        self.failed = False
        """Whether the writer failed (nothing more is recorded)."""
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._episode = None
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def start_episode(self, start: protocol.EpisodeStart) -> None:
        """Queues the start of an episode (the previous one must have been ended)."""
        self._queue.put(("start", start))

    def add_step(self, step: protocol.Step) -> None:
        """Queues one step of the current episode."""
        self._queue.put(("step", step))

    def end_episode(self, end: protocol.EpisodeEnd) -> Path:
        """Queues the end of the current episode; returns the directory it will be saved in."""
        self._queue.put(("end", end))
        return self.writer.root / schema.episode_dir_name(end.episode_id)

    def close(self, timeout_s: float = 120.0) -> None:
        """Writes everything queued, then closes the writer (an unended episode stays `.partial`)."""
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join(timeout_s)
            if self._thread.is_alive():
                log.error(
                    "recorder of %s: still writing after %.0f s; leaving it", self.writer.root, timeout_s
                )

    def _run(self) -> None:
        try:
            while (item := self._queue.get()) is not None:
                kind, message = item
                if self.failed:
                    continue
                try:
                    self._write(kind, message)
                except Exception:  # the disk failed: lose the rest of the recording, not the session
                    self.failed = True
                    log.exception("recording %s: %s failed; nothing more is recorded", self.writer.root, kind)
        finally:
            try:
                self.writer.close()
            except Exception:
                log.exception("recording %s: closing the writer failed", self.writer.root)

    def _write(self, kind: str, message) -> None:
        if kind == "start":
            self._episode = self.writer.start_episode(message)
        elif self._episode is None:
            return
        elif kind == "step":
            self._episode.add_step(message)
        else:
            episode, self._episode = self._episode, None
            episode.end(message)
