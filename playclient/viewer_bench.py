"""`playroom bench viewer`: the Rerun web viewer of `playroom play` as a person sees it, in headless Chromium.

The bench plays a live session as `playroom play` does (an embedded server with the bundled policy, this
client, `Viewer("web")`), opens the printed URL in Debian's Chromium (software rendering) a while after the
start, as a person would, and watches the page through the DevTools screencast. The only change to what the
viewer is given: each solver frame carries a stamp in its top rows (`STAMP_CELLS` cells, green for a 1 bit,
magenta for a 0), the number of the step among those this client received, so a screenshot says which step
it shows. Numbers:

- `first_frame_s`: seconds from opening the URL to the first screencast frame showing a solver frame.
- `lag_s_p50/p95/max`: sampled at `LAG_SAMPLE_HZ` from the first frame on, the age of the solver frame the
  page shows: sample time minus the server's publishing time of that step (one host, one clock);
  `lag_s_p95_by_arrival` times the same frames by their arrival here instead (see below).
- `page_eval_ms_p95/max`: round trips of a trivial `page.evaluate` (the page's main thread answering).

A screencast frame is timed when the page presented it (its `metadata.timestamp`), not when it reached this
process: the screencast's own delivery took 0.6-3 s a frame here (`screencast_delivery_s_p50`), which no
person looking at the page waits for. The page's `console.debug` is a no-op (`MUTED_CONSOLE`): the viewer
writes ~13,000 debug lines while it starts (its shader translator's), and with DevTools attached, as
Playwright is, each is serialised to this process; a browser without DevTools open does not do that work
(it cost the page ~2 s of its first frame and doubled its lag here).
"""

from __future__ import annotations

import base64
import dataclasses
import json
import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

STAMP_CELLS = 20
"""Cells of the stamp across the frame's width: 16 bits of the step's number, 4 of a checksum."""
STAMP_ROWS_FRACTION = 0.05
"""Height of the stamp as a fraction of the frame's height."""
LAG_SAMPLE_HZ = 10.0
CHROMIUM_ARGS = (
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
)
"""Headless Chromium as on a machine without GPU acceleration in the browser: WebGL through SwiftShader."""
VIEWPORT = (1280, 800)
SCREENCAST_SIZE = (640, 400)
"""The screencast's frames are scaled to this (half the page): the browser encodes every frame it sends,
on the cores the page paints with; the stamp is read as well at this size."""
MUTED_CONSOLE = """
window.__playroom_debug_lines = 0;
console.debug = function () { window.__playroom_debug_lines += 1; };
"""
"""Run before the viewer's scripts: `console.debug` counts its calls and does nothing else (module
docstring)."""


def _bits(number: int) -> list[int]:
    value = number % 65536
    check = (value ^ (value >> 4) ^ (value >> 8) ^ (value >> 12)) & 0xF
    return [(value >> i) & 1 for i in range(16)] + [(check >> i) & 1 for i in range(4)]


def stamp(jpeg: bytes, number: int) -> bytes:
    """Returns the JPEG with `number` (mod 2**16) stamped across its top rows."""
    import cv2
    import numpy as np

    image = cv2.imdecode(np.frombuffer(jpeg, np.uint8), cv2.IMREAD_COLOR)
    h, w = image.shape[:2]
    rows = max(4, int(h * STAMP_ROWS_FRACTION))
    for i, bit in enumerate(_bits(number)):
        x0, x1 = i * w // STAMP_CELLS, (i + 1) * w // STAMP_CELLS
        image[:rows, x0:x1] = (0, 255, 0) if bit else (255, 0, 255)  # BGR: green, magenta
    ok, out = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 90])
    return out.tobytes() if ok else jpeg


