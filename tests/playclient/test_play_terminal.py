"""The terminal prompt of `playroom play` through a pty (issue 27, items 2 and 4): a typed instruction is
heard by the server's solver and answered on one line; library logs go to the log file, not the screen."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.append(str(Path(__file__).parent))
from play_pty import PlayInPty  # noqa: E402


def test_a_typed_instruction_is_heard_and_answered_on_one_line(tmp_path):
    play = PlayInPty(tmp_path, "--viewer", "none", "--policy", "scripted", "--seed", "3", "--record", "rec")
    try:
        play.expect(r"setter>", timeout_s=120)
        play.type("go to the bed 😀")
        play.expect(
            r'solver hears: "go to the bed" \| judging: go near the bed \| \(1 emoji or symbol left out\)'
        )
        play.type("/pause")
        play.expect(r"\bpaused\b")
        play.type("/quit")
        play.expect(r"agent server stopped \(0\)")
    finally:
        code = play.close()
    assert code == 0, play.text
    assert "WARN" not in play.text and "Traceback" not in play.text, play.text
    assert (tmp_path / "out" / "play-client.log").exists()
