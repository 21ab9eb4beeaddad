"""The Rerun viewer of a live session: a web viewer served locally (or the desktop viewer), and its layout.

Entities: `solver`, `setter`, `overhead` (JPEG frames, logged as they arrive without decoding),
`chat` (utterances), `actions/<role>/{move,look_x,look_y,grab}` and `noop/<role>` (1 when the avatar did
nothing that step) as time series, `task` (the task check as text), and a neural policy's internals
(`LiveStep.internals`): every scalar as a time series under `policy/<name>` (no-op probabilities, grab
probability, value), every vector as a bar chart under `policy_bars/<name>` (the move probabilities), and
the hosted reward model's per-step reward ("reward", `playroom serve --reward-model`) as its own time series
`reward`, all on the `step` timeline.
"""

from __future__ import annotations

import rerun as rr
import rerun.blueprint as rrb

from recordings import live, protocol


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
    """Logs a session's messages to Rerun; `mode` is "web" (prints a URL), "native", "file" (an .rrd at
    `path`, for tests and later viewing) or "none". In "web" mode a `path` also saves the stream the web
    viewer is served to that .rrd (its text logs are drawn on a canvas; tests read them back from here)."""

    def __init__(self, mode: str, web_port: int = 9090, grpc_port: int = 9876, path: str = "") -> None:
        self.mode, self.url = mode, ""
        self._task = ("", "")
        self._last_step: tuple[str, int, int] | None = None
        if mode == "none":
            return
        rr.init("playroom_live", spawn=False)
        if mode == "native":
            rr.spawn(port=grpc_port, default_blueprint=blueprint())
        elif mode == "file":
            rr.save(path, default_blueprint=blueprint())
        else:
            if path:
                # The gRPC server lives with the recording that starts it: give it one of its own, and send
                # the session's stream both to it (as a client) and to the file.
                self._server = rr.RecordingStream("playroom_live_server")
                server_url = rr.serve_grpc(grpc_port=grpc_port, recording=self._server)
                rr.set_sinks(rr.GrpcSink(server_url), rr.FileSink(path), default_blueprint=blueprint())
            else:
                server_url = rr.serve_grpc(grpc_port=grpc_port, default_blueprint=blueprint())
            rr.serve_web_viewer(web_port=web_port, open_browser=False, connect_to=server_url)
            self.url = f"http://127.0.0.1:{web_port}/?url={server_url}"
        rr.send_blueprint(blueprint())

    def close(self) -> None:
        """Flushes what was logged (the "file" mode's .rrd is complete after this)."""
        if self.mode != "none":
            rr.disconnect()

    def __call__(self, kind: str, message: object) -> None:
        """Logs one message from `Session.listeners`."""
        if self.mode == "none":
            return
        if isinstance(message, live.LiveStep):
            self._log_step(message)
        elif isinstance(message, protocol.Utterance):
            rr.set_time("step", sequence=message.step)
            rr.log("chat", rr.TextLog(f"{message.speaker}: {message.text}", level="INFO"))
        elif isinstance(message, protocol.EpisodeStart):
            rr.set_time("step", sequence=0)
            line = f"episode {message.episode_id}, room seed {message.room_seed}"
            rr.log(
                "chat",
                rr.TextLog(line + (f"; prompt: {message.prompt}" if message.prompt else ""), level="DEBUG"),
            )
        elif isinstance(message, protocol.EpisodeEnd):
            verdict = {True: "success", False: "failure", None: "no verdict"}[message.verdict]
            rr.log(
                "chat",
                rr.TextLog(f"episode {message.episode_id} ended: {message.reason} ({verdict})", level="WARN"),
            )

    def _log_step(self, step: live.LiveStep) -> None:
        # A paused session keeps publishing the same step: log its frames once, or a slow (software-rendered)
        # viewer keeps restarting the decode of the newest image and never shows one.
        key = (step.session_id, step.episode_id, step.step)
        if key == self._last_step:
            return
        self._last_step = key
        rr.set_time("step", sequence=step.step)
        for view, jpeg in step.frames.items():
            rr.log(view, rr.EncodedImage(contents=jpeg, media_type="image/jpeg"))
        for role, move in step.move.items():
            look = step.look.get(role, (0.0, 0.0))
            grab = step.grab.get(role, False)
            rr.log(f"actions/{role}/move", rr.Scalars(float(move)))
            rr.log(f"actions/{role}/look_x", rr.Scalars(float(look[0])))
            rr.log(f"actions/{role}/look_y", rr.Scalars(float(look[1])))
            rr.log(f"actions/{role}/grab", rr.Scalars(float(grab)))
            noop = move == 0 and look[0] == 0 and look[1] == 0 and not grab
            rr.log(f"noop/{role}", rr.Scalars(float(noop)))
        for name, value in step.internals.items():
            if isinstance(value, tuple):
                rr.log(f"policy_bars/{name}", rr.BarChart(list(value)))
            elif name == "reward":
                rr.log("reward", rr.Scalars(float(value)))
            else:
                rr.log(f"policy/{name}", rr.Scalars(float(value)))
        task = (step.task_state, step.task_reason)
        if task != self._task:
            self._task = task
            rr.log("task", rr.TextLog(f"{step.task_state or 'no task'}: {step.task_reason}", level="INFO"))