def read_stamp(shot_bgr, frame_aspect: float = 4 / 3) -> int | None:
    """Returns the stamped number of the solver frame shown in a screenshot of the viewer, or None."""
    import numpy as np

    h, w = shot_bgr.shape[:2]
    panel = shot_bgr[int(h * 0.05) : int(h * 0.97), 2 : int(w * 3 / 7) - 2].astype(np.int16)
    b, g, r = panel[..., 0], panel[..., 1], panel[..., 2]
    green = (g > 150) & (r < 100) & (b < 100)
    magenta = (r > 150) & (b > 150) & (g < 100)
    stamped = green | magenta
    rows = np.flatnonzero(stamped.sum(1) > 40)
    if len(rows) == 0:
        return None
    top = rows[0]
    cols = np.flatnonzero(stamped[top : top + 3].any(0))
    if len(cols) < 40:
        return None
    left, right = cols[0], cols[-1] + 1
    width = right - left
    band = rows[rows < top + max(3, int(width / frame_aspect * STAMP_ROWS_FRACTION))]
    y = int(band.mean())
    bits = []
    for i in range(STAMP_CELLS):
        x = left + int((i + 0.5) * width / STAMP_CELLS)
        if green[y, x]:
            bits.append(1)
        elif magenta[y, x]:
            bits.append(0)
        else:
            return None
    value = sum(bit << i for i, bit in enumerate(bits[:16]))
    return value if _bits(value) == bits else None


@dataclasses.dataclass
class _Stamper:
    """A session listener that stamps each step's solver frame and hands the step on to the viewer."""

    viewer: Callable[[str, object], None]
    sent: dict[int, float] = dataclasses.field(default_factory=dict)
    count: int = 0

    def __call__(self, kind: str, message: object) -> None:
        if kind == "step" and "solver" in message.frames:
            number = self.count % 65536
            self.count += 1
            self.sent[number] = message.sent_unix_s
            frames = {**message.frames, "solver": stamp(message.frames["solver"], number)}
            message = dataclasses.replace(message, frames=frames)
        self.viewer(kind, message)


def _start_screencast(page, on_frame: Callable[[object, dict], None]):
    """Starts the DevTools screencast of `page` (retrying while its navigation swaps the renderer); returns
    its CDP session. `on_frame(session, event)` must acknowledge each frame on its session."""
    for attempt in range(40):
        cdp = page.context.new_cdp_session(page)
        try:
            cdp.on("Page.screencastFrame", lambda event, cdp=cdp: on_frame(cdp, event))
            width, height = SCREENCAST_SIZE
            cdp.send(
                "Page.startScreencast",
                {"format": "jpeg", "quality": 80, "everyNthFrame": 1, "maxWidth": width, "maxHeight": height},
            )
            return cdp
        except Exception:
            if attempt == 39:
                raise
            page.wait_for_timeout(250)
    raise AssertionError("unreachable")


def _percentile(values: list[float], p: float) -> float:
    if not values:
        return float("nan")
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(p / 100 * len(ordered)))]


def _lags(shown: list[tuple[float, int]], sent: dict[int, float], end: float) -> list[float]:
    """Returns the age of the frame on show, sampled at `LAG_SAMPLE_HZ` from the first one shown to `end`."""
    lags: list[float] = []
    if shown:
        t, i = shown[0][0], 0
        while t < end:
            while i + 1 < len(shown) and shown[i + 1][0] <= t:
                i += 1
            lags.append(t - sent[shown[i][1]])
            t += 1.0 / LAG_SAMPLE_HZ
    return lags


