"""Lines a person types are each said as themselves: two that reach the server within one step are heard on
two steps in the order typed, never run together into one utterance; a flood is refused by name (the session
is made and stepped on the test thread: the GL context is the process's)."""

from __future__ import annotations

import pytest

from agent_server.config import ServerConfig
from agent_server.live_session import MAX_QUEUED_LINES, LiveSession
from recordings import protocol


def _session() -> tuple[LiveSession, list[protocol.Utterance]]:
    said: list[protocol.Utterance] = []

    def publish(key: str, payload: bytes) -> None:
        if key.endswith("/utterance"):
            said.append(protocol.decode(payload))

    config = ServerConfig(policy="idle", setter_policy="scripted", record_dir="")
    session = LiveSession("lines-000", config, publish, 0)
    session.start(None, "go", "setter")
    return session, said


def test_lines_said_within_one_step_are_heard_one_a_step_in_order():
    session, said = _session()
    try:
        session._step()
        lines = ["lift the purple train", "lift the " + "q" * 60, "go to the bed"]
        carriers = [session.say("setter", line) for line in lines]
        assert carriers == [1, 2, 3], carriers  # the step whose action carries each
        for _ in range(4):
            session._step()
        setter = [(u.step, u.text) for u in said if u.speaker == "setter"]
        # Published after the step that carried it: one step later than the carrier.
        assert setter == [(2, lines[0]), (3, lines[1]), (4, lines[2])], setter
        heard = [text for _, role, text in session.world.transcript if role == "setter"]
        assert heard == lines
    finally:
        session.close()


def test_a_flood_of_lines_is_refused_by_name_and_what_waits_is_still_said():
    session, said = _session()
    try:
        for n in range(MAX_QUEUED_LINES):
            session.say("setter", f"go to the bed {n}")
        with pytest.raises(
            ValueError, match=rf"Say.text: {MAX_QUEUED_LINES} lines of 'setter' are still waiting"
        ):
            session.say("setter", "one too many")
        for _ in range(MAX_QUEUED_LINES + 2):
            session._step()
        texts = [u.text for u in said if u.speaker == "setter"]
        assert texts == [f"go to the bed {n}" for n in range(MAX_QUEUED_LINES)]
        session.say("setter", "and now this")  # the queue drained: lines are taken again
    finally:
        session.close()


def test_a_line_typed_behind_one_that_builds_a_check_is_previewed_as_not_judged_first():
    session, _ = _session()
    try:
        session._step()
        first = session.judging("setter", "go to the bed")
        assert first.get("judging") == "go near the bed", first
        session.say("setter", "go to the bed")
        second = session.judging("setter", "lift the robot")  # typed before the step said the first
        assert second == {"judging": "still the first instruction: go near the bed"}, second
    finally:
        session.close()
