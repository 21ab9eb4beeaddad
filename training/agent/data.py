"""Training data: recorded unrolls become the agent's tensors, with the same input rules as `Policy`.

`recordings.unroll.episode_unrolls` cuts one role's preprocessed trajectories (no-ops condensed, words
smeared one per step) into fixed-length unrolls, in order. `unroll_arrays` walks them in that order and
rebuilds what the agent saw at each step with the rules of `training.agent.inputs` — the heard-text buffer,
the previous word, the log-step counters, `spoke` — carried across unroll boundaries and reset where an
episode begins, so an unroll that continues an episode sees the same inputs as the acting policy would.
Object-in-View needs the privileged `visible` indices as (colour, type) word ids, read from each episode's
recorded room (`EpisodeStart.roomspec_json`); the referent targets (`training.agent.referents`, optional)
and the object cells of the Object-in-View map (`referents.object_cells`, optional) are computed per
episode from its recorded positions, as are the referent bearings (`referents.referent_bearings`,
optional). All are looked up by the unroll's `source` (the
episode's position in the input): episode ids repeat across sessions and runs.

`UnrollDataset` keeps every unroll's small arrays in memory; its frames (nearly all of the bytes: 1 MB per
unroll of 50 96x72 images) stay in memory too, or, with `frames_file`, are written once to a flat uint8 file
and read back through a memory map, so the page cache (not the process) holds them and a dataset can be
larger than RAM. Every unroll starts from a zero memory.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from functools import lru_cache
from pathlib import Path

import numpy as np
import torch

from recordings.reader import EpisodeReader
from recordings.unroll import Unroll, UnrollConfig, episode_unrolls
from sim import language
from sim.room_spec import RoomSpec
from training.agent.inputs import PAD_ID, AgentInputs, TextBuffer, actions_from_arrays, log_step_features
from training.agent.losses import Batch, object_in_view_targets


@lru_cache(maxsize=4096)
def _text_ids(text: str, length: int) -> np.ndarray:
    return language.encode(text, length).astype(np.int64)


def word_target(word: str) -> int:
    """Returns the id of one smeared target word ("" is PAD: no word this step)."""
    return int(_text_ids(word, 1)[0]) if word else PAD_ID


def room_objects(episode: EpisodeReader) -> np.ndarray:
    """Returns int64 (objects, 2): each small object's (colour id, type id) in the episode's room."""
    spec = RoomSpec.from_json(episode.start.roomspec_json)
    return np.array(
        [[language.word_id(o.colour), language.word_id(o.type.split()[-1])] for o in spec.objects], np.int64
    ).reshape(-1, 2)


def unroll_arrays(
    unrolls: Iterable[Unroll],
    rooms: Sequence[np.ndarray],
    text_tokens: int = 16,
    referents: Sequence[np.ndarray] | None = None,
    cells: Sequence[np.ndarray] | None = None,
    bearings: Sequence[np.ndarray] | None = None,
) -> Iterator[dict[str, np.ndarray]]:
    """Yields each unroll's model inputs, targets and visible (colour, type) pairs as arrays (T, ...).

    `rooms[k]` is the k-th input episode's `room_objects`; `referents[k]`, if given, its per-step
    `referent_labels` (then each unroll also has "referent", int64 (T,), -1 where there is none);
    `cells[k]`, if given, its `object_cells` (then each unroll also has "visible_cell", int64 (T, K): the
    view cell of each "visible" pair, -1 where there is none); `bearings[k]`, if given, its
    `referent_bearings` (then each unroll also has "bearing", float32 (T, 2), NaN where there is none)."""
    heard = TextBuffer(text_tokens)
    prev_word, counts, spoke = PAD_ID, np.zeros(3, np.int64), False
    for u in unrolls:
        T = len(u.step)
        word = np.asarray(u.word, np.int64)  # (T,)
        out = {
            "rgb": u.frames,
            "prompt": np.stack([_text_ids(str(p), text_tokens) for p in u.prompt]),
            "other": np.zeros((T, text_tokens), np.int64),
            "prev_word": np.zeros(T, np.int64),
            "step_features": np.zeros((T, 3), np.float32),
            "spoke": np.zeros(T, bool),
            "first": u.first.copy(),
            "move": u.move.astype(np.int64),
            "look": u.look,
            "grab": u.grab,
            "word": word,
            "valid": u.valid.copy(),
            "visible": np.full((T, u.visible.shape[1], 2), -1, np.int64),
            "source": u.source.astype(np.int64),
        }
        if referents is not None:
            out["referent"] = np.full(T, -1, np.int64)
        if cells is not None:
            out["visible_cell"] = np.full((T, u.visible.shape[1]), -1, np.int64)
        if bearings is not None:
            out["bearing"] = np.full((T, 2), np.nan, np.float32)
        for t in range(T):
            if u.first[t]:
                heard.clear()
                prev_word, counts, spoke = PAD_ID, np.zeros(3, np.int64), False
            if u.heard[t]:
                heard.extend(_text_ids(str(u.heard[t]), language.MAX_WORDS))
            out["other"][t] = heard.array()
            out["prev_word"][t] = prev_word
            out["step_features"][t] = log_step_features(counts)
            out["spoke"][t] = spoke
            ops = [bool(np.any(u.look[t] != 0)), bool(u.move[t] != 0 or u.grab[t]), bool(word[t] != PAD_ID)]
            counts = np.where(ops, 0, counts + 1)
            prev_word, spoke = int(word[t]), spoke or ops[2]
            source = int(u.source[t])
            if source < 0:
                continue  # padding after the last episode
            objects = rooms[source]
            index = u.visible[t]
            index = index[(index >= 0) & (index < len(objects))]
            out["visible"][t, : len(index)] = objects[index]
            if referents is not None:
                out["referent"][t] = referents[source][u.step[t]]
            if cells is not None:
                out["visible_cell"][t, : len(index)] = cells[source][u.step[t], index]
            if bearings is not None:
                out["bearing"][t] = bearings[source][u.step[t]]
        yield out


def referent_label_list(episodes: Sequence[EpisodeReader]) -> list[np.ndarray]:
    """Returns each episode's per-step referent labels (`training.agent.referents`), in order."""
    from training.agent.referents import referent_labels

    return _label_list(episodes, referent_labels)


