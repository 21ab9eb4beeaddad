"""The messages the live system sends, their byte encoding, and the Zenoh key expressions they travel on.

One schema for wire and disk: the server publishes these messages and the recorder writes the same messages
into a session directory (see `recordings.schema` and docs/recordings.md).

Wire encoding (version `PROTOCOL_VERSION`; `CODEC`, the codec `recordings.framing` gives both formats),
all integers little-endian:

    offset  size  field
    0       4     magic b"PLRM"
    4       2     protocol version, uint16
    6       1     message kind, uint8 (index into `MESSAGE_KINDS`)
    7       1     reserved, 0
    8       4     JSON length L, uint32
    12      L     UTF-8 JSON: {"fields": {...}, "arrays": [{"dtype": "<f8", "shape": [...], "offset": o}]}
    12+L    ...   array payload: each array's raw little-endian C-order bytes at its offset

Inside "fields" an array is written as {"$array": i}, an index into "arrays". No pickle anywhere: decoding
only builds the dataclasses below from JSON scalars and typed arrays, and refuses anything else.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

# ProtocolError is also imported from here (`recordings.protocol.ProtocolError`): every decoder raises it.
from recordings.framing import ArrayPayload, Codec, ProtocolError
from recordings.framing import check as _check
from recordings.framing import fail as _fail

PROTOCOL_VERSION = 1
MAGIC = b"PLRM"

# The two players of a language game (paper, section 2): the setter sees the prompt, the solver does not.
ROLES = ("setter", "solver")
# Who played a role.
ROLE_KINDS = ("human", "scripted", "policy")
# Discrete move actions, by index: 0 is the no-op.
# The same names, in the same order, as `sim.actions.MOVES` (recordings may not import sim).
MOVES = (
    "none",
    "forward",
    "back",
    "left",
    "right",
    "forward_left",
    "forward_right",
    "back_left",
    "back_right",
)
# Why an episode ended.
END_REASONS = ("success", "failure", "timeout", "abort", "crashed")

# Zenoh key expressions; fill `{session}` with the session id. The server publishes episode starts and
# ends, utterances and task checks on them, for clients (the recorder is in the server, so steps are not
# published); a client's actions and words travel the other way as requests on
# `recordings.live.KEY_CONTROL` (`Teleop`, `Say`), and viewers get `recordings.live.KEY_VIEWER`.
KEY_EPISODE_START = "playroom/{session}/episode/start"
KEY_UTTERANCE = "playroom/{session}/utterance"
KEY_TASK_CHECK = "playroom/{session}/task_check"
KEY_EPISODE_END = "playroom/{session}/episode/end"


def _array(path: str, value: Any, dtype: str, shape: tuple[int | None, ...]) -> np.ndarray:
    """Returns `value` as a C-contiguous array of `dtype` whose shape matches `shape` (None: any length)."""
    try:
        out = np.ascontiguousarray(value, dtype=dtype)
    except (TypeError, ValueError) as exc:
        _fail(
            path, f"expected an array of {np.dtype(dtype).name} with shape {shape}, got {value!r:.60} ({exc})"
        )
    if out.ndim != len(shape) or any(
        want is not None and want != got for want, got in zip(shape, out.shape, strict=True)
    ):
        _fail(path, f"expected shape {tuple('*' if s is None else s for s in shape)}, got {out.shape}")
    return out


def _set(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


@dataclass(frozen=True, eq=False)
class RoleInfo:
    """Who played one role of an episode."""

    kind: str
    """One of `ROLE_KINDS`: "human", "scripted" or "policy"."""
    name: str = ""
    """A player name, a script name or a policy name."""
    checkpoint_sha256: str | None = None
    """For a policy: the SHA-256 hex digest of its checkpoint file; None otherwise."""

    def __post_init__(self) -> None:
        _check("RoleInfo.kind", self.kind in ROLE_KINDS, f"one of {ROLE_KINDS}", self.kind)
        _check("RoleInfo.name", isinstance(self.name, str), "a string", self.name)
        sha = self.checkpoint_sha256
        _check(
            "RoleInfo.checkpoint_sha256",
            sha is None
            or (isinstance(sha, str) and len(sha) == 64 and all(c in "0123456789abcdef" for c in sha)),
            "None or 64 lowercase hex digits",
            sha,
        )


@dataclass(frozen=True, eq=False)
class EpisodeStart:
    """The server starts an episode: the room, the prompt and who plays each role."""

    session_id: str
    """The session this episode belongs to; a file-name-safe string."""
    episode_id: int
    """The episode's index within the session, from 0."""
    room_seed: int
    """The seed the room was generated from."""
    roomspec_json: str
    """The simulator's RoomSpec as JSON (the sim owns its schema; recordings stores it verbatim)."""
    prompt: str
    """The setter's prompt (e.g. "Ask the other player to lift something")."""
    modifier: str
    """The prompt modifier (e.g. "yellow duck"); empty if none."""
    roles: dict[str, RoleInfo]
    """Who plays "setter" and "solver"."""
    nq: int
    """Length of `Step.qpos` in this episode."""
    nv: int
    """Length of `Step.qvel` in this episode."""
    cameras: tuple[str, ...] = ("setter", "solver")
    """Names of the cameras whose frames each `Step` carries (e.g. "setter", "solver", "overhead")."""
    frame_height: int = 72
    """Camera frame height in pixels."""
    frame_width: int = 96
    """Camera frame width in pixels."""
    start_time_unix_s: float = 0.0
    """Wall-clock start time, seconds since the Unix epoch."""
    seeds: dict[str, int] = field(default_factory=dict)
    """Any further seeds (e.g. "policy", "scripted"); the room seed is `room_seed`."""

    def __post_init__(self) -> None:
        _check(
            "EpisodeStart.session_id",
            isinstance(self.session_id, str)
            and 0 < len(self.session_id) <= 128
            and all(c.isalnum() or c in "-_." for c in self.session_id),
            "a non-empty string of letters, digits, '-', '_' or '.'",
            self.session_id,
        )
        _check(
            "EpisodeStart.episode_id",
            _is_int(self.episode_id) and self.episode_id >= 0,
            "an int >= 0",
            self.episode_id,
        )
        _check("EpisodeStart.room_seed", _is_int(self.room_seed), "an int", self.room_seed)
        for name in ("roomspec_json", "prompt", "modifier"):
            _check(
                f"EpisodeStart.{name}", isinstance(getattr(self, name), str), "a string", getattr(self, name)
            )
        _check(
            "EpisodeStart.roles",
            isinstance(self.roles, dict) and set(self.roles) == set(ROLES),
            f"a dict with exactly the keys {ROLES}",
            self.roles,
        )
        for role, info in self.roles.items():
            _check(f"EpisodeStart.roles[{role!r}]", isinstance(info, RoleInfo), "a RoleInfo", info)
        for name in ("nq", "nv", "frame_height", "frame_width"):
            value = getattr(self, name)
            _check(f"EpisodeStart.{name}", _is_int(value) and value >= 0, "an int >= 0", value)
        _set(self, "cameras", tuple(self.cameras))
        _check(
            "EpisodeStart.cameras",
            all(isinstance(c, str) and c.isidentifier() for c in self.cameras)
            and len(set(self.cameras)) == len(self.cameras),
            "distinct identifier-like camera names",
            self.cameras,
        )
        _check(
            "EpisodeStart.start_time_unix_s",
            _is_number(self.start_time_unix_s),
            "a number",
            self.start_time_unix_s,
        )
        _set(self, "start_time_unix_s", float(self.start_time_unix_s))
        _check(
            "EpisodeStart.seeds",
            isinstance(self.seeds, dict)
            and all(isinstance(k, str) and _is_int(v) for k, v in self.seeds.items()),
            "a dict of str to int",
            self.seeds,
        )


