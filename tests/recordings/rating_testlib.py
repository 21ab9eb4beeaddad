"""Shared helpers for the rating tests: small recorded sessions with chosen utterance steps."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from recordings.codec import CodecConfig
from recordings.synthetic import synthetic_episode
from recordings.writer import SessionWriter, WriterConfig


def write_session(
    root: Path,
    session_id: str,
    lengths: tuple[int, ...],
    said: dict[int, dict[int, tuple[str, str]]] | None = None,
) -> Path:
    """Records synthetic episodes of `lengths` steps; `said[e]` = {step: (speaker, text)} replaces the talk."""
    with SessionWriter(root, session_id, WriterConfig(codec=CodecConfig("png"), encoder="inline")) as session:
        for e, n in enumerate(lengths):
            start, steps, end = synthetic_episode(session_id, e, n, seed=e)
            episode = session.start_episode(start)
            for step in steps:
                if said is not None and e in said:
                    talk = said[e].get(step.step, ("", ""))
                    avatars = {
                        role: replace(state, say=talk[1] if talk[0] == role else "")
                        for role, state in step.avatars.items()
                    }
                    step = replace(step, avatars=avatars)
                episode.add_step(step)
            episode.end(end)
    return root
