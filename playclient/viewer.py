"""The Rerun viewer of a live session: a web viewer served locally (or the desktop viewer), and its layout.

Entities: `solver`, `setter`, `overhead` (frames: JPEG, or decoded RGB in the web viewer), `chat`
(utterances), `task` (the task check as text); in the desktop viewer and .rrd files also
`actions/<role>/{move,look_x,look_y,grab}` and `noop/<role>` (1 when the avatar did nothing that step) as
time series, and a neural policy's internals (`LiveStep.internals`): every scalar as a time series under
`policy/<name>` (no-op probabilities, grab probability, value), every vector as a bar chart under
`policy_bars/<name>` (the move probabilities), and the hosted reward model's per-step reward ("reward",
`playroom serve --reward-model`) as its own time series `reward`, all on the `step` timeline.

`Viewer` is a session listener that never makes the session wait: it keeps the newest step and a bounded
queue of chat and episode messages, and its own thread logs them to Rerun (a blocked gRPC stream or a slow
browser blocks that thread only; steps are skipped, session messages never).

The web viewer shows the present, not a recording: the newest step `WEB_FRAME_HZ` times a second, decoded
and scaled by `WEB_FRAME_SCALE`, logged as static data (each frame replaces the last, so neither the page
nor the gRPC server keeps a history), the chat as a static transcript of its last `CHAT_LINES` lines, the
task as static text, and no time series; its gRPC server keeps only the last `SERVER_MEMORY_LIMIT`,
newest first, so a page that opens late starts at the present. Why: under software rendering (no GPU in
the browser) the page paints one to three frames a second at 1280x800 whatever it is sent, and three
320x240 JPEG streams at 30 Hz with 20 plots were decoded and drawn slower than they came, so it fell ever
further behind and stopped answering; `playroom bench viewer` (docs/benchmarks.md) measures it.
"""

from __future__ import annotations

import collections
import threading
import time
import uuid

import rerun as rr
import rerun.blueprint as rrb

from recordings import live, protocol

WEB_FRAME_HZ = 4.0
"""Steps a second sent to the web viewer by default (the newest step each time; the steps between are not
logged; `playroom play --frame-hz` changes it). A software-rendered page paints one to three frames a
second; sending the newest step four times a second keeps the frame it paints at most a quarter of a
second old (at 1 Hz the frame's age alone was up to a second). The desktop viewer gets every step."""
WEB_FRAME_SCALE = 0.5
"""Web viewer frames are scaled by this (320x240 -> 160x120, drawn enlarged and smoothed): a quarter of
the data to send and for the page to store and upload each time."""
SIDE_VIEWS_EVERY = 4
"""In the web viewer the setter and overhead views, and the chat and task (again, see `Viewer`), go with
every fourth logged step (the solver's view with every one)."""
SERVER_MEMORY_LIMIT = "1MiB"
"""Data the web viewer's gRPC server keeps for a viewer that connects late or reconnects (oldest dropped
first): a few seconds of frames at the rates above, so a new page has little to take in before it shows
the present (with 8 MiB it took ~7 s of a software-rendered page's time)."""
CHAT_LINES = 12
"""Lines of chat (utterances, episode starts and ends) in the web viewer's transcript."""
EVENT_QUEUE = 512
"""Chat, task and episode messages waiting for the viewer's thread; beyond this the oldest are dropped."""


def web_blueprint() -> rrb.Blueprint:
    """Returns the web viewer's layout: the solver's view large, setter view, overhead map, chat and task.

    No time series: with them (20 plotted entities a step) a software-rendered page fell minutes behind
    even at 2 steps a second; the desktop viewer (`--viewer native`) has them. Chat and task are text
    documents, not logs: the web viewer's data is static (module docstring).
    """
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial2DView(origin="solver", name="solver (agent)"),
            rrb.Vertical(
                rrb.Spatial2DView(origin="setter", name="setter (you)"),
                rrb.Spatial2DView(origin="overhead", name="overhead map"),
            ),
            rrb.Vertical(
                rrb.TextDocumentView(origin="chat", name="chat"),
                rrb.TextDocumentView(origin="task", name="task state"),
            ),
            column_shares=[3, 2, 2],
        ),
        collapse_panels=True,
    )


