"""Fixed-length training unrolls of one role's trajectories, with the paper's preprocessing.

Preprocessing (paper, appendix "Agent Training"): an optional stride (a GAIL agent acts every other
step, appendix "GAIL Data Processing": "we strided the data and used every other observation and original
action"; `UnrollConfig.stride_mode`); an utterance's words are smeared one per step from its emission ("Supervised Learning": each step's language
target is a single word); runs of no-op steps are condensed to two ("Data Processing"). Trajectories are then
concatenated and cut into unrolls of `length` steps; `first` marks where an episode begins inside an unroll
and `valid` is False on the padding after the last episode. No torch here: the trainer wraps the arrays.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, fields, replace

import numpy as np

from recordings.protocol import ROLES
from recordings.reader import EpisodeReader
from recordings.schema import fixed_column

STRIDE_MODES = ("skip", "merge")
"""`UnrollConfig.stride_mode` values: the paper's skip first."""


@dataclass(frozen=True)
class UnrollConfig:
    """How trajectories become unrolls."""

    length: int = 50
    """Steps per unroll (the paper's unroll length, 50)."""
    role: str = "solver"
    """Whose trajectory: "setter" or "solver" (the setter's input includes the prompt)."""
    stride: int = 1
    """1 keeps every step; n > 1 keeps one step in n, for an agent that holds each action n observation
    steps (the paper's GAIL agent: 2, appendix "GAIL Data Processing"); `stride_mode` says how."""
    stride_mode: str = "skip"
    """How a stride > 1 thins the steps (`apply_stride`): "skip" keeps every n-th observation and its
    action and drops the others' (the paper's "every other observation and original action"); "merge"
    merges each pair into one step (any move, mean look, any grab), ours, unmeasured against skip, for
    stride 2 only. Both keep the dropped steps' words and heard text (see `apply_stride`)."""
    condense_noops: bool = True
    """Condense runs of no-op steps (no move, look, grab, word target or heard text)."""
    max_noop_run: int = 2
    """No-op steps kept from each run when condensing (the paper keeps two)."""
    smear_words: bool = True
    """Spread each utterance's words one per step from its emission; False keeps whole utterances."""
    max_visible: int = 16
    """Width of the `visible` array; objects beyond it are dropped, padding is -1."""

    def __post_init__(self) -> None:
        if self.length < 1:
            raise ValueError(f"UnrollConfig.length: expected >= 1, got {self.length}")
        if self.role not in ROLES:
            raise ValueError(f"UnrollConfig.role: expected one of {ROLES}, got {self.role!r}")
        if isinstance(self.stride, bool) or not isinstance(self.stride, int) or self.stride < 1:
            raise ValueError(f"UnrollConfig.stride: expected an integer >= 1, got {self.stride!r}")
        if self.stride_mode not in STRIDE_MODES:
            raise ValueError(
                f"UnrollConfig.stride_mode: expected one of {STRIDE_MODES}, got {self.stride_mode!r}"
            )
        if self.stride_mode == "merge" and self.stride > 2:
            raise ValueError(
                f"UnrollConfig.stride: {self.stride} with stride_mode 'merge', which merges pairs; use 1 or 2, "
                "or stride_mode 'skip'"
            )
        if self.max_noop_run < 0:
            raise ValueError(f"UnrollConfig.max_noop_run: expected >= 0, got {self.max_noop_run}")


@dataclass(frozen=True, eq=False)
class Trajectory:
    """One role's steps of one episode; every array has the same first dimension N."""

    frames: np.ndarray
    """uint8 (N, H, W, 3): the role's camera."""
    move: np.ndarray
    """int8 (N,): move action, 0 is none."""
    look: np.ndarray
    """float32 (N, 2): look action."""
    grab: np.ndarray
    """bool (N,): grab toggles."""
    word: np.ndarray
    """object (N,) of str: the language target (after smearing, one word; empty if none)."""
    heard: np.ndarray
    """object (N,) of str: what the other player said at this step (the agent's text input)."""
    visible: np.ndarray
    """int16 (N, max_visible): objects in view, padded with -1."""
    step: np.ndarray
    """int64 (N,): the original step index of each entry."""
    episode_id: int
    """The episode this came from."""
    prompt: str
    """The setter's prompt (empty for the solver: the paper tells roles apart by its presence)."""
    modifier: str
    """The setter's prompt modifier (empty for the solver)."""

    def __len__(self) -> int:
        return len(self.step)

    def take(self, index: np.ndarray) -> Trajectory:
        """Returns the trajectory restricted to entries `index`."""
        arrays = {f.name: getattr(self, f.name)[index] for f in fields(self) if f.name in _PER_STEP}
        return replace(self, **arrays)


_PER_STEP = ("frames", "move", "look", "grab", "word", "heard", "visible", "step")


