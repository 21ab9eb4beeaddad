"""`playroom play` as `make play` runs it (the web viewer, no .rrd path), opened in headless Chromium: the
solver's view shows a frame of the room (issue 27, item 4). Timing goals are `playroom bench viewer`'s."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.append(str(Path(__file__).parent))
sys.path.append(str(Path(__file__).parents[1]))
from browser_testlib import headless_page  # noqa: E402
from play_pty import PlayInPty  # noqa: E402

from playclient.embedded_server import free_port  # noqa: E402

SHOW_WITHIN_S = 150.0
"""A generous bound for a loaded 2-core machine; `playroom bench viewer` measures the real time."""


def _solver_image(screenshot_png: bytes) -> np.ndarray | None:
    """Returns the image in the solver panel (the left 3/7 of the page) if it shows a 4:3 room frame."""
    shot = cv2.imdecode(np.frombuffer(screenshot_png, np.uint8), cv2.IMREAD_COLOR)
    h, w = shot.shape[:2]
    panel = shot[int(h * 0.09) : int(h * 0.95), 4 : int(w * 3 / 7) - 4]
    differs = np.abs(panel.astype(int) - panel[2, 2].astype(int)).max(-1) > 24
    rows, cols = np.flatnonzero(differs.sum(1) > 20), np.flatnonzero(differs.sum(0) > 20)
    if len(rows) < 60 or len(cols) < 80:
        return None
    image = panel[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1]
    if abs(image.shape[1] / image.shape[0] - 4 / 3) > 0.1 or image.std() < 20:
        return None
    return image


def test_make_play_shows_the_solver_view_in_chromium(tmp_path):
    web, grpc = free_port(), free_port()
    play = PlayInPty(tmp_path, "--web-port", str(web), "--grpc-port", str(grpc), "--record", "rec")
    shown = None
    try:
        url = play.expect(r"Rerun web viewer: (\S+)", timeout_s=120).group(1)
        play.expect(r"setter>", timeout_s=120)
        with headless_page(1280, 800) as page:
            page.goto(url, wait_until="commit")
            deadline = time.monotonic() + SHOW_WITHIN_S
            while shown is None and time.monotonic() < deadline:
                time.sleep(2.0)
                png = page.screenshot(path=str(tmp_path / "viewer.png"), timeout=60_000)
                shown = _solver_image(png)
        play.type("/quit")
        play.expect(r"agent server stopped", timeout_s=60)
    finally:
        play.close()
    assert shown is not None, (
        f"no solver frame in the page within {SHOW_WITHIN_S} s; see {tmp_path}/viewer.png"
    )
