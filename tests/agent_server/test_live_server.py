"""A real agent server on loopback, driven through `playclient.Session`: stepping, instructions, verdicts,
recordings, bad input, a vanished client and a second person joining."""

from __future__ import annotations

import json
import struct
import time

import cv2
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from live_testlib import running_server, server_log

from playclient import Session, SessionError
from recordings import live
from recordings.reader import SessionReader


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    record_dir = tmp_path_factory.mktemp("live")
    with running_server(record_dir, "--max-sessions", "4", grace_s=1.0) as (process, endpoint):
        yield process, endpoint, record_dir
    assert process.returncode == 0, f"server exited {process.returncode}:\n{server_log(record_dir)}"


@pytest.fixture
def session(server):
    _, endpoint, _ = server
    s = Session.connect(endpoint, seed=3, timeout=60.0)
    try:
        yield s
    finally:
        s.close()


def _episodes(record_dir, session_id):
    return list(SessionReader(record_dir / session_id))


def _wait_saved(record_dir, session_id, count, timeout=15.0):
    deadline = time.monotonic() + timeout
    index = record_dir / session_id / "session.json"
    while time.monotonic() < deadline:
        if index.exists() and len(json.loads(index.read_text())["episodes"]) >= count:
            return
        time.sleep(0.1)
    raise AssertionError(f"{index}: fewer than {count} episodes saved within {timeout} s")


def test_a_session_steps_and_publishes_three_jpeg_views(session):
    first = session.wait_for(lambda s: s.step >= 5, timeout=10)
    later = session.wait_for(lambda s: s.step >= first.step + 10, timeout=5)
    assert later.episode_id == first.episode_id == 0
    assert set(later.frames) == {"solver", "setter", "overhead"}
    for jpeg in later.frames.values():
        image = cv2.imdecode(np.frombuffer(jpeg, np.uint8), cv2.IMREAD_COLOR)
        assert image.shape == (240, 320, 3) and image.std() > 5  # a room, not a blank frame
    assert later.human_roles == ("setter",)
    assert session.steps_missed == 0


def test_an_instruction_reaches_the_solver_on_the_next_step(session):
    session.wait_for(lambda s: s.step >= 2, timeout=10)
    reply = session.say("lift the robot")
    heard = session.wait_for(lambda s: s.heard.get("solver") == "lift the robot", timeout=5)
    assert heard.step - reply.step == 1
    assert any(u.text == "lift the robot" and u.speaker == "setter" for u in session.utterances)


def test_done_records_the_verdict_seed_and_players(server, session):
    _, _, record_dir = server
    session.wait_for(lambda s: s.step >= 10, timeout=10)
    reply = session.end(verdict=True, success_step=7)
    assert reply.detail["reason"] == "success" and reply.episode_id == 1
    session.wait_for(lambda s: s.episode_id == 1, timeout=5)
    session.end(verdict=False)
    _wait_saved(record_dir, session.session_id, 2)
    first, second = _episodes(record_dir, session.session_id)[:2]
    assert (first.end.reason, first.end.verdict, first.end.success_step) == ("success", True, 7)
    assert (second.end.reason, second.end.verdict) == ("failure", False)
    assert first.start.room_seed == 3 and "policy" in first.start.seeds
    assert first.start.roles["setter"].kind == "human" and first.start.roles["solver"].kind == "scripted"
    assert len(first) == first.end.num_steps >= 10
    assert first.frames("solver").shape[1:] == (72, 96, 3)


def test_a_new_episode_takes_seed_prompt_and_role(session):
    reply = session.new_episode(seed=11, prompt="Ask the other player to lift something", human_role="solver")
    assert reply.detail["room_seed"] == "11"
    step = session.wait_for(
        lambda s: s.episode_id == reply.episode_id and s.human_roles == ("solver",), timeout=5
    )
    assert step.prompt.startswith("Ask the other player")
    session.teleop(move=1, steps=10)  # forward, as the solver now
    with pytest.raises(SessionError, match="played by the agent"):
        session.request(live.Say(session.session_id, "setter", "hi"))


