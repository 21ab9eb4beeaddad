"""The framing both wire formats share: a frame round-trips, and every bad header names its field."""

from __future__ import annotations

import dataclasses
import json

import pytest

from recordings import live, protocol
from recordings.framing import HEADER, BlobPayload, Codec, ProtocolError, frame, unframe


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


def test_one_codec_carries_both_formats():
    assert isinstance(protocol.CODEC, Codec) and isinstance(live.CODEC, Codec)
    for module in (protocol, live):
        assert not hasattr(module, "_to_json") and not hasattr(module, "_from_json")
    pause = live.encode(live.Pause("s1", True))
    assert live.CODEC.kind_of(pause) is live.Pause and protocol.CODEC.kind_of(pause) is None
    assert live.CODEC.kind_of(b"PLRL") is None


def test_a_codec_round_trips_its_payload_and_refuses_what_its_format_does_not_allow():
    @dataclasses.dataclass(frozen=True)
    class Note:
        x: float
        data: bytes

    codec = Codec(b"TEST", 1, (Note,), "test", BlobPayload(), finite=True)
    data = codec.encode(Note(0.5, b"\x00\x01"))
    assert codec.decode(data) == Note(0.5, b"\x00\x01")
    with pytest.raises(ProtocolError, match="not finite"):
        codec.encode(Note(float("nan"), b""))
    with pytest.raises(ProtocolError, match="at most 10 are accepted"):
        codec.decode(data, max_bytes=10)
    with pytest.raises(ProtocolError, match="json.blobs"):
        codec.decode(data + b"x")
