"""The play client: what typed lines do, script files, its light imports, and `playroom play --script`."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from playclient.commands import Commands, parse_script
from recordings.reader import SessionReader

ROOT = Path(__file__).resolve().parents[2]


class FakeSession:
    """Records the calls `Commands` makes."""

    def __init__(self) -> None:
        self.calls, self.listeners, self.latencies_ms = [], [], []
        self.role, self.session_id, self.episode_id, self.latest = "setter", "s-001", 0, None

    def _reply(self, **detail):
        return SimpleNamespace(episode_id=1, step=3, detail=detail)

    def say(self, text):
        self.calls.append(("say", text))
        return self._reply(text=text)

    def new_episode(self, **kw):
        self.calls.append(("new_episode", kw))
        return self._reply(room_seed="5")

    def end(self, verdict, success_step=None):
        self.calls.append(("end", verdict, success_step))
        return self._reply(ended_episode="0", reason="success")

    def pause(self, paused):
        self.calls.append(("pause", paused))

    def draw_prompt(self):
        self.calls.append(("draw_prompt",))
        return self._reply(prompt="Ask the other player to lift something", modifier="")

    def teleop(self, **kw):
        self.calls.append(("teleop", kw))


def test_lines_become_requests():
    session, printed = FakeSession(), []
    commands = Commands(session, out=printed.append)
    for line in ["lift the duck", "/new 5 Ask to lift", "/new", "/done 40", "/fail", "/pause", "/pause"]:
        assert commands.run(line)
    assert commands.run("/teleop forward 10") and commands.run("/teleop grab")
    assert commands.run("/role solver") and commands.run("/prompt")
    assert not commands.run("/quit")
    assert session.calls == [
        ("say", "lift the duck"),
        ("new_episode", {"seed": 5, "prompt": "Ask to lift"}),
        ("new_episode", {"seed": None, "prompt": ""}),
        ("end", True, 40),
        ("end", False, None),
        ("pause", True),
        ("pause", False),
        ("teleop", {"move": 1, "steps": 10}),
        ("teleop", {"grab": True}),
        ("new_episode", {"human_role": "solver"}),
        ("draw_prompt",),
    ]
    assert any("lift something" in p for p in printed)


def test_bad_lines_print_a_reason_and_carry_on():
    session, printed = FakeSession(), []
    commands = Commands(session, out=printed.append)
    for line in ["/bogus", "/role judge", "/teleop fly", "/teleop"]:
        assert commands.run(line)
    assert session.calls == [] and len(printed) == 4
    assert "/help" in printed[0] and "allowed" in printed[2]
    assert commands.run("/help") and "/teleop" in printed[-1]


def test_scripts_are_timed_lines():
    text = "# comment\n1.5 lift the duck\n+0.5 /done\n\n0.2 hello\n"
    assert parse_script(text) == [(0.2, "hello"), (1.5, "lift the duck"), (2.0, "/done")]
    with pytest.raises(ValueError, match="line 1"):
        parse_script("soon lift the duck")


def test_the_client_imports_no_simulator_or_torch():
    code = (
        "import sys, time; t = time.perf_counter(); "
        "import playclient, playclient.cli, playclient.commands, playclient.viewer, playclient.terminal; "
        "bad = [m for m in ('mujoco', 'torch', 'sim', 'training', 'agent_server') if m in sys.modules]; "
        "print(bad, round(time.perf_counter() - t, 2))"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("[] "), result.stdout


def test_play_runs_a_script_against_its_own_server(tmp_path):
    script = tmp_path / "script.txt"
    script.write_text("0.5 lift the robot\n+1 /done\n+0.5 /quit\n")
    record = tmp_path / "rec"
    command = [sys.executable, "-m", "playroom_cli.main", "play", "--viewer", "none", "--seed", "3"]
    command += ["--script", str(script), "--record", str(record)]
    result = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "episode 0 saved (success)" in result.stdout and "agent server stopped (0)" in result.stdout
    # The first episode is announced at connect (its EpisodeStart went out before the client subscribed),
    # the next one when it starts.
    out = result.stdout
    assert (
        out.index("[episode 0 in room 3, 120 s]") < out.index("episode 0 saved") < out.index("[episode 1 in")
    )
    (session_dir,) = [p for p in record.iterdir() if p.is_dir()]
    episodes = list(SessionReader(session_dir))
    assert [e.end.reason for e in episodes] == ["success", "abort"]
    assert episodes[0].end.verdict is True and episodes[0].start.room_seed == 3