def bearing_list(episodes: Sequence[EpisodeReader]) -> list[np.ndarray]:
    """Returns each episode's per-step referent bearings (`training.agent.referents.referent_bearings`)."""
    from training.agent.referents import referent_bearings

    return _label_list(episodes, referent_bearings)


def object_cell_list(episodes: Sequence[EpisodeReader]) -> list[np.ndarray]:
    """Returns each episode's per-step object cells (`training.agent.referents.object_cells`), in order."""
    from training.agent.referents import object_cells

    return _label_list(episodes, object_cells)


def _label_list(episodes: Sequence[EpisodeReader], label) -> list[np.ndarray]:
    from sim import Playroom, SimConfig

    world = Playroom(SimConfig(rendered_roles=()))
    try:
        return [label(e, world) for e in episodes]
    finally:
        world.close()


class UnrollDataset(torch.utils.data.Dataset):
    """Every unroll of a role in some recorded episodes, as tensors; frames in memory or memory-mapped."""

    def __init__(
        self,
        episodes: Sequence[EpisodeReader],
        config: UnrollConfig,
        text_tokens: int = 16,
        frames_file: str | Path | None = None,
        referents: bool = False,
        cells: bool = False,
        bearings: bool = False,
    ) -> None:
        episodes = list(episodes)
        rooms = [room_objects(e) for e in episodes]
        labels = referent_label_list(episodes) if referents else None
        where = object_cell_list(episodes) if cells else None
        directions = bearing_list(episodes) if bearings else None
        unrolls = episode_unrolls(episodes, config, tokenizer=word_target)
        self.frames: np.ndarray | None = None
        """uint8 (N, T, H, W, 3) memory map of every unroll's frames, when `frames_file` is given."""
        self.items: list[dict[str, torch.Tensor]] = []
        sink = open(frames_file, "wb") if frames_file is not None else None  # noqa: SIM115
        try:
            for arrays in unroll_arrays(unrolls, rooms, text_tokens, labels, where, directions):
                if sink is not None:
                    rgb = np.ascontiguousarray(arrays.pop("rgb"), np.uint8)
                    frame_shape = rgb.shape  # (T, H, W, 3), the same for every unroll
                    sink.write(rgb.tobytes())
                self.items.append({k: torch.from_numpy(np.asarray(v)) for k, v in arrays.items()})
        finally:
            if sink is not None:
                sink.close()
        if sink is not None and self.items:
            self.frames = np.memmap(frames_file, np.uint8, "r", shape=(len(self.items), *frame_shape))
        pairs = np.concatenate(rooms or [np.zeros((0, 2), np.int64)])
        colours, types = np.unique(pairs[:, 0]), np.unique(pairs[:, 1])
        self.candidates = torch.from_numpy(
            np.array([[c, k] for c in colours for k in types], np.int64).reshape(-1, 2)
        )
        """int64 (P, 2): every colour-type combination of the data's rooms (Object-in-View decoys)."""
        if not self.items:
            raise ValueError(f"no {config.role} unrolls in {len(episodes)} episodes; record some first")

    def __len__(self) -> int:
        return len(self.items)

    def __getitem__(self, index: int) -> dict[str, torch.Tensor]:
        if self.frames is None:
            return self.items[index]
        return {**self.items[index], "rgb": torch.from_numpy(np.array(self.frames[index]))}


def collate(
    items: Sequence[dict[str, torch.Tensor]], candidates: torch.Tensor, generator: torch.Generator
) -> Batch:
    """Stacks unrolls into a (B, T) batch and draws its Object-in-View pairs with `generator`."""
    s = {k: torch.stack([item[k] for item in items]) for k in items[0]}
    inputs = AgentInputs(
        rgb=s["rgb"],
        prompt=s["prompt"],
        other=s["other"],
        prev_word=s["prev_word"],
        step_features=s["step_features"],
        spoke=s["spoke"],
        first=s["first"],
    )
    ov = (
        object_in_view_targets(s["visible"], candidates, generator, s.get("visible_cell"))
        if len(candidates)
        else None
    )
    actions = actions_from_arrays(s["move"], s["look"], s["grab"], s["word"])
    return Batch(
        inputs=inputs,
        actions=actions,
        valid=s["valid"],
        ov=ov,
        referent=s.get("referent"),
        bearing=s.get("bearing"),
    )


def to_device(batch: Batch, device: torch.device) -> Batch:
    """Returns a batch with every tensor on `device` (itself on the CPU)."""
    if device.type == "cpu":
        return batch

    def move(value):
        if isinstance(value, torch.Tensor):
            return value.to(device, non_blocking=True)
        if isinstance(value, tuple) and hasattr(value, "_fields"):
            return type(value)(*(move(v) for v in value))
        return value

    return move(batch)
