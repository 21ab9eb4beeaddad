"""A SIGKILLed server: its clients hear at once that it is gone, every finished episode is intact and the
open one is recovered by `playroom recordings repair` up to its last durable chunk."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest
from live_testlib import ROOT, running_server, server_log

from playclient import ServerGone, Session
from recordings.reader import SessionReader


def _recordings(*args: str) -> subprocess.CompletedProcess:
    command = [sys.executable, "-m", "playroom_cli.main", "recordings", *args]
    return subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=120)


def _wait_for_file(directory, pattern, timeout=30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if list(directory.glob(pattern)):
            return
        time.sleep(0.1)
    raise AssertionError(f"no {pattern} under {directory} within {timeout} s")


def test_a_killed_server_is_reported_gone_and_its_recording_is_repaired(tmp_path):
    gone = []
    with running_server(tmp_path, "--max-sessions", "1") as (process, endpoint):
        s = Session.connect(endpoint, seed=3, timeout=60.0)
        s.listeners.append(lambda kind, message: gone.append(message) if kind == "gone" else None)
        s.wait_for(lambda st: st.step >= 10, timeout=30)
        s.say("lift the robot")
        finished = s.end(verdict=True)  # episode 0 is finished and saved
        s.wait_for(lambda st: st.episode_id == finished.episode_id and st.step >= 40, timeout=30)
        session_dir = tmp_path / s.session_id
        _wait_for_file(session_dir, "episode-000001.partial/chunk-*.arrow")  # episode 1 has a durable chunk
        played = s.latest.step
        process.send_signal(signal.SIGKILL)
        process.wait(30)
        with pytest.raises(ServerGone, match="server gone"):
            s.wait_for(lambda st: False, timeout=30)  # raises as soon as the liveliness token drops
        with pytest.raises(ServerGone):
            s.say("are you there?")  # refused at once, no 10 s wait for a reply
        s.close()
    assert gone and "server gone" in gone[0], server_log(tmp_path)

    check = _recordings("check", str(session_dir))
    assert check.returncode == 1 and "unfinished episode" in check.stderr, check.stdout + check.stderr
    repair = _recordings("repair", str(session_dir))
    assert repair.returncode == 0 and "episode 1 recovered" in repair.stdout, repair.stdout + repair.stderr
    assert _recordings("check", str(session_dir)).returncode == 0

    first, second = SessionReader(session_dir)
    assert (first.end.reason, first.end.verdict) == ("success", True)
    assert len(first) == first.end.num_steps >= 10 and first.start.room_seed == 3
    assert second.end.reason == "crashed"
    assert 15 <= len(second) <= played + 1  # whole durable chunks only (15 steps each)
    assert second.frames("solver").shape == (len(second), 72, 96, 3)