def run_viewer_bench(
    seconds: float = 60.0,
    open_after_s: float = 20.0,
    policy: str = "auto",
    chromium: str = "/usr/bin/chromium",
    log: Callable[[str], None] | None = print,
    frame_hz: float | None = None,
) -> dict:
    """Plays `seconds` of a live session watched in headless Chromium, opened `open_after_s` after the
    start, the viewer sending `frame_hz` steps a second (None: its default); returns the bench's numbers
    (module docstring)."""
    import cv2
    import numpy as np
    import rerun
    from playwright.sync_api import sync_playwright

    from playclient.embedded_server import free_port, start_server, stop_server
    from playclient.session import Session
    from playclient.viewer import Viewer

    say = log or (lambda _line: None)
    if not os.path.exists(chromium):
        raise FileNotFoundError(f"no Chromium at {chromium}: apt-get install chromium, or pass --chromium")
    work = Path(tempfile.mkdtemp(prefix="playroom_bench_viewer_"))
    server, endpoint = start_server(policy, str(work / "sessions"), work / "server.log")
    shots: list[tuple[float, float, bytes]] = []  # (presented, arrived here, JPEG)
    evals_ms: list[float] = []
    try:
        with Session.connect(endpoint, timeout=180.0) as session:
            viewer = Viewer("web", web_port=free_port(), grpc_port=free_port(), frame_hz=frame_hz)
            stamper = _Stamper(viewer)
            session.listeners.append(stamper)
            session.say("lift the duck")
            say(f"session {session.session_id} playing; opening {viewer.url} in {open_after_s:.0f} s")
            time.sleep(open_after_s)
            with sync_playwright() as pw:
                browser = pw.chromium.launch(
                    executable_path=chromium, headless=True, args=list(CHROMIUM_ARGS)
                )
                page = browser.new_page(viewport={"width": VIEWPORT[0], "height": VIEWPORT[1]})
                page.add_init_script(MUTED_CONSOLE)

                sessions: list = []

                def on_frame(cdp, event: dict) -> None:
                    arrived = time.time()
                    presented = event.get("metadata", {}).get("timestamp") or arrived
                    shots.append((presented, arrived, base64.b64decode(event["data"])))
                    try:
                        cdp.send("Page.screencastFrameAck", {"sessionId": event["sessionId"]})
                    except Exception:
                        pass

                opened = time.time()
                page.goto(viewer.url, wait_until="commit")
                sessions.append(_start_screencast(page, on_frame))
                end = opened + seconds
                while time.time() < end:
                    t0 = time.perf_counter()
                    page.evaluate("() => 1")
                    evals_ms.append((time.perf_counter() - t0) * 1e3)
                    page.wait_for_timeout(1000)
                sessions[-1].send("Page.stopScreencast")
                try:
                    debug_lines = page.evaluate("() => window.__playroom_debug_lines")
                except Exception:  # the page is gone: the count is only reported
                    debug_lines = -1
                browser.close()
            steps_received, steps_missed = session.frames_received, session.steps_missed
            viewer_stats = viewer.stats() if hasattr(viewer, "stats") else {}
            viewer.close()
            sent = dict(stamper.sent)
    finally:
        stop_server(server)

    shown: list[tuple[float, int]] = []  # (time the page presented it, stamped number)
    arrivals: list[tuple[float, int]] = []  # (time it reached this process, stamped number)
    (work / "shots").mkdir()
    shots.sort(key=lambda shot: shot[0])
    for at, arrived, jpeg in shots:
        (work / "shots" / f"{at - opened:07.2f}.jpg").write_bytes(jpeg)
        image = cv2.imdecode(np.frombuffer(jpeg, np.uint8), cv2.IMREAD_COLOR)
        number = read_stamp(image) if image is not None else None
        if number is not None and number in sent:
            shown.append((at, number))
            arrivals.append((arrived, number))
    if shots:
        cv2.imwrite(str(work / "last_shot.png"), cv2.imdecode(np.frombuffer(shots[-1][2], np.uint8), 1))
    timeline = [(round(at - opened, 2), round(at - sent[n], 2)) for at, n in shown]
    (work / "shown.json").write_text(json.dumps(timeline))  # (s since opening, age of the frame shown)
    first_frame_s = shown[0][0] - opened if shown else float("nan")
    lags = _lags(shown, sent, end)
    arrival_lags = _lags(sorted(arrivals), sent, end)
    result = {
        "first_frame_s": round(first_frame_s, 2),
        "lag_s_p50": round(_percentile(lags, 50), 3),
        "lag_s_p95": round(_percentile(lags, 95), 3),
        "lag_s_max": round(max(lags), 3) if lags else float("nan"),
        "lag_s_p95_by_arrival": round(_percentile(arrival_lags, 95), 3),
        "page_eval_ms_p95": round(_percentile(evals_ms, 95), 1),
        "page_eval_ms_max": round(max(evals_ms), 1) if evals_ms else float("nan"),
        "screencast_frames": len(shots),
        "screencast_delivery_s_p50": round(_percentile([arrived - at for at, arrived, _ in shots], 50), 3),
        "console_debug_lines": debug_lines,
        "frames_showing_a_solver_frame": len(shown),
        "distinct_steps_shown": len({n for _, n in shown}),
        "steps_received": steps_received,
        "steps_missed": steps_missed,
        "viewer": viewer_stats,
        "seconds": seconds,
        "open_after_s": open_after_s,
        "policy": policy,
        "load_average_1m": round(os.getloadavg()[0], 2),
        "cpus": os.cpu_count(),
        "rerun_sdk": rerun.__version__,
        "work_dir": str(work),
    }
    if first_frame_s != first_frame_s:
        result["note"] = "no solver frame was shown; see last_shot.png in work_dir"
    (work / "result.json").write_text(json.dumps(result, indent=1))
    if log:
        say(f"first frame {result['first_frame_s']} s, lag p95 {result['lag_s_p95']} s")
    return result
