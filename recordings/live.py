"""The live-session messages: control requests and replies, viewer frames, and the keys they travel on.

`recordings.protocol` carries what a recording stores (episode start and end, steps, utterances, task
checks); this module adds what only a live session needs: a client asks a server for a session and
drives it (`OpenSession`, `NewEpisode`, `Say`, `Teleop`, `EndEpisode`, `Pause`, ...), the server answers
every request with a `Reply`, and publishes one `LiveStep` per step with JPEG frames at viewer size.

Wire encoding (version `LIVE_VERSION`; `CODEC`, the codec `recordings.framing` gives both formats),
little-endian:

    offset  size  field
    0       4     magic b"PLRL"
    4       2     live protocol version, uint16
    6       1     message kind, uint8 (index into `LIVE_KINDS`; append only)
    7       1     reserved, 0
    8       4     JSON length L, uint32
    12      L     UTF-8 JSON: {"fields": {...}, "blobs": [n0, n1, ...]}
    12+L    ...   the blobs' bytes, back to back; in "fields" a bytes value is {"$blob": i}

No pickle: decoding builds only the dataclasses below from JSON scalars and byte blobs, checks every
field's type and range, and raises `ProtocolError` naming the field and what is allowed.

Who may drive a session: `OpenSession`'s reply gives the opener a secret `session_key` (in `Reply.detail`)
and an `invite` code to pass on; every later request on the session carries the key (`session_key`), and
`JoinSession` the invite, or the server refuses it (docs/networking.md, "Who may drive a session").
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
import unicodedata
from dataclasses import dataclass, field
from typing import Any

from recordings.framing import NOT_A_LEAF, BlobPayload, Codec, ProtocolError, fields_of
from recordings.framing import check as _check
from recordings.framing import fail as _fail
from recordings.protocol import MOVES, ROLES

LIVE_VERSION = 2
"""2: session requests carry `session_key`, `JoinSession` an `invite` (v1 had neither)."""
MAGIC = b"PLRL"

MAX_REQUEST_BYTES = 64 * 1024
"""Largest control request a server decodes; bigger payloads get an error reply without being parsed."""
MAX_TEXT_CHARS = 500
"""Utterances are cut to this many characters after normalising (the paper's chat lines are short)."""
MAX_TELEOP_STEPS = 90
"""A teleop action is held for at most this many steps (3 s at 30 Hz)."""
MAX_INTERNAL_VALUES = 64
"""A policy internal that is a vector (a distribution over moves, ...) has at most this many values."""
MAX_SECRET_CHARS = 64
"""A session key or an invite code is at most this many ASCII letters, digits, '-' or '_'."""

# Liveliness tokens (announcements): a server, each of its sessions, each client attached to a session.
KEY_SERVER_ALIVE = "playroom/live/server/{server}"
KEY_SESSION_ALIVE = "playroom/live/session/{session}"
KEY_CLIENT_ALIVE = "playroom/live/client/{session}/{client}"
# Queryables: a server's requests (`OpenSession`, `ServerInfoRequest`) and one session's requests.
KEY_SERVER_CONTROL = "playroom/server/{server}/control"
KEY_CONTROL = "playroom/{session}/control"
# Publications: one `LiveStep` per simulation step (and a few per second while paused).
KEY_VIEWER = "playroom/{session}/viewer"


class Internal:
    """Wire type of one policy internal: a finite float (a probability, a value, a reward) or a tuple of at
    most `MAX_INTERNAL_VALUES` finite floats (a distribution). A marker for the decoder and the type check;
    the values themselves are plain floats and tuples."""


def is_id(value: Any) -> bool:
    """Returns whether `value` is a valid session or client id."""
    return (
        isinstance(value, str)
        and 0 < len(value) <= 64
        and all(c.isascii() and (c.isalnum() or c in "-_") for c in value)
    )


def is_secret(value: Any) -> bool:
    """Returns whether `value` can be a session key or an invite code (empty: none given)."""
    return (
        isinstance(value, str)
        and len(value) <= MAX_SECRET_CHARS
        and all(c.isascii() and (c.isalnum() or c in "-_") for c in value)
    )


def _check_id(path: str, value: Any) -> None:
    _check(path, is_id(value), "1-64 ASCII letters, digits, '-' or '_'", value)


def _check_role(path: str, value: Any) -> None:
    _check(path, value in ROLES, f"one of {ROLES}", value)


DROPPED_SYMBOLS = ("So", "Sk")
"""Unicode categories `normalise_text` drops besides control characters: emoji and other pictographs, and
the modifiers (skin tones) that go with them; no policy's vocabulary has them, and a trailing emoji would
otherwise leave an unknown word that keeps the instruction from being read."""


def normalise_text(text: str, max_chars: int = MAX_TEXT_CHARS) -> str:
    """Returns `text` as one printable line: NFC, control characters and emoji (`DROPPED_SYMBOLS`) dropped,
    spaces collapsed, cut short."""
    if not isinstance(text, str):
        raise ProtocolError(f"text: expected a string, got {type(text).__name__}")
    text = unicodedata.normalize("NFC", text[: max_chars * 4])
    kept = [
        " " if c.isspace() else c
        for c in text
        if c.isspace() or unicodedata.category(c)[0] != "C" and unicodedata.category(c) not in DROPPED_SYMBOLS
    ]
    return " ".join("".join(kept).split())[:max_chars].strip()


class _Message:
    """Validates every field of a message on construction: its type, then ids, roles and ranges."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        hints, _ = fields_of(type(self))
        for f in dataclasses.fields(self):
            _typecheck(hints[f.name], getattr(self, f.name), f"{name}.{f.name}")
        _validate_common(self)
        self._validate()

    def _validate(self) -> None:
        """Checks what is particular to one message (subclasses override)."""


# ---------------------------------------------------------------------------------------- requests
@dataclass(frozen=True, eq=False)
class ServerInfoRequest(_Message):
    """Ask a server who it is and which sessions it hosts."""

    client_id: str = "anonymous"
    """Who asks; a short id."""


@dataclass(frozen=True, eq=False)
class OpenSession(_Message):
    """Ask a server for a new session; the reply names it, and its first episode has started.

    The reply's `detail` holds the session's secret "session_key", which every later request on the session
    must carry, and its "invite" code, which `JoinSession` needs (give it to the person who joins).
    """

    client_id: str
    """The client's id; it holds the liveliness token `KEY_CLIENT_ALIVE` while attached."""
    human_role: str = "setter"
    """The role the human plays; the server's policy plays the other."""
    seed: int | None = None
    """Room seed of the first episode; None lets the server pick (and record) one."""
    prompt: str = ""
    """The setter's prompt for the first episode; empty for free play."""


@dataclass(frozen=True, eq=False)
class JoinSession(_Message):
    """Attach to an existing session (a second person takes the other role, or a client reconnects).

    Needs the session's invite code; the reply's `detail` then holds the "session_key" for later requests.
    """

    session_id: str
    """The session to join."""
    client_id: str
    """The joining client's id."""
    role: str = ""
    """The role to play: "setter", "solver", or empty to watch."""
    invite: str = ""
    """The session's invite code, from its owner (`OpenSession`'s reply; `/invite` in the terminal)."""


@dataclass(frozen=True, eq=False)
class NewEpisode(_Message):
    """End the current episode (reason "abort" unless already ended) and start a new one."""

    session_id: str
    """The session."""
    seed: int | None = None
    """Room seed; None draws the next one."""
    prompt: str = ""
    """The setter's prompt; empty for free play."""
    draw_prompt: bool = False
    """Draw a language-game prompt (and modifier) for the human setter instead of `prompt`."""
    roomspec_json: str = ""
    """A full RoomSpec as JSON (overrides `seed`); empty to generate the room from the seed."""
    human_role: str = ""
    """The role the human plays from now on; empty keeps the current one."""
    session_key: str = ""
    """The session's secret key from the `OpenSession` or `JoinSession` reply (`playclient.Session` adds it)."""


@dataclass(frozen=True, eq=False)
class EndEpisode(_Message):
    """End the current episode with the human's verdict; the next one starts right away."""

    session_id: str
    """The session."""
    verdict: bool | None
    """True: the solver succeeded ("/done"); False: it failed ("/fail"); None: no verdict (abort)."""
    success_step: int | None = None
    """The step the human marks as the moment of success; None for the current step on success."""
    session_key: str = ""
    """The session's secret key from the `OpenSession` or `JoinSession` reply (`playclient.Session` adds it)."""


@dataclass(frozen=True, eq=False)
class Pause(_Message):
    """Pause or resume a session's simulation."""

    session_id: str
    """The session."""
    paused: bool
    """True to pause, False to resume."""
    session_key: str = ""
    """The session's secret key from the `OpenSession` or `JoinSession` reply (`playclient.Session` adds it)."""


@dataclass(frozen=True, eq=False)
class Say(_Message):
    """A human says something (an instruction, an answer); it is spoken in the next step's action."""

    session_id: str
    """The session."""
    role: str
    """The speaker's role ("setter" or "solver"); must be a human role of the session."""
    text: str
    """What was typed; the server normalises it (`normalise_text`)."""
    session_key: str = ""
    """The session's secret key from the `OpenSession` or `JoinSession` reply (`playclient.Session` adds it)."""


@dataclass(frozen=True, eq=False)
class Teleop(_Message):
    """A human moves their avatar: this action is held for `steps` steps (or until the next Teleop)."""

    session_id: str
    """The session."""
    role: str
    """The avatar driven; must be a human role of the session."""
    move: int = 0
    """Index into `recordings.protocol.MOVES`."""
    look: tuple[float, ...] = (0.0, 0.0)
    """(dx, dy) look rates in [-1, 1]."""
    grab: bool = False
    """Toggle the grab on the first of the held steps."""
    steps: int = 1
    """How many steps the move and look are held, 1..`MAX_TELEOP_STEPS`."""
    session_key: str = ""
    """The session's secret key from the `OpenSession` or `JoinSession` reply (`playclient.Session` adds it)."""

    def _validate(self) -> None:
        _check_role("Teleop.role", self.role)
        _check(
            "Teleop.move",
            _is_int(self.move) and 0 <= self.move < len(MOVES),
            f"an int in 0..{len(MOVES) - 1}",
            self.move,
        )
        _check(
            "Teleop.look",
            len(self.look) == 2 and all(_is_number(v) and -1.0 <= v <= 1.0 for v in self.look),
            "two numbers in [-1, 1]",
            self.look,
        )
        _check(
            "Teleop.steps",
            _is_int(self.steps) and 1 <= self.steps <= MAX_TELEOP_STEPS,
            f"an int in 1..{MAX_TELEOP_STEPS}",
            self.steps,
        )


@dataclass(frozen=True, eq=False)
class DrawPrompt(_Message):
    """Draw a language-game prompt for the human setter (shown to the setter only, recorded)."""

    session_id: str
    """The session."""
    session_key: str = ""
    """The session's secret key from the `OpenSession` or `JoinSession` reply (`playclient.Session` adds it)."""


@dataclass(frozen=True, eq=False)
class CloseSession(_Message):
    """The client leaves: the open episode ends (reason "abort") and is saved, the session closes."""

    session_id: str
    """The session."""
    client_id: str
    """The leaving client."""
    session_key: str = ""
    """The session's secret key from the `OpenSession` or `JoinSession` reply (`playclient.Session` adds it)."""


# ---------------------------------------------------------------------------------------- replies
@dataclass(frozen=True, eq=False)
class Reply(_Message):
    """The server's answer to any request: ok, or an error that names the field and the allowed values."""

    ok: bool
    """Whether the request was carried out."""
    request: str
    """The request's message name ("Say", "OpenSession", ...), or "unknown" if it could not be decoded."""
    error: str = ""
    """What was wrong, if not ok."""
    session_id: str = ""
    """The session concerned, if any."""
    episode_id: int = -1
    """The current episode after the request; -1 if none."""
    step: int = -1
    """For Say and Teleop: the step whose action carries the input; otherwise the current step."""
    detail: dict[str, str] = field(default_factory=dict)
    """Further answers as text (the drawn prompt, the room seed, the normalised utterance, ...)."""


@dataclass(frozen=True, eq=False)
class ServerInfo(_Message):
    """A server's answer to `ServerInfoRequest`."""

    server_id: str
    """The server's id."""
    policy: str
    """The solver policy it runs ("scripted", "random", a checkpoint name)."""
    max_sessions: int
    """How many sessions it hosts at most."""
    sessions: tuple[str, ...] = ()
    """The ids of the sessions it hosts now."""
    protocol_version: int = 0
    """`recordings.protocol.PROTOCOL_VERSION` of the server."""
    live_version: int = LIVE_VERSION
    """`LIVE_VERSION` of the server."""


# ---------------------------------------------------------------------------------------- publications
@dataclass(frozen=True, eq=False)
class LiveStep(_Message):
    """One step of a live session for viewers: JPEG frames, who did and said what, the task's state."""

    session_id: str
    """The session."""
    episode_id: int
    """The episode."""
    step: int
    """The observation step these frames show (`Playroom.step_count`)."""
    sim_time_s: float
    """Simulation time."""
    sent_unix_s: float
    """Wall-clock time of publishing (latency = receive time - this, on one host or synced clocks)."""
    paused: bool = False
    """Whether the session is paused (then the step does not advance)."""
    frames: dict[str, bytes] = field(default_factory=dict)
    """View name ("solver", "setter", "overhead") -> JPEG bytes at the viewer size."""
    heard: dict[str, str] = field(default_factory=dict)
    """Role -> what that avatar heard this step ("" if nothing)."""
    move: dict[str, int] = field(default_factory=dict)
    """Role -> the move index taken into this step."""
    look: dict[str, tuple[float, ...]] = field(default_factory=dict)
    """Role -> the (dx, dy) look taken into this step."""
    grab: dict[str, bool] = field(default_factory=dict)
    """Role -> whether that avatar toggled its grab into this step."""
    held: dict[str, int] = field(default_factory=dict)
    """Role -> index of the held object, -1 for none."""
    task_state: str = ""
    """The task check: "" (no task), "pending", "success" or "failure"."""
    task_reason: str = ""
    """The task check's reason in words."""
    prompt: str = ""
    """The setter's prompt (and modifier) this episode."""
    human_roles: tuple[str, ...] = ()
    """The roles humans play now."""
    loop_hz: float = 0.0
    """The server's measured step rate over the last second."""
    internals: dict[str, Internal] = field(default_factory=dict)
    """The solver policy's internals this step by name, each a float or a tuple of floats (`Internal`): e.g.
    "move_probs" (9 values, `recordings.protocol.MOVES` order), "grab_prob", "key_noop_prob",
    "lang_noop_prob"; a discriminator would add "reward". Empty for scripted players."""


LiveMessage = (
    ServerInfoRequest
    | OpenSession
    | JoinSession
    | NewEpisode
    | EndEpisode
    | Pause
    | Say
    | Teleop
    | DrawPrompt
    | CloseSession
    | Reply
    | ServerInfo
    | LiveStep
)
# Wire kind byte -> message class; append only, never reorder.
LIVE_KINDS: tuple[type, ...] = typing.get_args(LiveMessage)
REQUESTS: tuple[type, ...] = LIVE_KINDS[:10]
SESSION_REQUESTS: tuple[type, ...] = (
    JoinSession,
    NewEpisode,
    EndEpisode,
    Pause,
    Say,
    Teleop,
    DrawPrompt,
    CloseSession,
)


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _is_internal(value: Any) -> bool:
    """Returns whether `value` is a tuple of 1..MAX_INTERNAL_VALUES finite numbers."""
    return (
        isinstance(value, tuple)
        and 0 < len(value) <= MAX_INTERNAL_VALUES
        and all(_is_number(v) for v in value)
    )


def _validate_common(message: Any) -> None:
    """Checks the fields every request shares (ids, roles, seeds) after the types are known."""
    name = type(message).__name__
    for f in ("session_id", "client_id"):
        if hasattr(message, f) and not (isinstance(message, Reply) and not message.session_id):
            _check_id(f"{name}.{f}", getattr(message, f))
    for f in ("human_role", "role"):
        value = getattr(message, f, None)
        if value is not None and value != "":
            _check_role(f"{name}.{f}", value)
    seed = getattr(message, "seed", None)
    if seed is not None:
        _check(f"{name}.seed", _is_int(seed) and 0 <= seed < 2**63, "None or an int in [0, 2**63)", seed)
    step = getattr(message, "success_step", None)
    if step is not None:
        _check(f"{name}.success_step", _is_int(step) and step >= 0, "None or an int >= 0", step)
    for f in ("session_key", "invite"):
        if hasattr(message, f) and not is_secret(getattr(message, f)):
            # The value is not echoed: error replies are logged.
            _fail(f"{name}.{f}", f"expected empty or 1-{MAX_SECRET_CHARS} ASCII letters, digits, '-' or '_'")


def _internal(hint: Any, value: Any, path: str) -> Any:
    """Decodes an `Internal` field: a finite number, or a list of 1..MAX_INTERNAL_VALUES of them."""
    if hint is not Internal:
        return NOT_A_LEAF
    if _is_number(value):
        return float(value)
    if isinstance(value, list) and _is_internal(tuple(value)):
        return tuple(float(v) for v in value)
    _fail(path, f"expected a finite number or a list of 1-{MAX_INTERNAL_VALUES}, got {value!r:.60}")


CODEC = Codec(
    MAGIC, LIVE_VERSION, LIVE_KINDS, "live", BlobPayload(), finite=True, max_items=1024, leaf=_internal
)
"""The live wire format (`recordings.framing`): byte blobs outside the JSON, finite floats only."""


def encode(message: LiveMessage) -> bytes:
    """Returns the wire bytes of `message`."""
    return CODEC.encode(message)


def decode(data: bytes | bytearray | memoryview, max_bytes: int | None = None) -> LiveMessage:
    """Returns the message encoded in `data`; raises ProtocolError naming what is wrong."""
    return CODEC.decode(data, max_bytes)


def _typecheck(hint: Any, value: Any, path: str) -> None:
    """Raises ProtocolError unless `value` has the type `hint` describes (recursively)."""
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in typing.get_args(hint):
            return
        (inner,) = [o for o in typing.get_args(hint) if o is not type(None)]
        _typecheck(inner, value, path)
    elif origin is dict:
        _check(path, isinstance(value, dict), "a dict", value)
        _, inner = typing.get_args(hint)
        for k, v in value.items():
            _check(f"{path} key", isinstance(k, str) and 0 < len(k) <= 64, "a string of 1-64 characters", k)
            _typecheck(inner, v, f"{path}[{k!r}]")
    elif origin is tuple:
        _check(path, isinstance(value, tuple), "a tuple", value)
        for i, v in enumerate(value):
            _typecheck(typing.get_args(hint)[0], v, f"{path}[{i}]")
    elif hint is float:
        _check(path, _is_number(value), "a finite number", value)
    elif hint is Internal:
        allowed = f"a finite number or a tuple of 1-{MAX_INTERNAL_VALUES} finite numbers"
        _check(path, _is_number(value) or _is_internal(value), allowed, value)
    elif hint is int:
        _check(path, _is_int(value), "an int", value)
    elif hint is bytes:
        _check(path, isinstance(value, bytes), "bytes", type(value).__name__)
    else:
        _check(path, type(value) is hint, hint.__name__, value)


def request_name(data: bytes | memoryview) -> str:
    """Returns the message name a payload's header announces, or "unknown" (for error replies)."""
    kind = CODEC.kind_of(data)
    return "unknown" if kind is None else kind.__name__
