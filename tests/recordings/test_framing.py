"""The framing both wire formats share: a frame round-trips, and every bad header names its field."""

from __future__ import annotations

import json

import pytest

from recordings import live, protocol
from recordings.framing import HEADER, ProtocolError, frame, unframe


def _framed(kind: int = 2) -> bytes:
    return frame(b"TEST", 3, kind, json.dumps({"n": 1}).encode(), [b"\x01", b"\x02"])


def test_a_frame_round_trips():
    data = _framed()
    kind, doc, body = unframe(memoryview(data), b"TEST", 3, 4, "test")
    assert (kind, doc) == (2, {"n": 1}) and data[body:] == b"\x01\x02"
    assert body == HEADER.size + len(b'{"n": 1}')


@pytest.mark.parametrize(
    "data, match",
    [
        (b"TES", "header: expected at least 12 bytes"),
        (b"NOPE" + _framed()[4:], "header.magic: expected b'TEST'"),
        (
            _framed()[:4] + b"\x04\x00" + _framed()[6:],
            "header.version: this build reads test version 3, got 4",
        ),
        (_framed(kind=4), r"header.kind: expected 0..3, got 4"),
        (_framed()[: HEADER.size + 2], "header.json_length: 8 bytes of JSON declared"),
        (frame(b"TEST", 3, 0, b"{not json", []), "json: expected UTF-8 JSON"),
    ],
)
def test_bad_headers_are_refused_by_field(data, match):
    with pytest.raises(ProtocolError, match=match):
        unframe(memoryview(data), b"TEST", 3, 4, "test")


def test_both_formats_raise_the_one_error_and_tell_each_other_apart():
    assert protocol.ProtocolError is live.ProtocolError is ProtocolError
    start = protocol.encode(protocol.EpisodeEnd(episode_id=0, num_steps=3, reason="success"))
    with pytest.raises(ProtocolError, match="not a Playroom live message"):
        live.decode(start)
    assert live.request_name(start) == "unknown"
