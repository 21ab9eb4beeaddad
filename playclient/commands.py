"""What a typed line does: plain text is the human's utterance, slash commands drive the session.

Shared by the interactive terminal and `--script` files, so a script line does exactly what typing it does.
"""

from __future__ import annotations

import collections
import statistics
import time

from playclient import answers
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


TELEOP_KEYS = {"w": "forward", "a": "left", "s": "back", "d": "right"}
"""The keys the interactive teleop uses (and `/help` shows), also accepted as moves in `/teleop KEY [STEPS]`."""


class Commands:
    """Runs typed lines against a `Session` and keeps the status line's numbers."""

    def __init__(self, session: Session, out=print) -> None:
        self.session, self.out = session, out
        self.paused = False
        self.received: collections.deque[float] = collections.deque(maxlen=120)
        self.instruction_steps: list[int] = []
        """For each said line: steps from the action carrying it to the step the other avatar heard it."""
        self._awaiting: list[tuple[str, int]] = []
        self.instruction = ""
        """The setter's latest line this episode (the status line shows it)."""
        self._episode_began = time.monotonic()
        self._paused_since: float | None = None
        self._folder = answers.RepeatFolder()
        session.listeners.append(self._on_message)

    def _on_message(self, kind: str, message: object) -> None:
        if kind == "step":
            if not message.paused:
                self.received.append(time.monotonic())
            other = "solver" if self.session.role == "setter" else "setter"
            heard = message.heard.get(other, "")
            for text, step in list(self._awaiting):
                if heard and text in heard:
                    self.instruction_steps.append(message.step - step)
                    self._awaiting.remove((text, step))
        elif kind == "Utterance":
            if message.speaker == "setter":
                self.instruction = message.text
            if message.speaker != self.session.role:
                for line in self._folder.add(message.speaker, message.text):
                    self.out(line)
        elif kind == "TaskCheck" and message.state in answers.TASK_LINES:
            self.out(f"[task] {answers.TASK_LINES[message.state]}")
        elif kind == "EpisodeStart":
            self.instruction, self._episode_began = "", time.monotonic()
            self._paused_since = time.monotonic() if self.paused else None
            self.out(answers.episode_start_line(message, self.session.episode_limit_s))
        elif kind == "EpisodeEnd":
            for line in self._folder.flush():
                self.out(line)
            self.out(answers.episode_end_line(message))
        elif kind == "gone":
            self.out(f"[{message}]")

    def connect_line(self) -> str | None:
        """Returns the start line of the episode open at connect, as later episodes get theirs (None when
        the server's reply did not say its room)."""
        joined = self.session.joined_episode
        if "room_seed" not in joined:
            return None
        return answers.start_line(
            self.session.episode_id,
            joined["room_seed"],
            joined.get("prompt", ""),
            joined.get("modifier", ""),
            self.session.episode_limit_s,
        )

    def time_left_s(self) -> float | None:
        """Returns the seconds before the episode times out (the server's clock stops while paused)."""
        limit = self.session.episode_limit_s
        if limit <= 0:
            return None
        now = time.monotonic()
        paused = now - self._paused_since if self._paused_since is not None else 0.0
        return max(0.0, limit - (now - self._episode_began - paused))

    def status(self) -> str:
        """Returns the status line: episode, time left, the instruction, task, fps (or PAUSED), you."""
        s, step = self.session, self.session.latest
        now = time.monotonic()
        recent = [t for t in self.received if now - t <= 1.0]
        fps = len(recent) / 1.0
        latency = statistics.median(list(s.latencies_ms)[-30:]) if s.latencies_ms else float("nan")
        task = (step.task_state or "-") if step else "-"
        rate = "PAUSED" if step is not None and step.paused else f"{fps:.0f} fps  {latency:.0f} ms"
        if s.gone:
            rate = "SERVER GONE: /quit"
        left = self.time_left_s()
        said = self.instruction if len(self.instruction) <= 40 else self.instruction[:39] + "…"
        return (
            f"episode {s.episode_id}  {'' if left is None else f'{left:.0f} s left  '}"
            f"instruction: {said or '-'}  task: {task}  {rate}  you: {s.role}  session {s.session_id}"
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
            text, note = answers.typed_text(line)
            if not text:
                self.out(f"not said: nothing left to say ({note or 'no words'})")
                return True
            reply = s.say(text)
            self._awaiting.append((reply.detail.get("text", text), reply.step))
            hearer = "solver" if s.role == "setter" else "setter"
            self.out(answers.say_line(reply.detail, hearer, note))
            return True
        name, *args = line.split()
        if name == "/quit":
            return False
        if name == "/help":
            self.out("\n".join(COMMANDS.values()))
        elif name == "/new":
            seed = int(args[0]) if args and args[0].isdigit() else None
            prompt = " ".join(args[1:] if seed is not None else args)
            s.new_episode(seed=seed, prompt=prompt)  # the EpisodeStart line says the room and the prompt
        elif name == "/prompt":
            r = s.draw_prompt()
            self.out(
                f"prompt: {r.detail['prompt']}"
                + (f" ({r.detail['modifier']})" if r.detail["modifier"] else "")
            )
        elif name in ("/done", "/fail"):
            step = int(args[0]) if name == "/done" and args else None
            s.end(verdict=name == "/done", success_step=step)  # the EpisodeEnd line says it was saved
        elif name == "/role":
            role = args[0] if args else ""
            if role not in ("solver", "setter"):
                raise ValueError("/role: say /role solver or /role setter")
            r = s.new_episode(human_role=role)
            self.out(f"you play the {role} from episode {r.episode_id}")
        elif name == "/pause":
            self.paused = not self.paused
            s.pause(self.paused)
            if self.paused:
                self._paused_since = time.monotonic()
            elif self._paused_since is not None:
                self._episode_began += time.monotonic() - self._paused_since
                self._paused_since = None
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
        key = args[0].lower()
        if key in ("grab", "space"):
            self.session.teleop(grab=True)
            return
        move = TELEOP_KEYS.get(key, key)
        if move not in MOVES:
            raise ValueError(
                f"/teleop: move {args[0]!r}; allowed: {', '.join(TELEOP_KEYS)} (WASD), grab or space, "
                f"{', '.join(MOVES)}"
            )
        if len(args) > 1 and not args[1].isdigit():
            raise ValueError(f"/teleop: steps {args[1]!r}; need a whole number, e.g. /teleop w 30")
        steps = int(args[1]) if len(args) > 1 else 15
        self.session.teleop(move=MOVES.index(move), steps=steps)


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
