"""What a typed line does: plain text is the human's utterance, slash commands drive the session.

Shared by the interactive terminal and `--script` files, so a script line does exactly what typing it does.
"""

from __future__ import annotations

import collections
import statistics
import time

from playclient.session import Session, SessionError
from recordings.protocol import MOVES

COMMANDS = {
    "/new": "/new [seed] [prompt...]  start a new episode (the current one is saved as aborted)",
    "/prompt": "/prompt                  draw a language-game prompt for you to follow (as setter)",
    "/done": "/done [step]             the solver succeeded (marks the success step: now, or the given one)",
    "/fail": "/fail                    the solver failed",
    "/teleop": "/teleop [move] [steps]  drive your avatar (interactive: WASD, arrows, space; Esc leaves)",
    "/role": "/role solver|setter      play the other role from a new episode (the agent takes yours)",
    "/pause": "/pause                   pause or resume the simulation",
    "/invite": "/invite                  the code (and command) that lets a second person join and play",
    "/help": "/help                    this list",
    "/quit": "/quit                    save the episode and leave",
}


class Commands:
    """Runs typed lines against a `Session` and keeps the status line's numbers."""

    def __init__(self, session: Session, out=print) -> None:
        self.session, self.out = session, out
        self.paused = False
        self.received: collections.deque[float] = collections.deque(maxlen=120)
        self.instruction_steps: list[int] = []
        """For each said line: steps from the action carrying it to the step the other avatar heard it."""
        self._awaiting: list[tuple[str, int]] = []
        session.listeners.append(self._on_message)

    def _on_message(self, kind: str, message: object) -> None:
        if kind == "step":
            self.received.append(time.monotonic())
            other = "solver" if self.session.role == "setter" else "setter"
            heard = message.heard.get(other, "")
            for text, step in list(self._awaiting):
                if heard and text in heard:
                    self.instruction_steps.append(message.step - step)
                    self._awaiting.remove((text, step))
        elif kind == "Utterance" and message.speaker != self.session.role:
            self.out(f"[{message.speaker}] {message.text}")
        elif kind == "TaskCheck":
            self.out(f"[task] {message.state}")
        elif kind == "EpisodeEnd":
            self.out(f"[episode {message.episode_id} saved: {message.reason}, {message.num_steps} steps]")
        elif kind == "gone":
            self.out(f"[{message}]")

    def status(self) -> str:
        """Returns the status line: session, episode, step, fps, latency, task."""
        s, step = self.session, self.session.latest
        now = time.monotonic()
        recent = [t for t in self.received if now - t <= 1.0]
        fps = len(recent) / 1.0
        latency = statistics.median(list(s.latencies_ms)[-30:]) if s.latencies_ms else float("nan")
        task = (step.task_state or "-") if step else "-"
        paused = " PAUSED" if step is not None and step.paused else ""
        if s.gone:
            paused = "  SERVER GONE: /quit"
        return (
            f"session {s.session_id}  episode {s.episode_id}  step {step.step if step else '-'}  "
            f"{fps:.0f} fps  {latency:.1f} ms  you: {s.role}  task: {task}{paused}"
        )

    def run(self, line: str) -> bool:
        """Carries out one line; returns False when the user quits. Refusals are printed, never raised."""
        line = line.strip()
        if not line:
            return True
        try:
            return self._run(line)
        except SessionError as exc:
            self.out(f"refused: {exc}")
        except (ValueError, TimeoutError) as exc:
            self.out(f"error: {exc}")
        return True

    def _run(self, line: str) -> bool:
        s = self.session
        if not line.startswith("/"):
            reply = s.say(line)
            self._awaiting.append((reply.detail.get("text", line), reply.step))
            return True
        name, *args = line.split()
        if name == "/quit":
            return False
        if name == "/help":
            self.out("\n".join(COMMANDS.values()))
        elif name == "/new":
            seed = int(args[0]) if args and args[0].isdigit() else None
            prompt = " ".join(args[1:] if seed is not None else args)
            r = s.new_episode(seed=seed, prompt=prompt)
            self.out(f"episode {r.episode_id} in room {r.detail.get('room_seed')}")
        elif name == "/prompt":
            r = s.draw_prompt()
            self.out(
                f"prompt: {r.detail['prompt']}"
                + (f" ({r.detail['modifier']})" if r.detail["modifier"] else "")
            )
        elif name in ("/done", "/fail"):
            step = int(args[0]) if name == "/done" and args else None
            r = s.end(verdict=name == "/done", success_step=step)
            self.out(
                f"episode {r.detail.get('ended_episode')} saved ({r.detail.get('reason')}); now episode {r.episode_id}"
            )
        elif name == "/role":
            role = args[0] if args else ""
            if role not in ("solver", "setter"):
                raise ValueError("/role: say /role solver or /role setter")
            r = s.new_episode(human_role=role)
            self.out(f"you play the {role} from episode {r.episode_id}")
        elif name == "/pause":
            self.paused = not self.paused
            s.pause(self.paused)
            self.out("paused" if self.paused else "resumed")
        elif name == "/teleop":
            self._teleop(args)
        elif name == "/invite":
            self.out(f"invite code {s.invite}: whoever has it can play in this session. To join:")
            self.out(f"  {s.invite_command()}")
        else:
            self.out(f"unknown command {name}; /help lists them")
        return True

    def _teleop(self, args: list[str]) -> None:
        """`/teleop MOVE [STEPS]` or `/teleop grab` from a script (the terminal handles bare /teleop)."""
        if not args:
            raise ValueError("/teleop needs a move in a script: /teleop forward 15, /teleop grab")
        if args[0] == "grab":
            self.session.teleop(grab=True)
            return
        if args[0] not in MOVES:
            raise ValueError(f"/teleop: move {args[0]!r}; allowed: grab, {', '.join(MOVES)}")
        steps = int(args[1]) if len(args) > 1 else 15
        self.session.teleop(move=MOVES.index(args[0]), steps=steps)


def parse_script(text: str) -> list[tuple[float, str]]:
    """Returns (time_s, line) pairs of a script: `SECONDS LINE` (from the start) or `+SECONDS LINE`."""
    out, now = [], 0.0
    for number, raw in enumerate(text.splitlines(), 1):
        raw = raw.strip()
        if not raw or raw.startswith("#"):
            continue
        head, _, rest = raw.partition(" ")
        try:
            value = float(head.lstrip("+"))
        except ValueError:
            raise ValueError(
                f"script line {number}: {raw!r}; start it with seconds, e.g. '1.5 lift the duck'"
            ) from None
        now = now + value if head.startswith("+") else value
        out.append((now, rest.strip()))
    return sorted(out, key=lambda item: item[0])