def blueprint() -> rrb.Blueprint:
    """Returns the layout: the solver's view large, setter view and overhead map, chat, timelines, task."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial2DView(origin="solver", name="solver (agent)"),
            rrb.Vertical(
                rrb.Spatial2DView(origin="setter", name="setter (you)"),
                rrb.Spatial2DView(origin="overhead", name="overhead map"),
                rrb.TextLogView(origin="chat", name="chat"),
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="actions", name="actions"),
                rrb.TimeSeriesView(origin="noop", name="no-op"),
                rrb.TimeSeriesView(origin="policy", name="policy internals"),
                rrb.TimeSeriesView(origin="reward", name="discriminator reward"),
                rrb.BarChartView(origin="policy_bars/move_probs", name="move probabilities"),
                rrb.TextLogView(origin="task", name="task state"),
            ),
            column_shares=[3, 2, 2],
        ),
        collapse_panels=True,
    )


class Viewer:
    """Logs a session's messages to Rerun from its own thread; `mode` is "web" (prints a URL), "native",
    "file" (an .rrd at `path`, for tests and later viewing: every step, none dropped while the thread keeps
    up) or "none". In "web" mode a `path` also saves the stream the web viewer is served to that .rrd (its
    text is drawn on a canvas; tests read it back from here).

    In "web" mode the chat transcript and the task go out again with every `SIDE_VIEWS_EVERY`-th logged
    step, not only when they change: the gRPC server drops its oldest static data first once it holds
    `SERVER_MEMORY_LIMIT`, so a page that opens late still finds them among the last seconds."""

    def __init__(
        self,
        mode: str,
        web_port: int = 9090,
        grpc_port: int = 9876,
        path: str = "",
        frame_hz: float | None = None,
    ) -> None:
        self.mode, self.url = mode, ""
        self.frame_hz = frame_hz if frame_hz is not None else (WEB_FRAME_HZ if mode == "web" else 0.0)
        """Steps logged per second at most (0: every step)."""
        self.light = mode == "web"
        """Whether the present only is logged (the web viewer, `web_blueprint`): frames decoded, scaled and
        static, chat and task as static text, no time series. Decoded because the web viewer's JPEG
        decoding under software rendering shows a loading spinner for as long as new images keep coming."""
        self.steps_logged = 0
        self.steps_skipped = 0
        """Steps replaced by a newer one before the viewer's thread logged them."""
        self.events_dropped = 0
        self._task = ("", "")
        self._chat: collections.deque[str] = collections.deque(maxlen=CHAT_LINES)
        self._last_step: tuple[str, int, int] | None = None
        self._cond = threading.Condition()
        self._step: live.LiveStep | None = None
        self._events: collections.deque[object] = collections.deque()
        self._closing = False
        self._thread: threading.Thread | None = None
        if mode == "none":
            return
        # The web viewer's batches go out every 8 ms instead of the default 200 ms (a frame's latency).
        batcher = rr.ChunkBatcherConfig.LOW_LATENCY() if self.light else None
        self._rec = rr.RecordingStream("playroom_live", recording_id=uuid.uuid4(), batcher_config=batcher)
        layout = web_blueprint() if self.light else blueprint()
        if mode == "native":
            self._rec.spawn(port=grpc_port, default_blueprint=layout)
        elif mode == "file":
            self._rec.save(path, default_blueprint=layout)
        else:
            limit = SERVER_MEMORY_LIMIT
            if path:
                # The gRPC server lives with the recording that starts it: give it one of its own, and send
                # the session's stream both to it (as a client) and to the file.
                self._server = rr.RecordingStream("playroom_live_server", recording_id=uuid.uuid4())
                server_url = self._server.serve_relay(
                    grpc_port=grpc_port, server_memory_limit=limit, newest_first=True
                )
                self._rec.set_sinks(rr.GrpcSink(server_url), rr.FileSink(path), default_blueprint=layout)
            else:
                server_url = self._rec.serve_relay(
                    grpc_port=grpc_port,
                    default_blueprint=layout,
                    server_memory_limit=limit,
                    newest_first=True,
                )
            rr.serve_web_viewer(web_port=web_port, open_browser=False, connect_to=server_url)
            # Without the welcome screen the page goes straight to the session (it also stops the page
            # fetching the examples' list from the internet).
            self.url = f"http://127.0.0.1:{web_port}/?url={server_url}&hide_welcome_screen"
        self._rec.send_blueprint(layout)
        self._thread = threading.Thread(target=self._run, name="viewer", daemon=True)
        self._thread.start()

    def close(self) -> None:
        """Logs what is queued and flushes it (the "file" mode's .rrd is complete after this)."""
        if self.mode == "none":
            return
        with self._cond:
            self._closing = True
            self._cond.notify_all()
        if self._thread is not None:
            self._thread.join(timeout=30.0)
        self._rec.flush()
        self._rec.disconnect()

    def stats(self) -> dict[str, int | float]:
        """Returns how many steps were logged and skipped, and chat/episode messages dropped."""
        return {
            "frame_hz": self.frame_hz,
            "steps_logged": self.steps_logged,
            "steps_skipped": self.steps_skipped,
            "events_dropped": self.events_dropped,
        }

    def __call__(self, kind: str, message: object) -> None:
        """Takes one message from `Session.listeners` (on the session's receiving thread); never waits."""
        if self.mode == "none" or self._thread is None:
            return
        with self._cond:
            if isinstance(message, live.LiveStep):
                if self._step is not None:
                    self.steps_skipped += 1
                self._step = message
            elif isinstance(message, protocol.Utterance | protocol.EpisodeStart | protocol.EpisodeEnd):
                if len(self._events) >= EVENT_QUEUE:
                    self._events.popleft()
                    self.events_dropped += 1
                self._events.append(message)
            else:
                return
            self._cond.notify()

    def _run(self) -> None:
        next_at = 0.0
        while True:
            with self._cond:
                while (
                    not self._closing
                    and not self._events
                    and (self._step is None or time.monotonic() < next_at)
                ):
                    self._cond.wait(None if self._step is None else max(0.0, next_at - time.monotonic()))
                events, self._events = list(self._events), collections.deque()
                step = None
                if self._step is not None and (self._closing or time.monotonic() >= next_at):
                    step, self._step = self._step, None
                closing = self._closing
            try:
                for message in events:
                    self._log_event(message)
                if step is not None:
                    self._log_step(step)
                    self.steps_logged += 1
                    next_at = time.monotonic() + (1.0 / self.frame_hz if self.frame_hz > 0 else 0.0)
            except Exception:  # a viewer's failure must not end the session: stop logging, keep playing
                return
            if closing:
                return

    def _log_event(self, message: object) -> None:
        rec = self._rec
        if isinstance(message, protocol.Utterance):
            line, level = f"{message.speaker}: {message.text}", "INFO"
            rec.set_time("step", sequence=message.step)
        elif isinstance(message, protocol.EpisodeStart):
            line = f"episode {message.episode_id}, room seed {message.room_seed}"
            line, level = line + (f"; prompt: {message.prompt}" if message.prompt else ""), "DEBUG"
            rec.set_time("step", sequence=0)
        elif isinstance(message, protocol.EpisodeEnd):
            verdict = {True: "success", False: "failure", None: "no verdict"}[message.verdict]
            line, level = f"episode {message.episode_id} ended: {message.reason} ({verdict})", "WARN"
        else:
            return
        if self.light:
            self._chat.append(line)
            self._log_chat()
        else:
            rec.log("chat", rr.TextLog(line, level=level))

    def _log_chat(self) -> None:
        self._rec.log("chat", rr.TextDocument("\n".join(self._chat)), static=True)

    def _log_step(self, step: live.LiveStep) -> None:
        # A paused session keeps publishing the same step: log its frames once, or a slow (software-rendered)
        # viewer keeps restarting the decode of the newest image and never shows one.
        key = (step.session_id, step.episode_id, step.step)
        if key == self._last_step:
            return
        self._last_step = key
        rec = self._rec
        rec.set_time("step", sequence=step.step)
        side = self.frame_hz <= 0 or self.steps_logged % SIDE_VIEWS_EVERY == 0
        for view, jpeg in step.frames.items():
            if view != "solver" and not side:
                continue
            rgb = _decoded(jpeg, WEB_FRAME_SCALE) if self.light else None
            if rgb is not None:
                rec.log(view, rr.Image(rgb, magnification_filter="Linear"), static=True)
            else:
                rec.log(view, rr.EncodedImage(contents=jpeg, media_type="image/jpeg"))
        self._log_task(step, again=self.light and side)
        if self.light:
            if side and self._chat:
                self._log_chat()
            return
        for role, move in step.move.items():
            look = step.look.get(role, (0.0, 0.0))
            grab = step.grab.get(role, False)
            rec.log(f"actions/{role}/move", rr.Scalars(float(move)))
            rec.log(f"actions/{role}/look_x", rr.Scalars(float(look[0])))
            rec.log(f"actions/{role}/look_y", rr.Scalars(float(look[1])))
            rec.log(f"actions/{role}/grab", rr.Scalars(float(grab)))
            noop = move == 0 and look[0] == 0 and look[1] == 0 and not grab
            rec.log(f"noop/{role}", rr.Scalars(float(noop)))
        for name, value in step.internals.items():
            if isinstance(value, tuple):
                rec.log(f"policy_bars/{name}", rr.BarChart(list(value)))
            elif name == "reward":
                rec.log("reward", rr.Scalars(float(value)))
            else:
                rec.log(f"policy/{name}", rr.Scalars(float(value)))

    def _log_task(self, step: live.LiveStep, again: bool = False) -> None:
        task = (step.task_state, step.task_reason)
        if task == self._task and not again:
            return
        self._task = task
        text = f"{step.task_state or 'no task'}: {step.task_reason}"
        if self.light:
            self._rec.log("task", rr.TextDocument(text), static=True)
        else:
            self._rec.log("task", rr.TextLog(text, level="INFO"))


def _decoded(jpeg: bytes, scale: float = 1.0):
    """Returns a JPEG frame as RGB (H, W, 3) uint8 scaled by `scale`, or None if it does not decode."""
    import cv2
    import numpy as np

    bgr = cv2.imdecode(np.frombuffer(jpeg, np.uint8), cv2.IMREAD_COLOR)
    if bgr is None:
        return None
    if scale != 1.0:
        bgr = cv2.resize(bgr, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    return np.ascontiguousarray(bgr[:, :, ::-1])