@dataclass(frozen=True, eq=False)
class AvatarAction:
    """One avatar's action for one step, as a client sends it to the server."""

    role: str
    """"setter" or "solver"."""
    move: int = 0
    """Index into `MOVES`; 0 is no move."""
    look: np.ndarray = field(default_factory=lambda: np.zeros(2, np.float32))
    """float32 (2,): yaw and pitch look rates in [-1, 1]."""
    grab: bool = False
    """Toggle the grab: pick up the object in the centre of view, or drop the held one."""
    say: str = ""
    """An utterance sent this step; empty if none."""

    def __post_init__(self) -> None:
        _check("AvatarAction.role", self.role in ROLES, f"one of {ROLES}", self.role)
        _validate_action(self, "AvatarAction")


@dataclass(frozen=True, eq=False)
class AvatarState:
    """One avatar in one step: the action it took and a summary of what it observed."""

    move: int = 0
    """Index into `MOVES`; 0 is no move."""
    look: np.ndarray = field(default_factory=lambda: np.zeros(2, np.float32))
    """float32 (2,): yaw and pitch look rates in [-1, 1]."""
    grab: bool = False
    """Whether the avatar toggled its grab this step."""
    say: str = ""
    """The utterance emitted this step; empty if none."""
    held: int = -1
    """Index of the held object, -1 if none; int16 on disk."""
    pos_m: np.ndarray = field(default_factory=lambda: np.zeros(3, np.float32))
    """float32 (3,): avatar position in metres, world frame."""
    yaw_rad: float = 0.0
    """Heading in radians; float32 on disk."""
    pitch_rad: float = 0.0
    """Camera pitch in radians; float32 on disk."""
    visible: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int16))
    """int16 (k,): indices of objects in this avatar's view (the Object-in-View loss target)."""

    def __post_init__(self) -> None:
        _validate_action(self, "AvatarState")
        _check(
            "AvatarState.held",
            _is_int(self.held) and -1 <= self.held < 2**15,
            "an int in [-1, 32767]",
            self.held,
        )
        _set(self, "held", int(self.held))
        _set(self, "pos_m", _array("AvatarState.pos_m", self.pos_m, "<f4", (3,)))
        for name in ("yaw_rad", "pitch_rad"):
            _check(f"AvatarState.{name}", _is_number(getattr(self, name)), "a number", getattr(self, name))
            _set(self, name, float(np.float32(getattr(self, name))))
        visible = _array("AvatarState.visible", self.visible, "<i2", (None,))
        _check("AvatarState.visible", bool(np.all(visible >= 0)), "object indices >= 0", visible)
        _set(self, "visible", visible)


