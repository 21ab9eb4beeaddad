"""What `playclient.Viewer` logs, read back from the .rrd it saves: the web viewer gets the present only
(static half-size frames, a static transcript of the last `CHAT_LINES` lines, the task as static text, no
time series); an .rrd file gets every step on the `step` timeline, as the desktop viewer does."""

from __future__ import annotations

import time

import cv2
import numpy as np
import rerun

from playclient.embedded_server import free_port
from playclient.viewer import CHAT_LINES, WEB_FRAME_SCALE, Viewer
from recordings import live, protocol

VIEW_W, VIEW_H = 320, 240


def _jpeg() -> bytes:
    image = np.zeros((VIEW_H, VIEW_W, 3), np.uint8)
    image[:, : VIEW_W // 2] = (0, 0, 255)
    return cv2.imencode(".jpg", image)[1].tobytes()


def _play(viewer: Viewer, utterances: int, steps: int) -> None:
    """Gives the viewer `utterances` chat lines, then `steps` steps, 50 ms apart, and closes it."""
    jpeg = _jpeg()
    for i in range(utterances):
        viewer("utterance", protocol.Utterance(episode_id=0, step=i, speaker="setter", text=f"line {i}"))
    for i in range(steps):
        frames = {"solver": jpeg, "setter": jpeg, "overhead": jpeg}
        step = live.LiveStep(
            "s",
            0,
            i,
            i / 30,
            time.time(),
            frames=frames,
            move={"solver": 1},
            task_state="running",
            task_reason="go near the bed",
        )
        viewer("step", step)
        time.sleep(0.05)
    viewer.close()


def _chunks(path) -> dict[str, list]:
    out: dict[str, list] = {}
    for chunk in rerun.chunk.RrdReader(str(path)).stream():
        out.setdefault(chunk.entity_path, []).append(chunk)
    return out


def _rows(chunks: list) -> int:
    return sum(chunk.num_rows for chunk in chunks)


def test_the_web_viewer_logs_the_present_only(tmp_path):
    path = tmp_path / "web.rrd"
    viewer = Viewer("web", web_port=free_port(), grpc_port=free_port(), path=str(path))
    assert viewer.url.endswith("&hide_welcome_screen")
    _play(viewer, utterances=CHAT_LINES + 3, steps=40)  # 2 s: 8-9 logged steps at 4 Hz
    chunks = _chunks(path)

    assert not any(name.startswith(("/actions", "/noop", "/policy")) for name in chunks)
    for name in ("/solver", "/setter", "/overhead", "/chat", "/task"):
        assert chunks[name] and all(chunk.is_static for chunk in chunks[name]), name
    image_format = chunks["/solver"][-1].to_record_batch().column("Image:format").to_pylist()[0][0]
    assert (image_format["width"], image_format["height"]) == (
        int(VIEW_W * WEB_FRAME_SCALE),
        int(VIEW_H * WEB_FRAME_SCALE),
    )
    # The side views go with every SIDE_VIEWS_EVERY-th logged step, the solver's with every one.
    assert _rows(chunks["/setter"]) < _rows(chunks["/solver"])

    transcript = chunks["/chat"][-1].to_record_batch().column("TextDocument:text").to_pylist()[0][0]
    assert transcript.splitlines() == [f"setter: line {i}" for i in range(3, CHAT_LINES + 3)]
    task = chunks["/task"][-1].to_record_batch().column("TextDocument:text").to_pylist()[0][0]
    assert task == "running: go near the bed"
    # Chat and task went out again with the side views, not only when they changed.
    assert _rows(chunks["/task"]) > 1


def test_an_rrd_file_gets_every_step_on_the_timeline(tmp_path):
    path = tmp_path / "file.rrd"
    viewer = Viewer("file", path=str(path))
    _play(viewer, utterances=2, steps=5)
    chunks = _chunks(path)
    # (a step is skipped only if the next one comes before the viewer's thread logged it)
    assert viewer.steps_logged + viewer.steps_skipped == 5 and viewer.steps_logged >= 1
    assert _rows(chunks["/solver"]) == viewer.steps_logged and not any(
        chunk.is_static for chunk in chunks["/solver"]
    )
    assert "step" in chunks["/solver"][0].timeline_names
    assert any(name.startswith("/actions/solver") for name in chunks)
    assert _rows(chunks["/chat"]) == 2
