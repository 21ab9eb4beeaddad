"""Unroll caches beside recorded sessions: a session's training arrays built once, memory-mapped after.

Building a dataset decodes every recorded frame and labels every step: for thousands of episodes that is
most of an hour on two cores (about 0.3 s an episode here), and `UnrollDataset` pays it again at every
resume. `session_unrolls` does it once per session and setting into `SESSION/.unrolls/KEY/`: the frames
as one flat uint8 file, the small per-step arrays as `.npy` files, the room's (colour, type) pairs. Later
runs and resumes only map the files. `prepare` builds the missing caches of many sessions over worker
processes (a job can run it while `playroom generate` is still writing later sessions).

KEY hashes the session's index file, the unroll settings, the text length, whether referent labels,
object cells and referent bearings are included and `CACHE_VERSION`, so a session that gained episodes,
or other settings, get their own cache; a cache is written into a temporary directory and renamed into place complete, so a killed build leaves
nothing that could be read. Unrolls are cut per session (the last one of a session is padded), so a
dataset of cached sessions has up to one padded unroll per session more than `UnrollDataset` would.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch

from recordings import schema
from recordings.reader import SessionReader
from recordings.unroll import UnrollConfig, episode_unrolls

CACHE_DIR = ".unrolls"
"""The directory beside a session's episodes that holds its caches."""
CACHE_VERSION = 1
"""Bumped whenever the cached arrays change meaning (their key changes with it)."""
_FRAMES, _META, _PAIRS = "frames.u8", "meta.json", "pairs.npy"


def cache_key(
    session: Path,
    config: UnrollConfig,
    text_tokens: int,
    referents: bool,
    cells: bool = False,
    bearings: bool = False,
) -> str:
    """Returns the cache key of a session under some unroll settings."""
    index = (Path(session) / schema.SESSION_INDEX).read_bytes()
    settings = {
        "version": CACHE_VERSION,
        "unroll": {k: getattr(config, k) for k in config.__dataclass_fields__},
        "text_tokens": text_tokens,
        "referents": referents,
    }
    if cells:  # only then: caches built before object cells existed keep their keys
        settings["cells"] = True
    if bearings:  # likewise for the referent bearings
        settings["bearings"] = True
    settings = json.dumps(settings, sort_keys=True)
    return hashlib.sha256(index + settings.encode()).hexdigest()[:16]


def build(
    session: Path,
    config: UnrollConfig,
    text_tokens: int,
    referents: bool,
    cells: bool = False,
    bearings: bool = False,
) -> Path:
    """Builds (unless present) and returns the cache directory of one session."""
    from training.agent.data import (
        bearing_list,
        object_cell_list,
        referent_label_list,
        room_objects,
        unroll_arrays,
        word_target,
    )

    session = Path(session)
    final = session / CACHE_DIR / cache_key(session, config, text_tokens, referents, cells, bearings)
    if (final / _META).is_file():
        return final
    tmp = final.with_name(f".{final.name}.{os.getpid()}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    episodes = list(SessionReader(session))
    rooms = [room_objects(e) for e in episodes]
    labels = referent_label_list(episodes) if referents else None
    where = object_cell_list(episodes) if cells else None
    directions = bearing_list(episodes) if bearings else None
    columns: dict[str, list[np.ndarray]] = {}
    frame_shape = None
    with open(tmp / _FRAMES, "wb") as sink:
        unrolls = episode_unrolls(episodes, config, tokenizer=word_target)
        for arrays in unroll_arrays(unrolls, rooms, text_tokens, labels, where, directions):
            rgb = np.ascontiguousarray(arrays.pop("rgb"), np.uint8)  # (T, H, W, 3)
            frame_shape = list(rgb.shape)
            sink.write(rgb.tobytes())
            for key, value in arrays.items():
                columns.setdefault(key, []).append(np.asarray(value))
    for key, values in columns.items():
        np.save(tmp / f"{key}.npy", np.stack(values))  # (U, T, ...)
    pairs = np.concatenate(rooms or [np.zeros((0, 2), np.int64)])
    np.save(tmp / _PAIRS, pairs.astype(np.int64))
    meta = {
        "unrolls": len(columns.get("valid", [])),
        "frame_shape": frame_shape,
        "episodes": len(episodes),
        "keys": sorted(columns),
    }
    (tmp / _META).write_text(json.dumps(meta), encoding="utf-8")
    if final.exists():  # another process finished it meanwhile: theirs is the same
        shutil.rmtree(tmp)
    else:
        os.replace(tmp, final)
    return final


def _build_job(args) -> str:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    torch.set_num_threads(1)
    return str(build(*args))


def prepare(
    sessions: Sequence[Path],
    config: UnrollConfig,
    text_tokens: int,
    referents: bool,
    workers: int = 1,
    cells: bool = False,
    bearings: bool = False,
) -> list[Path]:
    """Builds every missing cache (over `workers` processes) and returns the caches in session order."""
    jobs = [(Path(s), config, text_tokens, referents, cells, bearings) for s in sessions]
    if workers <= 1 or len(jobs) <= 1:
        return [build(*job) for job in jobs]
    import multiprocessing as mp

    # spawn: each worker makes its own GL context for the referent labels (a forked one is not safe).
    with mp.get_context("spawn").Pool(min(workers, len(jobs))) as pool:
        return [Path(p) for p in pool.map(_build_job, jobs)]


class CachedUnrolls(torch.utils.data.Dataset):
    """The unrolls of cached sessions, in session order: `UnrollDataset`'s interface over memory maps."""

    def __init__(self, caches: Sequence[Path]) -> None:
        self.parts: list[tuple[dict[str, np.ndarray], np.ndarray]] = []
        self.index: list[tuple[int, int]] = []
        """(part, row) of each unroll."""
        pairs = []
        for cache in map(Path, caches):
            meta = json.loads((cache / _META).read_text(encoding="utf-8"))
            if not meta["unrolls"]:
                continue
            arrays = {k: np.load(cache / f"{k}.npy", mmap_mode="r") for k in meta["keys"]}
            frames = np.memmap(cache / _FRAMES, np.uint8, "r", shape=(meta["unrolls"], *meta["frame_shape"]))
            self.index += [(len(self.parts), row) for row in range(meta["unrolls"])]
            self.parts.append((arrays, frames))
            pairs.append(np.load(cache / _PAIRS))
        if not self.index:
            raise ValueError(f"no unrolls in {len(caches)} cached sessions; record some first")
        pairs_all = np.concatenate(pairs)
        colours, types = np.unique(pairs_all[:, 0]), np.unique(pairs_all[:, 1])
        self.candidates = torch.from_numpy(
            np.array([[c, k] for c in colours for k in types], np.int64).reshape(-1, 2)
        )
        """int64 (P, 2): every colour-type combination of the data's rooms (Object-in-View decoys)."""

    def __len__(self) -> int:
        return len(self.index)

    def __getitem__(self, index: int) -> dict[str, torch.Tensor]:
        part, row = self.index[index]
        arrays, frames = self.parts[part]
        item = {k: torch.from_numpy(np.array(v[row])) for k, v in arrays.items()}
        item["rgb"] = torch.from_numpy(np.array(frames[row]))
        return item
