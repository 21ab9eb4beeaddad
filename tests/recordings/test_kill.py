"""A writer SIGKILLed at 20 random points loses at most the unfinished chunks; repair recovers the rest."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from kill_writer_child import CONFIG, NUM_EPISODES, NUM_STEPS
from recordings_testlib import assert_steps_equal

from recordings.check import check_session, repair_session
from recordings.reader import SessionReader
from recordings.synthetic import synthetic_episode

CHILD = Path(__file__).with_name("kill_writer_child.py")
# Steps a kill may lose: the chunk being filled plus the chunks queued for the writer thread.
MAX_LOST = CONFIG.chunk_steps * (1 + CONFIG.max_pending_chunks)


def _kill_at(root: Path, events_before_kill: int, delay_s: float) -> tuple[dict[int, int], set[int]]:
    """Runs the child and kills it after that many progress lines; returns steps reported, episodes ended."""
    child = subprocess.Popen([sys.executable, str(CHILD), str(root)], stdout=subprocess.PIPE, text=True)
    reported: dict[int, int] = {}
    ended: set[int] = set()
    ready, encoder_pid = child.stdout.readline().split()
    assert ready == "ready"
    for _ in range(events_before_kill):
        line = child.stdout.readline().split()
        if not line:
            break
        if line[0] == "step":
            reported[int(line[1])] = int(line[2]) + 1
        else:
            ended.add(int(line[1]))
    time.sleep(delay_s)
    os.kill(child.pid, signal.SIGKILL)
    child.wait()
    child.stdout.close()
    _wait_gone(int(encoder_pid))
    return reported, ended


def _wait_gone(pid: int) -> None:
    """Waits until the killed writer's encoder process has died with it (its parent-death signal)."""
    stat = Path(f"/proc/{pid}/stat")
    for _ in range(500):
        try:
            if stat.read_text().rsplit(")", 1)[1].split()[0] in "ZX":
                return
        except (FileNotFoundError, ProcessLookupError):
            return
        time.sleep(0.01)
    raise AssertionError(f"encoder process {pid} outlived its SIGKILLed parent")


def test_sigkill_at_random_points_loses_at_most_the_unfinished_chunks(tmp_path):
    rng = np.random.default_rng(7)
    want = [synthetic_episode("killed", e, NUM_STEPS, seed=100 + e, nq=7, nv=6) for e in range(NUM_EPISODES)]
    events = NUM_EPISODES * (NUM_STEPS + 1)
    for trial in range(20):
        root = tmp_path / f"trial{trial}"
        reported, ended = _kill_at(root, int(rng.integers(0, events + 1)), float(rng.uniform(0, 0.02)))
        # Finished episodes are readable before any repair.
        finished_before = {e.start.episode_id for e in SessionReader(root)} if root.exists() else set()
        assert ended <= finished_before, (trial, ended, finished_before)
        if not root.exists():
            continue
        repair_session(root)
        assert check_session(root) == [], trial
        reader = SessionReader(root)
        episodes = {e.start.episode_id: e for e in reader}
        assert reader.problems == []
        for episode_id, count in reported.items():
            if episode_id in ended:
                assert not episodes[episode_id].repaired
                assert len(episodes[episode_id]) == NUM_STEPS
            elif count > MAX_LOST:
                assert len(episodes[episode_id]) >= count - MAX_LOST, (trial, episode_id)
        for episode_id, episode in episodes.items():
            start, steps, _ = want[episode_id]
            assert episode.start.roomspec_json == start.roomspec_json
            for got, step in zip(episode, steps, strict=False):
                assert_steps_equal(got, step)
