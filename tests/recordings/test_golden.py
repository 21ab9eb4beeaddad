"""Golden files: this build writes the bytes an earlier build wrote, and reads back what it wrote.

The files in tests/recordings/golden/ were written by `tests/recordings/golden_messages.py`; regenerate them
only when a format version changes.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from golden_messages import (
    SESSION,
    SESSION_ID,
    WIRE,
    live_messages,
    protocol_messages,
    session_episode,
    session_ratings,
    write_golden,
)
from recordings_testlib import assert_steps_equal

from recordings import live, protocol
from recordings.reader import SessionReader

WIRE_BYTES = json.loads(WIRE.read_text())


@pytest.mark.parametrize(("codec", "messages"), [(protocol, protocol_messages), (live, live_messages)])
def test_every_message_encodes_to_the_golden_bytes(codec, messages):
    golden = [bytes.fromhex(h) for h in WIRE_BYTES[codec.__name__.split(".")[-1]]]
    assert [codec.encode(m) for m in messages()] == golden


@pytest.mark.parametrize(("codec", "messages"), [(protocol, protocol_messages), (live, live_messages)])
def test_golden_bytes_decode_to_the_messages(codec, messages):
    golden = [bytes.fromhex(h) for h in WIRE_BYTES[codec.__name__.split(".")[-1]]]
    for data, want in zip(golden, messages(), strict=True):
        got = codec.decode(data)
        assert type(got) is type(want)
        assert codec.encode(got) == data
        if isinstance(want, protocol.Step) and want.frames:
            assert_steps_equal(got, want)


def test_the_golden_session_reads_back_exactly():
    session = SessionReader(SESSION)
    episodes = list(session)
    assert [e.start.episode_id for e in episodes] == [0, 1]
    for episode in episodes:
        start, steps, end = session_episode(episode.start.episode_id)
        assert protocol.to_json_dict(episode.start) == protocol.to_json_dict(start)
        assert protocol.to_json_dict(episode.end) == protocol.to_json_dict(end)
        assert len(episode) == len(steps)
        for got, want in zip(episode, steps, strict=True):
            assert_steps_equal(got, want)
    want = [protocol.to_json_dict(r) | {"session_id": SESSION_ID} for r in session_ratings()]
    got = [protocol.to_json_dict(r) for r in session.ratings()]
    assert sorted(got, key=json.dumps) == sorted(want, key=json.dumps)


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_the_session_writes_to_the_golden_files(tmp_path):
    write_golden(tmp_path)
    assert _files(tmp_path / "session") == _files(SESSION)
    assert (tmp_path / "wire.json").read_text() == WIRE.read_text()
