"""`recordings.live`: exact round trips, named errors, a fuzzed decoder that only ever raises ProtocolError."""

from __future__ import annotations

import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recordings import live
from recordings.protocol import ProtocolError

EXAMPLES = [
    live.ServerInfoRequest("c1"),
    live.OpenSession("c1", "solver", 7, "Ask the other player to lift something"),
    live.JoinSession("s-001", "c2", "solver", "0123abcd"),
    live.NewEpisode("s-001", None, "", True, '{"seed": 1}', "setter"),
    live.EndEpisode("s-001", True, 12, "k-3f_9"),
    live.EndEpisode("s-001", None),
    live.Pause("s-001", True),
    live.Say("s-001", "setter", "lift the red duck 😀"),
    live.Teleop("s-001", "solver", 3, (0.5, -1.0), True, 6),
    live.DrawPrompt("s-001"),
    live.CloseSession("s-001", "c1", "a" * live.MAX_SECRET_CHARS),
    live.Reply(False, "Say", "Say.role: no", "s-001", 2, 40, {"text": "hi"}),
    live.ServerInfo("srv", "scripted", 4, ("srv-001", "srv-002"), 1),
    live.LiveStep(
        "s-001",
        0,
        5,
        0.16,
        1.7e9,
        False,
        {"solver": b"\xff\xd8jpeg", "overhead": b""},
        {"solver": "hi", "setter": ""},
        {"solver": 1},
        {"solver": (0.25, 0.0)},
        {"solver": False},
        {"solver": -1},
        "pending",
        "waiting",
        "Ask",
        ("setter",),
        29.97,
        {"noop_prob": 0.5},
    ),
]


def _fields(message):
    return {name: getattr(message, name) for name in message.__dataclass_fields__}


@pytest.mark.parametrize("message", EXAMPLES, ids=lambda m: type(m).__name__)
def test_every_message_round_trips_exactly(message):
    decoded = live.decode(live.encode(message))
    assert type(decoded) is type(message)
    assert _fields(decoded) == _fields(message)


def test_every_kind_has_an_example():
    assert {type(m) for m in EXAMPLES} == set(live.LIVE_KINDS)


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: live.Say("s 1", "setter", "x"), "Say.session_id"),
        (lambda: live.Say("s1", "judge", "x"), "Say.role"),
        (lambda: live.Say("s1", "setter", 3), "Say.text"),
        (lambda: live.Teleop("s1", "setter", move=9), "Teleop.move"),
        (lambda: live.Teleop("s1", "setter", look=(2.0, 0.0)), "Teleop.look"),
        (lambda: live.Teleop("s1", "setter", steps=0), "Teleop.steps"),
        (lambda: live.OpenSession("c1", seed=-1), "OpenSession.seed"),
        (lambda: live.EndEpisode("s1", verdict="yes"), "EndEpisode.verdict"),
        (lambda: live.Say("s1", "setter", "x", session_key="k" * 65), "Say.session_key"),
        (lambda: live.Teleop("s1", "setter", session_key="ké"), "Teleop.session_key"),
        (lambda: live.Teleop("s 1", "setter"), "Teleop.session_id"),
        (lambda: live.JoinSession("s1", "c1", invite="a b"), "JoinSession.invite"),
        (lambda: live.LiveStep("s1", 0, 0, float("nan"), 0.0), "LiveStep.sim_time_s"),
    ],
)
def test_bad_fields_name_themselves(make, field):
    with pytest.raises(ProtocolError, match=field.replace(".", r"\.")):
        make()


def test_a_bad_secret_is_not_echoed_in_the_error():
    with pytest.raises(ProtocolError) as caught:
        live.Say("s1", "setter", "x", session_key="secret with spaces")
    assert "secret" not in str(caught.value).replace("Say.session_key", "")


def test_bad_bytes_are_refused_with_the_reason():
    good = live.encode(live.Pause("s1", True))
    with pytest.raises(ProtocolError, match="header.magic"):
        live.decode(b"PLRM" + good[4:])
    with pytest.raises(ProtocolError, match=f"live version {live.LIVE_VERSION}, got 9"):
        live.decode(good[:4] + struct.pack("<H", 9) + good[6:])
    with pytest.raises(ProtocolError, match="header.kind"):
        live.decode(good[:6] + bytes([200]) + good[7:])
    with pytest.raises(ProtocolError, match="json.blobs"):
        live.decode(good + b"trailing")
    with pytest.raises(ProtocolError, match="at most 10 are accepted"):
        live.decode(good, max_bytes=10)
    assert live.request_name(good) == "Pause" and live.request_name(b"junk") == "unknown"


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=400))
def test_fuzzed_bytes_only_ever_raise_protocol_errors(data):
    for payload in (
        data,
        live.MAGIC + struct.pack("<HBB", live.LIVE_VERSION, data[0] % 14 if data else 0, 0) + data,
    ):
        try:
            live.decode(payload)
        except ProtocolError:
            pass


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(EXAMPLES), st.integers(0, 10_000), st.integers(0, 255))
def test_flipped_bytes_only_ever_raise_protocol_errors(message, position, value):
    data = bytearray(live.encode(message))
    data[position % len(data)] = value
    try:
        live.decode(bytes(data))
    except ProtocolError:
        pass


@given(st.text(max_size=3000))
def test_normalised_text_is_one_short_printable_line(text):
    out = live.normalise_text(text)
    assert len(out) <= live.MAX_TEXT_CHARS
    assert out == out.strip() and "\n" not in out and "\x00" not in out
    assert live.normalise_text(out) == out