def test_pause_stops_the_step_counter(session):
    session.wait_for(lambda s: s.step >= 3, timeout=10)
    session.pause(True)
    paused = session.wait_for(lambda s: s.paused, timeout=5)
    time.sleep(0.3)
    assert session.wait_for(lambda s: s.paused, timeout=5).step == paused.step
    session.pause(False)
    session.wait_for(lambda s: not s.paused and s.step > paused.step, timeout=5)


def _reframed(payload: bytes, old: bytes, new: bytes, version: int = live.LIVE_VERSION) -> bytes:
    """Returns `payload` with `old` replaced by `new` in its JSON, the header's length fixed up."""
    _, _, kind, _, length = struct.unpack_from("<4sHBBI", payload)
    text = payload[12 : 12 + length].replace(old, new)
    return struct.pack("<4sHBBI", live.MAGIC, version, kind, 0, len(text)) + text + payload[12 + length :]


def test_bad_requests_get_error_replies_and_the_session_goes_on(server, session):
    sid = session.session_id
    good = live.encode(live.Say(sid, "setter", "hello"))
    bad = {
        b"": "header",
        b"garbage!garbage!": "magic",
        _reframed(good, b"", b"", version=99): "version",
        _reframed(good, b'"setter"', b'"judge!"'): "Say.role",
        _reframed(good, b'"hello"', b"42"): "Say.text",
        _reframed(good, b'"hello"', b'"hello","extra":1'): "expected fields",
        b"x" * (live.MAX_REQUEST_BYTES + 1): "at most",
        _reframed(
            live.encode(live.Teleop(sid, "setter", steps=1)), b'"steps":1', b'"steps":100000'
        ): "Teleop.steps",
        live.encode(live.ServerInfo("tst", "scripted", 1)): "not a request",
        live.encode(live.Say(sid + "x", "setter", "x")): "does not match",
    }
    for payload, expected in bad.items():
        with pytest.raises(SessionError, match=expected):
            session.send_raw(payload)
    # An id of this server's form that it does not host.
    with pytest.raises(SessionError, match="no session"):
        session.send_raw(live.encode(live.Say("tst-999", "setter", "hi")), session_id="tst-999")
    # Hostile text is normalised, never fatal; empty text is refused.
    for text in ("x" * 10_000, "\x00\x01\x1b[31m", "😀 ok", "\u202eevil"):
        reply = session.say(text)
        assert len(reply.detail["text"]) <= live.MAX_TEXT_CHARS
    with pytest.raises(SessionError, match="nothing printable"):
        session.say("\x00\x00 \n")
    before = session.wait_for(lambda s: True, timeout=10).step  # the first frame may still be on its way
    session.wait_for(lambda s: s.step > before + 5, timeout=10)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(payload=st.binary(max_size=300))
def test_fuzzed_requests_never_hurt_the_server(session, payload):
    try:
        session.send_raw(live.MAGIC + payload)
    except SessionError:
        pass
    assert session.wait_for(lambda s: True, timeout=10) is not None  # still publishing


def test_a_vanished_client_leaves_a_grace_period_then_the_episode_is_saved(server):
    _, endpoint, record_dir = server
    s = Session.connect(endpoint, timeout=60.0)
    s.wait_for(lambda st: st.step >= 5, timeout=10)
    sid = s.session_id
    s.close(end_session=False)  # no goodbye: only its liveliness token disappears
    _wait_saved(record_dir, sid, 1, timeout=15)
    (episode,) = _episodes(record_dir, sid)
    assert episode.end.reason == "abort" and episode.end.verdict is None and len(episode) >= 5


def test_a_second_person_joins_as_solver(server, session):
    _, endpoint, _ = server
    join = {"join": session.session_id, "invite": session.invite}
    with Session.connect(endpoint, **join, human_role="solver", timeout=30) as other:
        other.wait_for(lambda s: s.human_roles == ("setter", "solver"), timeout=5)
        session.say("go to the door")
        reply = other.say("ok")
        got = session.wait_for(lambda s: s.heard.get("setter") == "ok", timeout=5)
        assert got.step - reply.step == 1
        other.close(end_session=False)
