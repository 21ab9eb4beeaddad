"""An agent setter that keeps talking is bounded: after its first line in an episode, its further lines are
held back for `ServerConfig.setter_hold_s` seconds of play unless the solver speaks (the session is made and
stepped on the test thread: the GL context is the process's)."""

from __future__ import annotations

import pytest

from agent_server.config import ServerConfig
from agent_server.live_session import LiveSession
from recordings import protocol
from recordings.live import NewEpisode
from sim.actions import AvatarAction

HOLD_S, HZ = 1.0, 30  # a hold of 30 steps


class Chatty:
    """An agent setter that gives a new instruction every step, as the bundled one did every few seconds."""

    prompt_text = "go"

    def __init__(self) -> None:
        self.n = 0

    def act(self, observation, scene) -> AvatarAction:
        self.n += 1
        return AvatarAction(move=1, say=f"go to the bed {self.n}")


def _session(hold_s: float) -> tuple[LiveSession, list[protocol.Utterance]]:
    said: list[protocol.Utterance] = []

    def publish(key: str, payload: bytes) -> None:
        if key.endswith("/utterance"):
            said.append(protocol.decode(payload))

    config = ServerConfig(policy="idle", setter_policy="scripted", record_dir="", setter_hold_s=hold_s)
    session = LiveSession("hold-000", config, publish, 0)
    session.start(None, "go", "solver")
    session._players["setter"] = Chatty()
    return session, said


def _setter_lines(said: list[protocol.Utterance]) -> list[tuple[int, str]]:
    return [(u.step, u.text) for u in said if u.speaker == "setter"]


def test_an_agent_setters_further_lines_wait_for_the_hold():
    session, said = _session(HOLD_S)
    try:
        for _ in range(70):
            session._step()
        lines = _setter_lines(said)
        # Said at steps 0, 30 and 60 (published one step later), and nothing in between.
        assert [step for step, _ in lines] == [1, 31, 61], lines
        assert lines[0][1] == "go to the bed 1"
        # What the solver heard is what was said: the held-back lines never reach the world.
        heard = [text for _, role, text in session.world.transcript if role == "setter"]
        assert heard == [text for _, text in lines]
        assert session._setter_held == 70 - 3
    finally:
        session.close()


def test_the_solver_speaking_lets_the_setters_next_line_through():
    session, said = _session(HOLD_S)
    try:
        for _ in range(5):
            session._step()
        session.say("solver", "which bed?")
        for _ in range(5):
            session._step()
        steps = [step for step, _ in _setter_lines(said)]
        # The first line at step 0; the solver speaks at step 5, so the setter's line at step 5 goes through.
        assert steps == [1, 6], steps
    finally:
        session.close()


def test_a_hold_of_zero_holds_nothing_back_and_a_new_episode_starts_afresh():
    session, said = _session(0.0)
    try:
        for _ in range(4):
            session._step()
        assert len(_setter_lines(said)) == 4
    finally:
        session.close()
    session, said = _session(HOLD_S)
    try:
        for _ in range(3):
            session._step()
        session.new_episode(NewEpisode(session_id=session.session_id))
        session._players["setter"] = Chatty()
        session._step()
        assert [u.episode_id for u in said if u.speaker == "setter"] == [0, 1]
    finally:
        session.close()


def test_a_bad_hold_names_the_field():
    with pytest.raises(ValueError, match="ServerConfig.setter_hold_s: -1; need seconds in 0..3600"):
        ServerConfig(policy="scripted", setter_hold_s=-1)
