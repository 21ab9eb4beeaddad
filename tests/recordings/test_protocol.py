"""Exact wire round trips of every message, and clear errors for bad bytes and versions."""

import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from recordings_testlib import assert_steps_equal

from recordings import protocol as p

texts = st.text(max_size=40)
ints = st.integers(-(2**62), 2**62)
floats = st.floats(allow_nan=False, width=64)
f32 = st.floats(-1, 1, width=32)


@st.composite
def avatar_states(draw):
    return p.AvatarState(
        move=draw(st.integers(0, 8)),
        look=draw(hnp.arrays(np.float32, 2, elements=f32)),
        grab=draw(st.booleans()),
        say=draw(texts),
        held=draw(st.integers(-1, 2**15 - 1)),
        pos_m=draw(hnp.arrays(np.float32, 3, elements=st.floats(-100, 100, width=32))),
        yaw_rad=draw(st.floats(-4, 4, width=32)),
        pitch_rad=draw(st.floats(-2, 2, width=32)),
        visible=draw(hnp.arrays(np.int16, st.integers(0, 6), elements=st.integers(0, 2**15 - 1))),
    )


@st.composite
def steps(draw):
    nq, nv = draw(st.integers(0, 30)), draw(st.integers(0, 30))
    cameras = draw(st.lists(st.sampled_from(["setter", "solver", "overhead"]), unique=True, max_size=3))
    return p.Step(
        episode_id=draw(st.integers(0, 10**6)),
        step=draw(st.integers(0, 10**9)),
        sim_time_s=draw(floats),
        qpos=draw(hnp.arrays(np.float64, nq, elements=floats)),
        qvel=draw(hnp.arrays(np.float64, nv, elements=floats)),
        avatars={role: draw(avatar_states()) for role in p.ROLES},
        task_check=draw(st.none() | texts),
        frames={c: draw(hnp.arrays(np.uint8, (4, 5, 3))) for c in cameras},
    )


roles = st.builds(
    p.RoleInfo,
    kind=st.sampled_from(p.ROLE_KINDS),
    name=texts,
    checkpoint_sha256=st.none() | st.text("0123456789abcdef", min_size=64, max_size=64),
)
episode_starts = st.builds(
    p.EpisodeStart,
    session_id=st.text("abc-_.0123", min_size=1, max_size=10),
    episode_id=st.integers(0, 10**6),
    room_seed=ints,
    roomspec_json=texts,
    prompt=texts,
    modifier=texts,
    roles=st.fixed_dictionaries({r: roles for r in p.ROLES}),
    nq=st.integers(0, 100),
    nv=st.integers(0, 100),
    cameras=st.lists(st.sampled_from(["setter", "solver", "overhead"]), unique=True).map(tuple),
    start_time_unix_s=floats,
    seeds=st.dictionaries(texts, ints, max_size=3),
)
others = st.one_of(
    st.builds(
        p.Utterance,
        episode_id=st.integers(0, 9),
        step=st.integers(0, 99),
        speaker=st.sampled_from(p.ROLES),
        text=texts,
        time_unix_s=floats,
    ),
    st.builds(
        p.TaskCheck,
        episode_id=st.integers(0, 9),
        step=st.integers(0, 99),
        state=texts,
        success=st.none() | st.booleans(),
    ),
    st.builds(
        p.EpisodeEnd,
        episode_id=st.integers(0, 9),
        num_steps=st.integers(0, 99),
        reason=st.sampled_from(p.END_REASONS),
        end_time_unix_s=floats,
        verdict=st.none() | st.booleans(),
        success_step=st.none() | st.integers(0, 99),
        task_success=st.none() | st.booleans(),
    ),
    st.builds(
        p.Rating,
        episode_id=st.integers(0, 9),
        rater=texts,
        success=st.booleans(),
        success_step=st.none() | st.integers(0, 99),
        time_unix_s=floats,
    ),
    episode_starts,
)


@settings(max_examples=60, deadline=None)
@given(steps())
def test_step_round_trips_exactly(step):
    assert_steps_equal(p.decode(p.encode(step)), step)


@settings(max_examples=100, deadline=None)
@given(others)
def test_scalar_messages_round_trip_exactly(message):
    decoded = p.decode(p.encode(message))
    assert type(decoded) is type(message)
    assert p.to_json_dict(decoded) == p.to_json_dict(message)