def _validate_action(obj: AvatarAction | AvatarState, where: str) -> None:
    _check(
        f"{where}.move",
        _is_int(obj.move) and 0 <= obj.move < len(MOVES),
        f"an int in 0..{len(MOVES) - 1} ({', '.join(MOVES)})",
        obj.move,
    )
    _set(obj, "move", int(obj.move))
    look = _array(f"{where}.look", obj.look, "<f4", (2,))
    _check(f"{where}.look", bool(np.all(np.abs(look) <= 1.0)), "values in [-1, 1]", look)
    _set(obj, "look", look)
    _check(f"{where}.grab", isinstance(obj.grab, bool | np.bool_), "a bool", obj.grab)
    _set(obj, "grab", bool(obj.grab))
    _check(f"{where}.say", isinstance(obj.say, str), "a string", obj.say)


@dataclass(frozen=True, eq=False)
class Step:
    """One environment step: the world state, both avatars, the task-check state and the camera frames."""

    episode_id: int
    """The episode this step belongs to."""
    step: int
    """Step index within the episode, from 0."""
    sim_time_s: float
    """Simulation time in seconds."""
    qpos: np.ndarray
    """float64 (nq,): MuJoCo generalised positions, for exact replay."""
    qvel: np.ndarray
    """float64 (nv,): MuJoCo generalised velocities."""
    avatars: dict[str, AvatarState]
    """The "setter" and "solver" avatars."""
    task_check: str | None = None
    """The task checker's state this step (e.g. "pending", "success"); None if no checker runs."""
    frames: dict[str, np.ndarray] = field(default_factory=dict)
    """Camera name -> uint8 (H, W, 3) RGB frame; may be empty on the wire for a summary-only step."""

    def __post_init__(self) -> None:
        _check(
            "Step.episode_id",
            _is_int(self.episode_id) and self.episode_id >= 0,
            "an int >= 0",
            self.episode_id,
        )
        _check("Step.step", _is_int(self.step) and self.step >= 0, "an int >= 0", self.step)
        _set(self, "step", int(self.step))
        _check("Step.sim_time_s", _is_number(self.sim_time_s), "a number", self.sim_time_s)
        _set(self, "sim_time_s", float(self.sim_time_s))
        _set(self, "qpos", _array("Step.qpos", self.qpos, "<f8", (None,)))
        _set(self, "qvel", _array("Step.qvel", self.qvel, "<f8", (None,)))
        _check(
            "Step.avatars",
            isinstance(self.avatars, dict) and set(self.avatars) == set(ROLES),
            f"a dict with exactly the keys {ROLES}",
            self.avatars,
        )
        for role, state in self.avatars.items():
            _check(f"Step.avatars[{role!r}]", isinstance(state, AvatarState), "an AvatarState", state)
        _check(
            "Step.task_check",
            self.task_check is None or isinstance(self.task_check, str),
            "None or a string",
            self.task_check,
        )
        _check("Step.frames", isinstance(self.frames, dict), "a dict of camera name to frame", self.frames)
        frames = {}
        for name, frame in self.frames.items():
            dtype = getattr(frame, "dtype", None)
            _check(f"Step.frames[{name!r}]", dtype == np.uint8, "a uint8 (H, W, 3) array", dtype)
            frames[name] = _array(f"Step.frames[{name!r}]", frame, "|u1", (None, None, 3))
        _set(self, "frames", frames)