@dataclass(frozen=True, eq=False)
class Unroll:
    """A fixed-length training sequence; every array has the same first dimension T."""

    frames: np.ndarray
    """uint8 (T, H, W, 3)."""
    move: np.ndarray
    """int8 (T,)."""
    look: np.ndarray
    """float32 (T, 2)."""
    grab: np.ndarray
    """bool (T,)."""
    word: np.ndarray
    """object (T,) of str, or int64 (T,) token ids when a tokenizer is given."""
    heard: np.ndarray
    """object (T,) of str: the other player's utterance at this step."""
    prompt: np.ndarray
    """object (T,) of str: the prompt in force at this step (empty for the solver)."""
    modifier: np.ndarray
    """object (T,) of str: the prompt modifier in force at this step."""
    visible: np.ndarray
    """int16 (T, max_visible), -1 padded."""
    step: np.ndarray
    """int64 (T,): original step index; -1 on padding."""
    episode_id: np.ndarray
    """int64 (T,): source episode; -1 on padding."""
    source: np.ndarray
    """int64 (T,): position of the source trajectory in the input, from 0; -1 on padding. Episode ids
    repeat across sessions and runs (each `playroom generate` run counts from 0), positions do not."""
    first: np.ndarray
    """bool (T,): True where an episode begins (reset the agent's memory here)."""
    valid: np.ndarray
    """bool (T,): False on padding after the last trajectory."""


def load_trajectory(episode: EpisodeReader, role: str, max_visible: int = 16) -> Trajectory:
    """Returns `role`'s raw (unprocessed) trajectory from a recorded episode; its camera is named after it."""
    if role not in ROLES:
        raise ValueError(f"role: expected one of {ROLES}, got {role!r}")
    other = ROLES[1 - ROLES.index(role)]
    table = episode.table(
        [f"{role}.{n}" for n in ("move", "look", "grab", "say", "visible")] + ["step", f"{other}.say"]
    )
    visible_lists = table.column(f"{role}.visible").to_pylist()
    visible = np.full((table.num_rows, max_visible), -1, np.int16)  # (N, K)
    for i, objects in enumerate(visible_lists):
        objects = objects[:max_visible]
        visible[i, : len(objects)] = objects
    is_setter = role == "setter"
    return Trajectory(
        frames=episode.frames(role),
        move=table.column(f"{role}.move").to_numpy().astype(np.int8),
        look=fixed_column(table, f"{role}.look", "<f4"),
        grab=table.column(f"{role}.grab").to_numpy(zero_copy_only=False).astype(bool),
        word=np.array(table.column(f"{role}.say").to_pylist(), dtype=object),
        heard=np.array(table.column(f"{other}.say").to_pylist(), dtype=object),
        visible=visible,
        step=table.column("step").to_numpy().astype(np.int64),
        episode_id=episode.start.episode_id,
        prompt=episode.start.prompt if is_setter else "",
        modifier=episode.start.modifier if is_setter else "",
    )


def _join(a: str, b: str) -> str:
    return f"{a} {b}" if a and b else a or b


def _joined_text(text: np.ndarray, starts: np.ndarray, stride: int) -> np.ndarray:
    """Returns object (len(starts),): the text of steps start .. start + stride - 1 joined, for each start."""
    return np.array([" ".join(t for t in text[i : i + stride] if t) for i in starts], object)


def apply_stride(traj: Trajectory, stride: int = 2, mode: str = "skip") -> Trajectory:
    """Returns one step in `stride`, for an agent that holds each action `stride` observation steps.

    "skip" (the paper's, appendix "GAIL Data Processing": "every other observation and original action"):
    steps 0, stride, 2 stride, ... with their own observation, move, look and grab; a trailing partial
    group keeps its first step. "merge" (ours; stride 2): each pair becomes one step with the first's
    observation, its move (else the second's), the mean look and either grab; an odd last step is dropped.

    Either way the words said and heard on the dropped steps are joined onto the kept step (ours: the
    paper says nothing of text under the stride, and dropping them would lose an utterance or an
    instruction outright; the actors likewise collect what is heard on repeated steps, and an utterance is
    spoken once).
    """
    if mode not in STRIDE_MODES:
        raise ValueError(f"apply_stride: mode {mode!r}; allowed: {STRIDE_MODES}")
    if mode == "skip":
        kept = np.arange(0, len(traj), stride)
        return replace(
            traj.take(kept),
            word=_joined_text(traj.word, kept, stride),
            heard=_joined_text(traj.heard, kept, stride),
        )
    if stride != 2:
        raise ValueError(f"apply_stride: stride {stride} with mode 'merge', which merges pairs; need 2")
    n = len(traj) // 2 * 2
    first, second = np.arange(0, n, 2), np.arange(1, n, 2)
    out = traj.take(first)
    move = np.where(traj.move[first] != 0, traj.move[first], traj.move[second]).astype(np.int8)
    return replace(
        out,
        move=move,
        look=((traj.look[first] + traj.look[second]) / 2).astype(np.float32),
        grab=traj.grab[first] | traj.grab[second],
        word=np.array(
            [_join(a, b) for a, b in zip(traj.word[first], traj.word[second], strict=True)], object
        ),
        heard=np.array(
            [_join(a, b) for a, b in zip(traj.heard[first], traj.heard[second], strict=True)], object
        ),
    )


