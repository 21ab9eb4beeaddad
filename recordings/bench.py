"""`playroom bench recordings`: frame size and quality, writer overhead, read and unroll throughput."""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from recordings.codec import CodecConfig
from recordings.reader import SessionReader
from recordings.synthetic import synthetic_episode
from recordings.unroll import UnrollConfig, iter_unrolls, load_trajectory, preprocess
from recordings.writer import SessionWriter, WriterConfig

# The sim package is out of reach here (recordings imports nothing of ours), so a sim step is assumed to
# cost this much; the bench occupies the caller's core for this long per step, as the simulator would.
SIM_STEP_MS_ASSUMED = 4.0


@dataclass(frozen=True)
class BenchConfig:
    """What the benchmark writes and reads."""

    episodes: int = 3
    """Episodes written."""
    steps: int = 600
    """Steps per episode."""
    codec: str = "png"
    """Frame codec benchmarked ("png" or "h264")."""
    frames_from: str = "rendered"
    """"rendered" (real simulator renders, package data) or "synthetic" (procedural, with texture noise)."""
    seed: int = 0
    """Seed of the synthetic room frames and actions."""


QUICK = BenchConfig(episodes=1, steps=240)


def _psnr_db(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    mse = np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2, axis=(1, 2, 3))
    return 10 * np.log10(255.0**2 / np.maximum(mse, 1e-10))


def run_benchmark(config: BenchConfig) -> dict:
    """Returns the benchmark results as a JSON-ready dict."""
    episodes = [
        synthetic_episode(
            "bench", e, config.steps, seed=config.seed + e, nq=60, nv=54, frames_from=config.frames_from
        )
        for e in range(config.episodes)
    ]
    codec = CodecConfig(config.codec)
    result: dict = {
        "codec": config.codec,
        "frames": config.frames_from,
        "frame_shape": [72, 96, 3],
        "cameras": 2,
    }
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "paced"
        # 1. The live case: a background writer while the caller's core runs the (assumed) sim step.
        blocking_s, end_s = 0.0, 0.0
        with SessionWriter(root, "bench", WriterConfig(codec=codec)) as session:
            for start, steps, end in episodes:
                episode = session.start_episode(start)
                for step in steps:
                    time.sleep(SIM_STEP_MS_ASSUMED / 1000)
                    t0 = time.perf_counter()
                    episode.add_step(step)
                    blocking_s += time.perf_counter() - t0
                t0 = time.perf_counter()
                episode.end(end)
                end_s += time.perf_counter() - t0
        n_steps = config.episodes * config.steps
        # 2. All the work on one thread: encoding, Arrow, fsync.
        t0 = time.perf_counter()
        with SessionWriter(
            Path(tmp) / "sync", "bench", WriterConfig(codec=codec, encoder="inline")
        ) as session:
            for start, steps, end in episodes:
                episode = session.start_episode(start)
                for step in steps:
                    episode.add_step(step)
                episode.end(end)
        total_s = time.perf_counter() - t0
        result |= {
            "sim_step_ms_assumed": SIM_STEP_MS_ASSUMED,
            "write_us_per_step": round(blocking_s / n_steps * 1e6, 1),
            "write_overhead_vs_sim_step": round(blocking_s / n_steps / (SIM_STEP_MS_ASSUMED / 1000), 4),
            "episode_end_ms": round(end_s / config.episodes * 1e3, 1),
            "write_cpu_us_per_step": round(total_s / n_steps * 1e6, 1),
            "write_cpu_vs_sim_step": round(total_s / n_steps / (SIM_STEP_MS_ASSUMED / 1000), 4),
        }
        # 3. Size and quality of what was stored.
        reader = SessionReader(root)
        recorded = list(reader)
        frame_bytes = sum(
            sum(len(p) for p in e.chunk_table(i).column(f"frame.{c}").to_pylist())
            for e in recorded
            for i in range(len(e.chunks))
            for c in e.start.cameras
        )
        disk_bytes = sum(f.stat().st_size for f in root.rglob("*.arrow"))
        n_frames = n_steps * 2
        t0 = time.perf_counter()
        decoded = {(e.start.episode_id, c): e.frames(c) for e in recorded for c in e.start.cameras}
        read_s = time.perf_counter() - t0
        psnr = np.concatenate(
            [
                _psnr_db(decoded[(start.episode_id, c)], np.stack([s.frames[c] for s in steps]))
                for start, steps, _ in episodes
                for c in start.cameras
            ]
        )
        lossless = bool(np.all(psnr >= 100))
        result |= {
            "bytes_per_frame": round(frame_bytes / n_frames, 1),
            "disk_bytes_per_step": round(disk_bytes / n_steps, 1),
            "lossless": lossless,
            "psnr_db": None if lossless else round(float(psnr.mean()), 2),
            "psnr_db_min": None if lossless else round(float(psnr.min()), 2),
            "read_frames_per_s": round(n_frames / read_s, 1),
        }
        rng = np.random.default_rng(config.seed)
        t0 = time.perf_counter()
        picks = 50
        for _ in range(picks):
            e = recorded[int(rng.integers(len(recorded)))]
            e.frame("solver", int(rng.integers(len(e))))
        result["random_frame_reads_per_s"] = round(picks / (time.perf_counter() - t0), 1)
        # 4. Unrolls: from decoded episodes (the trainer's cache), and from disk including decoding.
        unroll = UnrollConfig()
        raw = [load_trajectory(e, "solver") for e in recorded]
        t0 = time.perf_counter()
        produced = 0
        for _ in range(5):
            for u in iter_unrolls((preprocess(t, unroll) for t in raw), unroll):
                produced += int(u.valid.sum())
        result["unroll_frames_per_s"] = round(produced / (time.perf_counter() - t0), 1)
        t0 = time.perf_counter()
        produced = sum(
            int(u.valid.sum())
            for u in iter_unrolls(
                (preprocess(load_trajectory(e, "solver"), unroll) for e in recorded), unroll
            )
        )
        result["unroll_from_disk_frames_per_s"] = round(produced / (time.perf_counter() - t0), 1)
        result["unroll_kept_fraction"] = round(produced / n_steps, 3)
    result["goals"] = {
        "bytes_per_frame": "<= 3000 at psnr_db >= 40, or <= 8000 lossless",
        "write_overhead_vs_sim_step": "<= 0.05",
        "unroll_frames_per_s": ">= 5000 on one core",
    }
    return result
