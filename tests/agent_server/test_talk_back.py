"""What a live session tells the person typing (issue 27, items 2 and 5): a said line's reply says what the
solver heard and whether a task check judges it; `/new SEED PROMPT` plays that prompt with an agent setter;
a line said while an episode ends goes to the next one; emoji never keep an instruction from being read."""

from __future__ import annotations

import pytest
from live_testlib import running_server, server_log

from playclient import Session, SessionError
from sim.prompts import PROMPTS


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    record_dir = tmp_path_factory.mktemp("talk")
    with running_server(record_dir, "--setter-policy", "scripted", grace_s=1.0) as (process, endpoint):
        yield endpoint, record_dir
    assert process.returncode == 0, server_log(record_dir)


def test_a_said_line_is_answered_with_what_was_heard_and_whether_it_is_judged(server):
    endpoint, record_dir = server
    with Session.connect(endpoint, seed=3, timeout=60.0) as s:
        s.wait_for(lambda st: st.step >= 2, timeout=30)
        absent = s.say("lift the purple train").detail
        assert absent["heard"] == "lift the purple train", absent
        assert "judged by you" in absent["not_judged"] and "in this room" in absent["not_judged"], absent
        unread = s.say("lift the " + "q" * 60).detail  # too long to be a typo of any word
        assert f"<unk:{'q' * 60}>" in unread["heard"] and "judged by you" in unread["not_judged"], unread
        mark = s.received  # the step that carries what was heard may come before the reply is read
        judged = s.say("go to the bed 😀👍").detail
        assert judged["text"] == "go to the bed" and judged["judging"] == "go near the bed", judged
        heard = s.wait_for(lambda st: st.heard.get("solver") == "go to the bed", timeout=10, since=mark)
        assert heard.task_state == "pending", server_log(record_dir)
        again = s.say("lift the robot").detail
        assert again["judging"] == "still the first instruction: go near the bed", again


@pytest.mark.parametrize("prompt", ["go", "count", "lift refer to objects by colour"])
def test_new_with_a_prompt_plays_that_prompt_with_an_agent_setter(server, prompt):
    endpoint, _ = server
    with Session.connect(endpoint, human_role="solver", seed=3, timeout=60.0) as s:
        s.new_episode(seed=7, prompt=prompt)
        s.wait_for(lambda st: st.episode_id == s.episode_id and st.step >= 1, timeout=30)
        start = s.episodes_started[-1]
        assert start.room_seed == 7
        name = prompt.split(" refer")[0]
        assert start.prompt.startswith(PROMPTS[name]), start.prompt
        if "colour" in prompt:
            assert "colour" in start.prompt, start.prompt


def test_a_prompt_no_agent_setter_can_play_is_refused_and_the_episode_goes_on(server):
    endpoint, _ = server
    with Session.connect(endpoint, human_role="solver", seed=3, timeout=60.0) as s:
        episode = s.episode_id
        with pytest.raises(SessionError, match="NewEpisode.prompt: 'juggle'.*count"):
            s.new_episode(prompt="juggle")
        s.wait_for(lambda st: st.step >= 3, timeout=30)
        assert s.latest.episode_id == episode


def test_a_line_said_while_an_episode_ends_is_heard_in_the_next(server):
    endpoint, _ = server
    with Session.connect(endpoint, seed=3, timeout=60.0) as s:
        s.wait_for(lambda st: st.step >= 2, timeout=30)
        s.pause(True)  # no step consumes the line before the episode ends
        s.wait_for(lambda st: st.paused, timeout=10)
        s.say("go to the bed")
        ended = s.end(verdict=False)
        s.pause(False)
        heard = s.wait_for(lambda st: st.heard.get("solver") == "go to the bed", timeout=10)
        assert heard.episode_id == ended.episode_id == s.episodes_started[-1].episode_id
