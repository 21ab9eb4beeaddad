"""Sessions only their players control: a stranger's requests on someone else's session are refused by name
and change nothing; the owner and a player invited with the owner's code are not refused."""

from __future__ import annotations

import dataclasses
import json
import time

import pytest
from live_testlib import running_server, server_log

from playclient import Session, SessionError
from playclient.commands import Commands
from recordings import live
from recordings.reader import SessionReader


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    record_dir = tmp_path_factory.mktemp("access")
    with running_server(record_dir, "--max-sessions", "4", grace_s=1.0) as (process, endpoint):
        yield process, endpoint, record_dir
    assert process.returncode == 0, f"server exited {process.returncode}:\n{server_log(record_dir)}"


def _saved_episodes(record_dir, session_id, count, timeout=20.0):
    """Returns the session's saved episodes once `count` are in its index."""
    index = record_dir / session_id / "session.json"
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if index.exists() and len(json.loads(index.read_text())["episodes"]) >= count:
            return list(SessionReader(record_dir / session_id))
        time.sleep(0.1)
    raise AssertionError(f"{index}: fewer than {count} episodes saved within {timeout} s")


def test_a_stranger_is_refused_every_session_request_and_the_session_is_unchanged(server):
    _, endpoint, _ = server
    with (
        Session.connect(endpoint, seed=3, timeout=60.0) as owner,
        Session.connect(endpoint, seed=4, timeout=60.0) as stranger,
    ):
        sid = owner.session_id
        before = owner.wait_for(lambda s: s.step >= 5, timeout=20)
        seen: list[live.LiveStep] = []
        owner.listeners.append(lambda kind, message: seen.append(message) if kind == "step" else None)
        requests = [
            live.Say(sid, "setter", "lift the robot"),
            live.Teleop(sid, "setter", move=1, steps=60),
            live.Pause(sid, True),
            live.NewEpisode(sid, seed=9, prompt="Ask the other player to lift something"),
            live.EndEpisode(sid, verdict=False),
            live.DrawPrompt(sid),
            live.CloseSession(sid, stranger.client_id),
        ]
        # No key at all, and the stranger's own (valid, for its own session) key.
        for message in requests:
            name = type(message).__name__
            for key, reason in (("", "missing"), (stranger._session_key, f"not the key of session {sid}")):
                payload = live.encode(dataclasses.replace(message, session_key=key))
                with pytest.raises(SessionError, match=f"{name}.session_key: {reason}"):
                    stranger.send_raw(payload, session_id=sid)
        for invite, reason in (("", "missing"), (stranger.invite, "not the invite code")):
            with pytest.raises(SessionError, match=f"JoinSession.invite: {reason}"):
                Session.connect(endpoint, join=sid, invite=invite, human_role="solver", timeout=30.0)

        after = owner.wait_for(lambda s: s.step >= before.step + 20, timeout=10)
        assert after.episode_id == before.episode_id == owner.episode_id == 0
        assert not after.paused and after.human_roles == ("setter",) and after.prompt == before.prompt
        assert owner.episodes_ended == [] and owner.utterances == []
        assert seen and all(s.move.get("setter", 0) == 0 and not s.heard.get("solver") for s in seen)
        # The session is still the owner's to drive.
        reply = owner.say("go to the door")
        assert (
            owner.wait_for(lambda s: s.heard.get("solver") == "go to the door", timeout=5).step
            == reply.step + 1
        )


def test_a_strangers_liveliness_token_does_not_keep_a_session_alive(server):
    _, endpoint, record_dir = server
    with Session.connect(endpoint, seed=5, timeout=60.0) as stranger:
        owner = Session.connect(endpoint, seed=3, timeout=60.0)
        sid = owner.session_id
        owner.wait_for(lambda s: s.step >= 5, timeout=20)
        token = live.KEY_CLIENT_ALIVE.format(session=sid, client="squatter")
        squatter = stranger._z.liveliness().declare_token(token)
        try:
            owner.close(end_session=False)  # the owner vanishes; only the stranger's token is left
            (episode,) = _saved_episodes(record_dir, sid, 1)
            assert episode.end.reason == "abort"
        finally:
            squatter.undeclare()


def test_the_owner_and_an_invited_player_drive_the_session(server):
    _, endpoint, record_dir = server
    owner = Session.connect(endpoint, seed=3, timeout=60.0)
    sid = owner.session_id
    owner.wait_for(lambda s: s.step >= 2, timeout=20)
    printed: list[str] = []
    Commands(owner, out=printed.append).run("/invite")
    assert owner.invite in printed[0] and f"--join {sid} --invite {owner.invite} --role solver" in printed[1]

    owner.say("lift the robot")
    owner.teleop(move=1, steps=5)
    owner.pause(True)
    owner.pause(False)
    owner.draw_prompt()
    assert owner.end(verdict=True).detail["reason"] == "success"
    with Session.connect(endpoint, join=sid, invite=owner.invite, human_role="solver", timeout=30.0) as guest:
        guest.wait_for(lambda s: s.human_roles == ("setter", "solver"), timeout=10)
        reply = guest.say("which one?")
        assert (
            guest.wait_for(lambda s: s.heard.get("setter") == "which one?", timeout=5).step == reply.step + 1
        )
        guest.teleop(move=2, steps=5)
        guest.pause(True)
        guest.pause(False)
        guest.draw_prompt()
        assert guest.end(verdict=False).detail["reason"] == "failure"
        guest.new_episode(seed=11)
        owner.new_episode(seed=12)
        owner.close(end_session=False)
        # A player may close the session (the server saves the open episode).
    episodes = _saved_episodes(record_dir, sid, 5)
    assert [(e.end.reason, e.end.verdict) for e in episodes] == [
        ("success", True),
        ("failure", False),
        ("abort", None),
        ("abort", None),
        ("abort", None),
    ]