@dataclass(frozen=True, eq=False)
class Utterance:
    """A player said something (pressed enter in the chat)."""

    episode_id: int
    """The episode it was said in."""
    step: int
    """The step at which it was emitted."""
    speaker: str
    """"setter" or "solver"."""
    text: str
    """What was said."""
    time_unix_s: float = 0.0
    """Wall-clock time, seconds since the Unix epoch."""

    def __post_init__(self) -> None:
        _check("Utterance.speaker", self.speaker in ROLES, f"one of {ROLES}", self.speaker)
        _check("Utterance.text", isinstance(self.text, str), "a string", self.text)
        _check("Utterance.step", _is_int(self.step) and self.step >= 0, "an int >= 0", self.step)


@dataclass(frozen=True, eq=False)
class TaskCheck:
    """The task checker changed state."""

    episode_id: int
    """The episode being checked."""
    step: int
    """The step at which the state changed."""
    state: str
    """The checker's new state (e.g. "pending", "success", "failure")."""
    success: bool | None = None
    """True or False once the checker has decided; None while undecided."""

    def __post_init__(self) -> None:
        _check("TaskCheck.state", isinstance(self.state, str), "a string", self.state)
        _check(
            "TaskCheck.success",
            self.success is None or isinstance(self.success, bool),
            "None or a bool",
            self.success,
        )


