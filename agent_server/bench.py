"""`playroom bench server`: a live session end to end, with the real play client in its own process.

1. Main run: an in-process server, one session driven by `playroom play --connect ... --viewer web
   --script ...` (which says an instruction and writes its `--stats`). Loop rate from the server's tick
   times (mean, and the 1st percentile of rates over 1-s windows); frame latency (server publish to client
   receive), dropped frames (gaps in step numbers), client CPU and instruction-to-observation steps from
   the client.
2. Resets: two sessions; one starts new episodes (alternately `NewEpisode` and `EndEpisode` with a
   verdict, through the server's request handling) while the largest gap between the other's steps is
   measured around each reset (`loop_gap_ms_max_during_reset`; 33.3 ms is on time), beside its gaps
   between resets (`loop_gap_ms_max_between_resets`).
3. Capacity: sessions are opened one at a time until one of them falls below 30 Hz - 0.5%.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from agent_server.config import ServerConfig
from agent_server.server import AgentServer
from recordings import live

GOAL_HZ = 30.0
TOLERANCE = 0.005


def _rates(times: list[float], window_s: float = 1.0) -> np.ndarray:
    """Returns the step rate over each 1-s window starting at a tick."""
    t = np.asarray(times)
    if len(t) < 2:
        return np.zeros(1)
    ends = np.searchsorted(t, t + window_s)
    valid = t + window_s <= t[-1]
    return (
        ((ends - np.arange(len(t))) / window_s)[valid]
        if valid.any()
        else np.array([(len(t) - 1) / (t[-1] - t[0])])
    )


def _loop_stats(times: list[float]) -> tuple[float, float]:
    if len(times) < 2:
        return 0.0, 0.0
    mean = (len(times) - 1) / (times[-1] - times[0])
    return float(mean), float(np.percentile(_rates(times), 1))


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run_bench(
    quick: bool = False, seconds: float | None = None, log: Callable[[str], None] | None = print
) -> dict:
    """Runs the benchmark and returns its numbers."""
    say = log or (lambda _: None)
    seconds = seconds if seconds is not None else (15.0 if quick else 60.0)
    work = Path(tempfile.mkdtemp(prefix="playroom-bench-"))
    endpoint = f"tcp/127.0.0.1:{_free_port()}"
    config = ServerConfig(
        listen=endpoint, record_dir=str(work / "rec"), max_sessions=8, grace_s=600.0, server_id="bench"
    )
    server = AgentServer(config).start()
    try:
        say(f"main run: {seconds:.0f} s, one session with the play client and the web viewer")
        script = work / "script.txt"
        script.write_text(f"1.0 lift the robot\n+1.0 go to the door\n{seconds:.1f} /quit\n")
        stats_path = work / "client.json"
        command = [
            sys.executable,
            "-m",
            "playroom_cli.main",
            "play",
            "--connect",
            endpoint,
            "--viewer",
            "web",
        ]
        command += ["--web-port", str(_free_port()), "--grpc-port", str(_free_port()), "--seed", "3"]
        command += ["--script", str(script), "--stats", str(stats_path)]
        client = subprocess.run(command, cwd=work, capture_output=True, text=True, timeout=seconds + 120)
        if client.returncode != 0:
            raise RuntimeError(f"play client failed ({client.returncode}): {client.stderr[-2000:]}")
        stats = json.loads(stats_path.read_text())
        times = _session_times(server)
        hz_mean, hz_p01 = _loop_stats(times)
        frames = stats["frames_received"]
        result = {
            "device": "cpu",
            "seconds": seconds,
            "viewer_size": list(config.viewer_size),
            "loop_hz_mean": round(hz_mean, 3),
            "loop_hz_p01": round(hz_p01, 3),
            "frame_latency_ms_p50": round(stats["frame_latency_ms_p50"], 3),
            "frame_latency_ms_p99": round(stats["frame_latency_ms_p99"], 3),
            "instruction_to_obs_steps": max(stats["instruction_steps"])
            if stats["instruction_steps"]
            else None,
            "dropped_frame_ratio": round(stats["steps_missed"] / max(1, frames + stats["steps_missed"]), 6),
            "client_cpu_percent": round(stats["cpu_percent"], 2),
            "frames_received": frames,
            "server_tick_ms_p50": round(float(np.percentile(server.stepper.tick_ms, 50)), 3),
            "late_ticks": server.stepper.late_ticks,
        }
        say(json.dumps(result))
        result.update(_reset_stall(server, 4 if quick else 12, say))
        result["max_sessions_at_30hz"] = _capacity(server, 2.0 if quick else 5.0, 6 if quick else 8, say)
        return result
    finally:
        server.stop()


def _session_times(server: AgentServer) -> list[float]:
    """Returns the tick times of the main run's session (closed by its client when the script ended)."""
    deadline = time.monotonic() + 10
    while server.last_closed is None and time.monotonic() < deadline:
        time.sleep(0.1)
    session = server.last_closed
    # Drop the first second (room build, client attaching) and the last (closing).
    times = list(session.tick_times) if session is not None else []
    return [t for t in times if times[0] + 1.0 <= t <= times[-1] - 1.0] if times else []