@settings(max_examples=50, deadline=None)
@given(
    st.builds(
        p.AvatarAction,
        role=st.sampled_from(p.ROLES),
        move=st.integers(0, 8),
        look=hnp.arrays(np.float32, 2, elements=f32),
        grab=st.booleans(),
        say=texts,
    )
)
def test_action_round_trips_exactly(action):
    got = p.decode(p.encode(action))
    assert (got.role, got.move, got.grab, got.say) == (action.role, action.move, action.grab, action.say)
    np.testing.assert_array_equal(got.look, action.look)


def _action_bytes() -> bytes:
    return p.encode(p.AvatarAction(role="solver", move=3, look=np.array([0.5, -0.25]), say="hi"))


def test_unknown_version_is_refused_by_name():
    data = bytearray(_action_bytes())
    struct.pack_into("<H", data, 4, p.PROTOCOL_VERSION + 1)
    with pytest.raises(p.ProtocolError, match="header.version"):
        p.decode(bytes(data))


@pytest.mark.parametrize(
    "mutate, field",
    [
        (lambda b: b"XXXX" + b[4:], "header.magic"),
        (lambda b: b[:5], "header"),
        (lambda b: b[:20], "header.json_length"),
        (lambda b: b[:6] + bytes([99]) + b[7:], "header.kind"),
        (lambda b: b[:12] + b"[" + b[13:], "json"),
    ],
)
def test_malformed_bytes_raise_protocol_error_naming_the_field(mutate, field):
    with pytest.raises(p.ProtocolError, match=field):
        p.decode(mutate(_action_bytes()))


def test_truncated_array_payload_is_refused():
    data = p.encode(p.Step(0, 0, 0.0, np.zeros(4), np.zeros(3), {r: p.AvatarState() for r in p.ROLES}))
    with pytest.raises(p.ProtocolError, match=r"arrays\[\d\]\.offset"):
        p.decode(data[:-8])


def test_every_truncation_raises_protocol_error_never_something_else():
    data = _action_bytes()
    for n in range(len(data)):
        with pytest.raises(p.ProtocolError):
            p.decode(data[:n])


@pytest.mark.parametrize(
    "build, field",
    [
        (lambda: p.AvatarAction(role="referee"), "AvatarAction.role"),
        (lambda: p.AvatarAction(role="solver", move=9), "AvatarAction.move"),
        (lambda: p.AvatarAction(role="solver", look=[2.0, 0.0]), "AvatarAction.look"),
        (lambda: p.AvatarAction(role="solver", look=[0.0]), "AvatarAction.look"),
        (lambda: p.AvatarState(held=-2), "AvatarState.held"),
        (lambda: p.RoleInfo(kind="robot"), "RoleInfo.kind"),
        (lambda: p.RoleInfo(kind="policy", checkpoint_sha256="abc"), "RoleInfo.checkpoint_sha256"),
        (lambda: p.EpisodeEnd(0, 1, reason="bored"), "EpisodeEnd.reason"),
        (
            lambda: p.Step(
                0,
                0,
                0.0,
                [0.0],
                [0.0],
                {r: p.AvatarState() for r in p.ROLES},
                frames={"solver": np.zeros((2, 2, 3), np.float32)},
            ),
            r"Step.frames\['solver'\]",
        ),
        (lambda: p.Step(0, 0, 0.0, [0.0], [0.0], {"setter": p.AvatarState()}), "Step.avatars"),
    ],
)
def test_bad_fields_name_the_field_and_the_allowed_values(build, field):
    with pytest.raises(p.ProtocolError, match=field):
        build()


def test_wrong_field_type_on_the_wire_is_refused():
    data = _action_bytes()
    patched = data.replace(b'"move":3', b'"move":"3"')
    patched = patched[:8] + struct.pack("<I", struct.unpack_from("<I", data, 8)[0] + 2) + patched[12:]
    with pytest.raises(p.ProtocolError, match="AvatarAction.move"):
        p.decode(patched)


def test_key_expressions_are_filled_per_session():
    assert p.KEY_EPISODE_START.format(session="s1") == "playroom/s1/episode/start"
    assert p.KEY_UTTERANCE.format(session="s1") == "playroom/s1/utterance"


def test_deeply_nested_json_is_a_protocol_error_not_a_crash():
    import struct

    from recordings.protocol import MAGIC, PROTOCOL_VERSION, ProtocolError, decode

    text = b"[" * 100_000 + b"]" * 100_000
    data = struct.pack("<4sHBBI", MAGIC, PROTOCOL_VERSION, 0, 0, len(text)) + text
    with pytest.raises(ProtocolError, match="json"):
        decode(data)
