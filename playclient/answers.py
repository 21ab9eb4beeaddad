"""The terminal's answers: one line per typed line, task change and episode end, in words a player reads.

Pure functions of the session's messages (no I/O), so the tests check the words without a server.
"""

from __future__ import annotations

import unicodedata

from recordings import live, protocol

TASK_LINES = {
    "success": "the check says success: /done to confirm",
    "failure": "the check says failure: /fail to confirm, or /done if you saw it succeed",
}
"""What a task check's new state tells the person judging (a pending check was announced by the say line)."""
_VERDICTS = {True: "you said success", False: "you said failure", None: "no verdict from you"}
_CHECKS = {True: "the check said success", False: "the check said failure", None: "the check did not decide"}


def typed_text(line: str) -> tuple[str, str]:
    """Returns what of a typed line is said (`recordings.live.normalise_text`, as the server does it) and a
    note on what was left out ("" when nothing): control or binary characters, symbols, a long line cut."""
    cleaned = live.normalise_text(line, max_chars=len(line) + 1)
    notes = []
    dropped = sum(1 for c in line if not c.isspace() and unicodedata.category(c)[0] == "C")
    if dropped:
        notes.append(f"{dropped} unprintable character{'s' * (dropped != 1)} dropped")
    symbols = sum(1 for c in line if unicodedata.category(c) in live.DROPPED_SYMBOLS)
    if symbols:
        notes.append(f"{symbols} emoji or symbol{'s' * (symbols != 1)} left out")
    text = live.normalise_text(line)
    if len(cleaned) > live.MAX_TEXT_CHARS:
        notes.append(f"cut to its first {live.MAX_TEXT_CHARS} characters")
    return text, "; ".join(notes)


def say_line(reply_detail: dict[str, str], hearer: str, note: str = "") -> str:
    """Returns the answer to a said line: what `hearer` heard after normalising (unknown words as
    `<unk:word>`), and whether a task check judges it ("judging: ...") or why not."""
    heard = reply_detail.get("heard") or reply_detail.get("text", "")
    parts = [f'{hearer} hears: "{heard}"']
    if reply_detail.get("judging"):
        parts.append(f"judging: {reply_detail['judging']}")
    elif reply_detail.get("not_judged"):
        parts.append(reply_detail["not_judged"])
    if note:
        parts.append(f"({note})")
    return " | ".join(parts)


def episode_start_line(start: protocol.EpisodeStart, limit_s: float) -> str:
    """Returns the line that announces an episode: its room, the prompt played, its time limit."""
    return start_line(start.episode_id, start.room_seed, start.prompt, start.modifier, limit_s)


def start_line(episode_id: int, room_seed: object, prompt: str, modifier: str, limit_s: float) -> str:
    """Returns `episode_start_line` from its parts (the first episode's come in the connect reply)."""
    line = f"[episode {episode_id} in room {room_seed}"
    if limit_s > 0:
        line += f", {limit_s:.0f} s"
    prompt = " / ".join(p for p in (prompt, modifier) if p)
    return line + (f"; prompt: {prompt}]" if prompt else "]")


def episode_end_line(end: protocol.EpisodeEnd) -> str:
    """Returns the one "saved" line of an episode: how it ended, your verdict, the check's."""
    return (
        f"[episode {end.episode_id} saved ({end.reason}): {end.num_steps} steps; {_VERDICTS[end.verdict]}; "
        f"{_CHECKS[end.task_success]}]"
    )


class RepeatFolder:
    """Folds an agent's repeated utterance into a count: the first is shown, the repeats are counted and
    told in one line once another line (or the episode's end) comes."""

    def __init__(self) -> None:
        self._last: tuple[str, str] | None = None
        self._repeats = 0

    def add(self, speaker: str, text: str) -> list[str]:
        """Returns the lines to show for one utterance (none for a repeat)."""
        if self._last == (speaker, text):
            self._repeats += 1
            return []
        lines = self.flush()
        self._last, self._repeats = (speaker, text), 0
        return [*lines, f"[{speaker}] {text}"]

    def flush(self) -> list[str]:
        """Returns the count line of the repeats so far (if any) and forgets them."""
        lines = []
        if self._last is not None and self._repeats:
            speaker, text = self._last
            lines.append(f"[{speaker}] {text} (x{self._repeats + 1} in all)")
        self._last, self._repeats = None, 0
        return lines
