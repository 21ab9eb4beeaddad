"""A writer process for the SIGKILL test: writes seeded synthetic episodes, reporting progress on stdout."""

import sys

from recordings.codec import CodecConfig
from recordings.synthetic import synthetic_episode
from recordings.writer import SessionWriter, WriterConfig

NUM_EPISODES = 3
NUM_STEPS = 40
CONFIG = WriterConfig(chunk_steps=10, codec=CodecConfig("png"))


def main(root: str) -> None:
    episodes = [
        synthetic_episode("killed", e, NUM_STEPS, seed=100 + e, nq=7, nv=6) for e in range(NUM_EPISODES)
    ]
    with SessionWriter(root, "killed", CONFIG) as session:
        print("ready", session.encoder_pid, flush=True)
        for start, steps, end in episodes:
            episode = session.start_episode(start)
            for step in steps:
                episode.add_step(step)
                print("step", start.episode_id, step.step, flush=True)
            episode.end(end)
            print("end", start.episode_id, flush=True)


if __name__ == "__main__":
    main(sys.argv[1])