@dataclass(frozen=True, eq=False)
class EpisodeEnd:
    """The server ended an episode."""

    episode_id: int
    """The episode that ended."""
    num_steps: int
    """How many steps it had."""
    reason: str
    """One of `END_REASONS`."""
    end_time_unix_s: float = 0.0
    """Wall-clock end time, seconds since the Unix epoch."""
    verdict: bool | None = None
    """The human setter's verdict on the solver (success or not); None if not given."""
    success_step: int | None = None
    """The step the human marked as the moment of success; None if not given."""
    task_success: bool | None = None
    """The automatic task check's result; None if no checker ran or it did not decide."""

    def __post_init__(self) -> None:
        _check("EpisodeEnd.reason", self.reason in END_REASONS, f"one of {END_REASONS}", self.reason)
        _check(
            "EpisodeEnd.num_steps",
            _is_int(self.num_steps) and self.num_steps >= 0,
            "an int >= 0",
            self.num_steps,
        )
        for name in ("verdict", "task_success"):
            value = getattr(self, name)
            _check(f"EpisodeEnd.{name}", value is None or isinstance(value, bool), "None or a bool", value)
        _check(
            "EpisodeEnd.success_step",
            self.success_step is None or _is_int(self.success_step),
            "None or an int",
            self.success_step,
        )
        _set(self, "end_time_unix_s", float(self.end_time_unix_s))


@dataclass(frozen=True, eq=False)
class Rating:
    """A rater judged one side of an episode (paper, sections "Observational human evaluation" and
    "Interactive Human Evaluation")."""

    episode_id: int
    """The episode rated."""
    rater: str
    """Who rated it."""
    success: bool
    """Whether the rated player (`role`) succeeded."""
    success_step: int | None = None
    """The episode step (not a page frame) the rater marked as the moment of success, if any."""
    time_unix_s: float = 0.0
    """When the rating was given, seconds since the Unix epoch."""
    role: str = "solver"
    """Whose performance was judged: "solver" (carried out the instruction) or "setter" (gave a valid one)."""
    session_id: str = ""
    """The session of the episode; "" where the context names it (a rating inside a session directory)."""

    def __post_init__(self) -> None:
        _check("Rating.rater", isinstance(self.rater, str), "a string", self.rater)
        _check("Rating.role", self.role in ROLES, f"one of {ROLES}", self.role)
        _check("Rating.session_id", isinstance(self.session_id, str), "a string", self.session_id)
        _check("Rating.success", isinstance(self.success, bool), "a bool", self.success)
        _check(
            "Rating.success_step",
            self.success_step is None or _is_int(self.success_step),
            "None or an int",
            self.success_step,
        )


Message = EpisodeStart | AvatarAction | Step | Utterance | TaskCheck | EpisodeEnd | Rating
# Wire kind byte -> message class; append only, never reorder (the index is on the wire).
MESSAGE_KINDS: tuple[type, ...] = (EpisodeStart, AvatarAction, Step, Utterance, TaskCheck, EpisodeEnd, Rating)


def _is_int(value: Any) -> bool:
    return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(
        value, bool | np.bool_
    )


CODEC = Codec(MAGIC, PROTOCOL_VERSION, MESSAGE_KINDS, "protocol", ArrayPayload())
"""The protocol's wire format (`recordings.framing`): typed arrays outside the JSON, any float allowed."""


def encode(message: Message) -> bytes:
    """Returns the wire bytes of `message`."""
    return CODEC.encode(message)


def decode(data: bytes | bytearray | memoryview) -> Message:
    """Returns the message encoded in `data`; raises ProtocolError naming what is wrong."""
    return CODEC.decode(data)


def to_json_dict(message: Message) -> dict[str, Any]:
    """Returns an array-free message (EpisodeStart, EpisodeEnd, Rating, ...) as a JSON-ready dict."""
    arrays: list[np.ndarray] = []
    out = CODEC.to_json(message, arrays)
    if arrays:
        raise ProtocolError(f"{type(message).__name__}: carries arrays; use encode() for it")
    return out


def from_json_dict(cls: type, value: Any) -> Any:
    """Returns the message of class `cls` from `to_json_dict`'s output; raises ProtocolError if malformed."""
    if cls not in MESSAGE_KINDS and cls is not RoleInfo:
        raise ProtocolError(f"cls: expected a message class, got {cls!r}")
    return CODEC.from_json_dict(cls, value)
