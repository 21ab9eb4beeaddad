"""The play client's Rerun web viewer in real headless Chromium: the solver panel shows the room the server
rendered, and the chat holds the instruction typed through `playclient.Session`.

Rerun's viewer draws everything, text logs included, on one WebGL canvas (its DOM holds no text), so the
chat is checked in the stream the web viewer was served, which the viewer also saves to an .rrd.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest
import rerun

from playclient import Session
from playclient.embedded_server import free_port, start_server, stop_server
from playclient.viewer import Viewer

# tests/, where the shared browser helper lives (appended after our imports: tests/playclient/ must not
# shadow the package)
sys.path.append(str(Path(__file__).parents[1]))
from browser_testlib import headless_page  # noqa: E402

INSTRUCTION = "lift the red robot"
ROOM_SEED = 1
"""A room whose solver starts with a view across it (not of a bare wall)."""
SETTLE_S = 150.0
"""The viewer under SwiftShader needs 20-40 s to show frames on an idle machine; far more on a loaded one."""


def _solver_panel(shot: np.ndarray) -> np.ndarray:
    """Returns the solver view's panel: the left 3/7 of the window (the blueprint's column shares), below
    the top bar and the panel's title, above the time panel."""
    h, w = shot.shape[:2]
    return shot[int(h * 0.09) : int(h * 0.95), 4 : int(w * 3 / 7) - 4]


def _shown_image(panel: np.ndarray) -> np.ndarray | None:
    """Returns the part of a panel that differs from its background (its top-left pixel), or None."""
    differs = np.abs(panel.astype(int) - panel[2, 2].astype(int)).max(-1) > 24
    rows, cols = np.flatnonzero(differs.any(1)), np.flatnonzero(differs.any(0))
    if len(rows) < 20 or len(cols) < 20:
        return None
    return panel[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1]


@pytest.mark.slow
def test_the_web_viewer_shows_the_solver_view_and_the_typed_instruction(tmp_path):
    server, endpoint = start_server("scripted", str(tmp_path / "rec"), tmp_path / "server.log")
    try:
        with Session.connect(endpoint, seed=ROOM_SEED, timeout=60.0) as session:
            viewer = Viewer(
                "web", web_port=free_port(), grpc_port=free_port(), path=str(tmp_path / "web.rrd")
            )
            session.listeners.append(viewer)
            session.wait_for(lambda st: st.step >= 5, timeout=30)
            session.say(INSTRUCTION)
            session.wait_for(lambda st: st.heard.get("solver") == INSTRUCTION, timeout=10)
            session.pause(True)  # a paused step is logged once, so the slow viewer settles on it
            paused = session.wait_for(lambda st: st.paused, timeout=10)
            frame = cv2.imdecode(np.frombuffer(paused.frames["solver"], np.uint8), cv2.IMREAD_COLOR)

            with headless_page(1280, 800) as page:
                page.goto(viewer.url)
                deadline, error = time.monotonic() + SETTLE_S, np.inf
                while time.monotonic() < deadline:
                    time.sleep(3.0)
                    png = page.screenshot(path=str(tmp_path / "viewer.png"))
                    shown = _shown_image(
                        _solver_panel(cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR))
                    )
                    if shown is None or abs(shown.shape[1] / shown.shape[0] - 4 / 3) > 0.1:
                        continue  # still loading, or not the 320x240 frame
                    resized = cv2.resize(
                        frame, (shown.shape[1], shown.shape[0]), interpolation=cv2.INTER_AREA
                    )
                    error = float(np.abs(resized.astype(int) - shown.astype(int)).mean())
                    if error < 20:
                        break
            viewer.close()
    finally:
        stop_server(server)
    assert frame.std() > 20, "the server's solver frame is nearly uniform"
    assert error < 20, (
        f"the solver panel does not show the solver's frame (mean error {error}); see {tmp_path}/viewer.png"
    )
    assert shown.std() > 20  # room pixels, not a blank or uniform panel

    chat = []
    for chunk in rerun.chunk.RrdReader(str(tmp_path / "web.rrd")).stream():
        if chunk.entity_path == "/chat":
            chat.append(str(chunk.to_record_batch()))
    assert any(f"setter: {INSTRUCTION}" in text for text in chat), chat
