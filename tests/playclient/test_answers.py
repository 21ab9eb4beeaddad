"""The terminal's answers in words (issue 27, items 2 and 5), without a server: what a typed line says and
what was left out of it, the say line, episode lines (the first one's at connect), repeats folded, and
`/teleop` taking its help's keys."""

from __future__ import annotations

from dataclasses import replace

import pytest

from playclient.answers import RepeatFolder, episode_end_line, episode_start_line, say_line, typed_text
from playclient.commands import Commands
from recordings import live, protocol
from recordings.synthetic import synthetic_episode


def test_emoji_and_punctuation_are_left_out_of_what_is_said_and_the_player_is_told():
    assert typed_text("go to the bed please") == ("go to the bed please", "")
    assert typed_text("go to the bed 😀👍") == ("go to the bed", "2 emoji or symbols left out")
    assert live.normalise_text("lift 👍🏽 the duck!") == "lift the duck!"  # a skin tone goes with its emoji
    assert typed_text("😀") == ("", "1 emoji or symbol left out")


def test_long_and_binary_input_is_cut_and_the_player_is_told():
    text, note = typed_text("lift the duck " * 200)
    assert len(text) == live.MAX_TEXT_CHARS and note == f"cut to its first {live.MAX_TEXT_CHARS} characters"
    text, note = typed_text("lift\x00\x1b the\x07 duck")
    assert text == "lift the duck" and note == "3 unprintable characters dropped"


def test_the_say_line_says_what_was_heard_and_whether_it_is_judged():
    judged = {"text": "lift the red duck", "heard": "lift the red duck", "judging": "lift a red duck"}
    assert say_line(judged, "solver") == 'solver hears: "lift the red duck" | judging: lift a red duck'
    absent = {"heard": "lift the <unk:qqq> duck", "not_judged": "no red duck in this room: judged by you"}
    line = say_line(absent, "solver", "2 emoji or symbols left out")
    assert line == (
        'solver hears: "lift the <unk:qqq> duck" | no red duck in this room: judged by you | '
        "(2 emoji or symbols left out)"
    )


def test_an_episode_ends_in_one_line_with_its_verdict_and_the_checks():
    end = protocol.EpisodeEnd(3, 3600, "timeout", verdict=None, task_success=True)
    assert episode_end_line(end) == (
        "[episode 3 saved (timeout): 3600 steps; no verdict from you; the check said success]"
    )


def test_a_repeated_answer_is_folded_into_one_line_with_a_count():
    folder = RepeatFolder()
    assert folder.add("solver", "yes") == ["[solver] yes"]
    assert folder.add("solver", "yes") == [] and folder.add("solver", "yes") == []
    assert folder.add("solver", "blue") == ["[solver] yes (x3 in all)", "[solver] blue"]
    assert folder.flush() == [] and folder.add("solver", "blue") == ["[solver] blue"]


class _Session:
    """What `Commands` needs of a session, recording the teleop requests."""

    role, session_id, episode_id, latest, gone, episode_limit_s = "setter", "s-001", 0, None, "", 120.0

    def __init__(self) -> None:
        self.listeners, self.latencies_ms, self.teleops = [], [], []
        self.joined_episode: dict[str, str] = {}

    def teleop(self, **request):
        self.teleops.append(request)


@pytest.mark.parametrize(("line", "move"), [("/teleop w 30", "forward"), ("/teleop d", "right")])
def test_teleop_takes_the_keys_its_help_shows(line, move):
    session, out = _Session(), []
    Commands(session, out=out.append).run(line)
    assert out == [] and session.teleops[0]["move"] == protocol.MOVES.index(move)
    assert session.teleops[0]["steps"] == (30 if "30" in line else 15)


def test_a_teleop_mistake_names_the_keys():
    session, out = _Session(), []
    Commands(session, out=out.append).run("/teleop q")
    assert out and out[0].startswith("error: /teleop: move 'q'; allowed: w, a, s, d (WASD)"), out


def test_the_status_line_shows_the_instruction_and_the_time_left():
    session = _Session()
    commands = Commands(session, out=lambda line: None)
    utterance = protocol.Utterance(0, 5, "setter", "lift the red duck", 0.0)
    for listener in session.listeners:
        listener("Utterance", utterance)
    status = commands.status()
    assert "instruction: lift the red duck" in status and "120 s left" in status, status


def test_the_first_episode_is_announced_at_connect_as_later_ones_are():
    # Its EpisodeStart went out before the client subscribed: the connect reply says its room and prompt.
    session = _Session()
    commands = Commands(session, out=lambda line: None)
    assert commands.connect_line() is None  # a server that does not say
    start, _, _ = synthetic_episode("s-001", 0, 1, seed=0)
    start = replace(
        start, room_seed=7, prompt="Ask the other player to lift something.", modifier="yellow duck"
    )
    session.joined_episode = {"room_seed": "7", "prompt": start.prompt, "modifier": start.modifier}
    line = commands.connect_line()
    assert line == episode_start_line(start, 120.0)
    assert (
        line == "[episode 0 in room 7, 120 s; prompt: Ask the other player to lift something. / yellow duck]"
    )
