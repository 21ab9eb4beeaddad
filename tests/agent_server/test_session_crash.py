"""A live session survives a crashing step (the episode is saved as "crashed", a new one starts), and a
crash it cannot recover from stops that session only: the stepper goes on ticking the others (sessions are
made and stepped on the test thread: the GL context is the process's)."""

from __future__ import annotations

import time

from agent_server.config import ServerConfig
from agent_server.live_session import LiveSession
from agent_server.stepper import Stepper
from recordings.protocol import KEY_EPISODE_END

CONFIG = ServerConfig(policy="scripted", record_dir="", server_id="crash")


def _session(index: int) -> LiveSession:
    published: list[str] = []
    session = LiveSession(f"crash-{index:03d}", CONFIG, lambda key, payload: published.append(key), index)
    session.published = published  # type: ignore[attr-defined]
    session.start(None, "", "setter")
    return session


def _boom() -> None:
    raise RuntimeError("a bug in one step")


def test_a_crashing_step_saves_the_episode_and_starts_a_new_one():
    session = _session(0)
    try:
        session._step = _boom
        session.tick()
        assert session.episode_id == 1 and not session.failed
        assert KEY_EPISODE_END.format(session=session.session_id) in session.published
    finally:
        session.close()


def test_an_unrecoverable_session_stops_stepping_without_raising():
    session = _session(1)
    try:
        session._step = _boom
        session._start_episode = lambda *args: _boom()
        session.tick()  # the step fails, and so does starting a new episode
        assert session.failed
        session._end_episode = lambda *args, **kwargs: _boom()
        session.tick()  # a failed session no longer steps (nothing is called), and never raises
    finally:
        del session._end_episode
        session.close()


class _Ticking:
    def __init__(self, fail: bool) -> None:
        self.fail, self.ticks = fail, 0

    def tick(self) -> None:
        self.ticks += 1
        if self.fail:
            raise RuntimeError("tick raised")


def test_the_stepper_goes_on_when_a_tick_raises():
    broken, healthy = _Ticking(True), _Ticking(False)
    stepper = Stepper(60)
    stepper.sessions.update(broken=broken, healthy=healthy)
    stepper.start()
    try:
        deadline = time.monotonic() + 30
        while healthy.ticks < 10 and time.monotonic() < deadline:
            time.sleep(0.02)
    finally:
        stepper.stop()
    assert broken.ticks >= 10 and healthy.ticks >= 10