def _reset_stall(server: AgentServer, resets: int, say: Callable[[str], None]) -> dict:
    """Returns the largest step gap (ms) of one session while another starts new episodes, and between."""
    for session_id in list(server.sessions):
        server._close_session(session_id)
    watched = server.open_session(live.OpenSession("benchA", seed=1))
    resetting = server.open_session(live.OpenSession("benchB", seed=2))
    time.sleep(1.0)
    windows, began = [], time.perf_counter()
    for k in range(resets):
        sid = resetting.session_id
        request = live.NewEpisode(sid) if k % 2 == 0 else live.EndEpisode(sid, verdict=True)
        t0 = time.perf_counter()
        server._handle(resetting, request)
        windows.append((t0, time.perf_counter()))
        time.sleep(1.0)
    ticks = np.asarray([t for t in list(watched.tick_times) if t >= began])
    jobs = [(wall, cpu) for t, wall, cpu in list(server.stepper.job_ms) if t >= began]
    # A gap belongs to a reset when the step that ends it came during the reset or within 0.2 s after.
    gaps_ms, ends = np.diff(ticks) * 1e3, ticks[1:]
    during = np.zeros(len(ends), bool)
    for t0, t1 in windows:
        during |= (ends >= t0) & (ends <= t1 + 0.2)
    out = {
        "resets": resets,
        "reset_ms_max": round(max(1e3 * (t1 - t0) for t0, t1 in windows), 3),
        # The reset's work on the stepper thread, which every session waits for: wall and CPU time.
        "reset_stepper_ms_max": round(max(wall for wall, _ in jobs), 3) if jobs else None,
        "reset_stepper_cpu_ms_max": round(max(cpu for _, cpu in jobs), 3) if jobs else None,
        "reset_stepper_cpu_ms_median": round(float(np.median([cpu for _, cpu in jobs])), 3) if jobs else None,
        "loop_gap_ms_max_during_reset": round(float(gaps_ms[during].max()), 3) if during.any() else None,
        "loop_gap_ms_max_between_resets": round(float(gaps_ms[~during].max()), 3)
        if (~during).any()
        else None,
    }
    say(f"resets: {json.dumps(out)}")
    for session in (watched, resetting):
        server._close_session(session.session_id)
    return out


def _capacity(server: AgentServer, window_s: float, most: int, say: Callable[[str], None]) -> int:
    """Returns how many sessions step at 30 Hz (-0.5%) together: open one more until one falls short."""
    for session_id in list(server.sessions):
        server._close_session(session_id)
    held = 0
    for k in range(1, most + 1):
        server.open_session(live.OpenSession(f"bench{k}", seed=k))
        time.sleep(0.5)
        began = time.perf_counter()
        time.sleep(window_s)
        rates = []
        for session in server.stepper.sessions.values():
            ticks = [t for t in list(session.tick_times) if t >= began]
            rates.append(_loop_stats(ticks)[0])
        worst = min(rates)
        say(f"{k} sessions: slowest {worst:.2f} Hz")
        if worst < GOAL_HZ * (1 - TOLERANCE):
            break
        held = k
    return held