def smear_words(traj: Trajectory) -> Trajectory:
    """Replaces each utterance by its words, one per step from the emission step on."""
    queue: list[str] = []
    words = np.empty(len(traj), object)
    for t, said in enumerate(traj.word):
        queue.extend(said.split())
        # An utterance emitted while an earlier one is still being smeared waits its turn.
        words[t] = queue.pop(0) if queue else ""
    return replace(traj, word=words)


def noop_mask(traj: Trajectory) -> np.ndarray:
    """Returns bool (N,): steps with no move, look, grab, word target or heard text."""
    silent = np.array([not w for w in traj.word], bool) & np.array([not h for h in traj.heard], bool)
    return (traj.move == 0) & np.all(traj.look == 0, axis=1) & ~traj.grab & silent


def condense_noops(traj: Trajectory, keep: int = 2) -> Trajectory:
    """Keeps only the first `keep` steps of every run of no-op steps."""
    noop = noop_mask(traj)
    run_position = np.zeros(len(traj), np.int64)  # position of each step within its no-op run
    count = 0
    for t, is_noop in enumerate(noop):
        count = count + 1 if is_noop else 0
        run_position[t] = count
    return traj.take(np.flatnonzero(run_position <= keep))


def preprocess(traj: Trajectory, config: UnrollConfig) -> Trajectory:
    """Applies the configured stride, word smearing and no-op condensation, in that order."""
    if config.stride > 1:
        traj = apply_stride(traj, config.stride, config.stride_mode)
    if config.smear_words:
        traj = smear_words(traj)
    if config.condense_noops:
        traj = condense_noops(traj, config.max_noop_run)
    return traj


def iter_unrolls(
    trajectories: Iterable[Trajectory],
    config: UnrollConfig,
    tokenizer: Callable[[str], int] | None = None,
) -> Iterator[Unroll]:
    """Yields unrolls of `config.length` steps from preprocessed trajectories, concatenated in order."""
    T = config.length
    buffer: Unroll | None = None
    filled = 0
    for source, traj in enumerate(trajectories):
        if len(traj) == 0:
            continue
        if buffer is None:
            buffer, filled = _empty_unroll(T, traj, tokenizer), 0
        offset = 0
        while offset < len(traj):
            n = min(T - filled, len(traj) - offset)
            _copy(buffer, filled, traj, offset, n, tokenizer, source)
            if offset == 0:
                buffer.first[filled] = True
            filled += n
            offset += n
            if filled == T:
                yield buffer
                buffer, filled = _empty_unroll(T, traj, tokenizer), 0
    if buffer is not None and filled > 0:
        yield buffer


def _empty_unroll(T: int, like: Trajectory, tokenizer: Callable | None) -> Unroll:
    def text() -> np.ndarray:
        return np.full(T, "", object)

    return Unroll(
        frames=np.zeros((T, *like.frames.shape[1:]), np.uint8),  # (T, H, W, 3)
        move=np.zeros(T, np.int8),
        look=np.zeros((T, 2), np.float32),
        grab=np.zeros(T, bool),
        word=np.full(T, tokenizer(""), np.int64) if tokenizer else text(),
        heard=text(),
        prompt=text(),
        modifier=text(),
        visible=np.full((T, like.visible.shape[1]), -1, np.int16),
        step=np.full(T, -1, np.int64),
        episode_id=np.full(T, -1, np.int64),
        source=np.full(T, -1, np.int64),
        first=np.zeros(T, bool),
        valid=np.zeros(T, bool),
    )


def _copy(
    out: Unroll, at: int, traj: Trajectory, offset: int, n: int, tokenizer: Callable | None, source: int
) -> None:
    dst, src = slice(at, at + n), slice(offset, offset + n)
    for name in ("frames", "move", "look", "grab", "heard", "visible", "step"):
        getattr(out, name)[dst] = getattr(traj, name)[src]
    out.word[dst] = [tokenizer(w) for w in traj.word[src]] if tokenizer else traj.word[src]
    out.prompt[dst] = traj.prompt
    out.modifier[dst] = traj.modifier
    out.episode_id[dst] = traj.episode_id
    out.source[dst] = source
    out.valid[dst] = True


def episode_unrolls(
    episodes: Iterable[EpisodeReader], config: UnrollConfig, tokenizer: Callable[[str], int] | None = None
) -> Iterator[Unroll]:
    """Yields unrolls of `config.role` from recorded episodes (the trainer's entry point)."""
    trajectories = (preprocess(load_trajectory(e, config.role, config.max_visible), config) for e in episodes)
    return iter_unrolls(trajectories, config, tokenizer)
