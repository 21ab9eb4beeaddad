"""The messages behind the golden files in tests/recordings/golden/: every wire kind, one small session.

Regenerate the golden files (only when a format version changes, since they pin the bytes this build writes):

    .venv/bin/python tests/recordings/golden_messages.py
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import numpy as np

GOLDEN = Path(__file__).resolve().parent / "golden"
WIRE = GOLDEN / "wire.json"
SESSION = GOLDEN / "session"
SESSION_ID = "golden"


def protocol_messages() -> list:
    """Returns one seeded message of every `recordings.protocol` kind, arrays and edge values included."""
    from recordings import protocol

    start, steps, end = session_episode(0)
    return [
        start,
        protocol.AvatarAction("solver", move=3, look=np.array([0.25, -1.0], np.float32), grab=True, say="hi"),
        steps[1],
        protocol.Utterance(0, 1, "setter", "lift the duck ✓", time_unix_s=1.7e9 + 0.5),
        protocol.TaskCheck(0, 3, "success", True),
        end,
        protocol.Rating(0, "rater-1", True, success_step=3, time_unix_s=1.7e9 + 9, role="setter"),
        protocol.Step(
            episode_id=2,
            step=0,
            sim_time_s=float("nan"),
            qpos=np.array([np.inf, -0.0, 1e-300]),
            qvel=np.zeros(0),
            avatars={r: protocol.AvatarState() for r in protocol.ROLES},
        ),
    ]


def live_messages() -> list:
    """Returns one message of every `recordings.live` kind, blobs, internals and unicode included."""
    from recordings import live

    return [
        live.ServerInfoRequest("c-1"),
        live.OpenSession("c-1", human_role="solver", seed=7, prompt="Lift"),
        live.JoinSession("s-1", "c-2", role="setter", invite="0f1e2d3c4b5a6978"),
        live.NewEpisode(
            "s-1", seed=2**62, prompt="", draw_prompt=True, roomspec_json="{}", human_role="setter"
        ),
        live.EndEpisode("s-1", True, success_step=4, session_key="9a" * 16),
        live.Pause("s-1", False),
        live.Say("s-1", "setter", "héllo wörld", session_key="k_-1"),
        live.Teleop("s-1", "solver", move=8, look=(0.5, -0.25), grab=True, steps=90),
        live.DrawPrompt("s-1"),
        live.CloseSession("s-1", "c-1"),
        live.Reply(
            False, "Say", error="Say.role: expected", session_id="s-1", episode_id=3, detail={"a": "b"}
        ),
        live.ServerInfo("srv", "scripted", 4, sessions=("s-1", "s-2"), protocol_version=1),
        live.LiveStep(
            "s-1",
            3,
            12,
            0.4,
            1.7e9,
            paused=True,
            frames={"solver": b"\xff\xd8jpeg", "setter": b""},
            heard={"solver": "ok"},
            move={"solver": 2},
            look={"solver": (0.0, 1.0)},
            grab={"solver": False},
            held={"solver": -1},
            task_state="pending",
            task_reason="not yet",
            prompt="Lift the duck",
            human_roles=("setter",),
            loop_hz=29.5,
            internals={"grab_prob": 0.125, "move_probs": (0.5, 0.25, 0.25)},
        ),
    ]


def session_episode(episode_id: int):
    """Returns a seeded episode (start, steps, end) with tiny frames, so its recording stays small."""
    from recordings.protocol import ROLES, AvatarState, EpisodeEnd, EpisodeStart, RoleInfo, Step

    rng = np.random.default_rng(100 + episode_id)
    cameras = ("setter", "solver")
    start = EpisodeStart(
        session_id=SESSION_ID,
        episode_id=episode_id,
        room_seed=40 + episode_id,
        roomspec_json=json.dumps({"golden": episode_id}),
        prompt="Ask the other player to lift something.",
        modifier="yellow duck",
        roles={
            "setter": RoleInfo(kind="human", name="tester"),
            "solver": RoleInfo(kind="policy", name="bc", checkpoint_sha256="ab" * 32),
        },
        nq=5,
        nv=4,
        cameras=cameras,
        frame_height=6,
        frame_width=8,
        start_time_unix_s=1.7e9 + episode_id,
        seeds={"policy": 3, "scripted": 4},
    )
    steps = []
    for t in range(4 + episode_id):
        avatars = {
            role: AvatarState(
                move=int(rng.integers(0, 9)),
                look=rng.uniform(-1, 1, 2).astype(np.float32),
                grab=bool(rng.random() < 0.3),
                say="lift the duck" if (role, t) == ("setter", 1) else "",
                held=int(rng.integers(-1, 4)),
                pos_m=rng.uniform(-3, 3, 3).astype(np.float32),
                yaw_rad=float(rng.uniform(-np.pi, np.pi)),
                pitch_rad=float(rng.uniform(-0.5, 0.5)),
                visible=rng.choice(6, size=int(rng.integers(0, 4)), replace=False).astype(np.int16),
            )
            for role in ROLES
        }
        steps.append(
            Step(
                episode_id=episode_id,
                step=t,
                sim_time_s=t / 30.0,
                qpos=rng.standard_normal(5),
                qvel=rng.standard_normal(4),
                avatars=avatars,
                task_check=None if t == 0 else "pending",
                frames={c: rng.integers(0, 256, (6, 8, 3), dtype=np.uint8) for c in cameras},
            )
        )
    end = EpisodeEnd(
        episode_id=episode_id,
        num_steps=len(steps),
        reason="success",
        end_time_unix_s=1.7e9 + episode_id + 1,
        verdict=True,
        success_step=len(steps) - 1,
        task_success=None,
    )
    return start, steps, end


def session_ratings() -> list:
    """Returns the ratings stored in the golden session."""
    from recordings.protocol import Rating

    return [Rating(1, "rater-2", False, time_unix_s=1.7e9 + 20), Rating(0, "rater-1", True, success_step=2)]


def write_golden(directory: Path = GOLDEN) -> None:
    """Writes wire.json and session/ into `directory` from this build's encoders and writer."""
    from recordings import live, protocol
    from recordings.codec import CodecConfig
    from recordings.writer import SessionWriter, WriterConfig

    directory.mkdir(exist_ok=True)
    wire = {
        "protocol": [protocol.encode(m).hex() for m in protocol_messages()],
        "live": [live.encode(m).hex() for m in live_messages()],
    }
    (directory / WIRE.name).write_text(json.dumps(wire, indent=1) + "\n")
    session_dir = directory / SESSION.name
    shutil.rmtree(session_dir, ignore_errors=True)
    config = WriterConfig(codec=CodecConfig(name="png"), encoder="inline", chunk_steps=3)
    with SessionWriter(session_dir, SESSION_ID, config) as session:
        for episode_id in (0, 1):
            start, steps, end = session_episode(episode_id)
            episode = session.start_episode(start)
            for step in steps:
                episode.add_step(step)
            episode.end(end)
        for rating in session_ratings():
            session.add_rating(rating)


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
    write_golden()
