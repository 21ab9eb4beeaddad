"""A neural policy's internals travel with every live step and land in the viewer: probabilities as time
series, the move distribution as a bar chart (a tiny random-init checkpoint saved here); a hosted reward
model's per-step reward as its own time series."""

from __future__ import annotations

import math

import pytest
import rerun
import torch
from live_testlib import running_server, server_log

from agent_server.config import ServerConfig
from playclient import Session
from playclient.viewer import Viewer
from recordings import live
from recordings.protocol import ProtocolError
from training.agent.configuration import TINY
from training.agent.modeling import Agent
from training.agent.policy import Policy
from training.rl.discriminator import Discriminator, save_discriminator
from training.rl.discriminator_config import DISCRIMINATOR_PRESETS

SCALARS = ("grab_prob", "look_noop_prob", "key_noop_prob", "lang_noop_prob", "value")


def _step(internals):
    return live.LiveStep("s-001", 0, 1, 0.0, 1.0, internals=internals)


def test_internals_are_floats_or_vectors_on_the_wire():
    step = _step({"reward": 0.25, "move_probs": tuple([1 / 9] * 9)})
    assert live.decode(live.encode(step)).internals == step.internals
    for bad in ({"x": (1.0,) * (live.MAX_INTERNAL_VALUES + 1)}, {"x": ()}, {"x": "high"}, {"x": math.nan}):
        with pytest.raises(ProtocolError, match=r"LiveStep.internals\['x'\]"):
            _step(bad)


def test_a_policy_publishes_its_internals_and_the_viewer_plots_them(tmp_path):
    torch.manual_seed(0)
    checkpoint = tmp_path / "tiny"
    Policy(Agent(TINY)).save(checkpoint)
    rrd = tmp_path / "live.rrd"
    with running_server(tmp_path / "rec", "--policy", str(checkpoint)) as (process, endpoint):
        with Session.connect(endpoint, seed=3, timeout=120.0) as s:
            viewer = Viewer("file", path=str(rrd))
            s.listeners.append(viewer)
            first = s.wait_for(lambda st: bool(st.internals), timeout=60)
            # Listeners run after wait_for sees a step: wait past 5 so the viewer has logged at least 5.
            s.wait_for(lambda st: st.step >= first.step + 10, timeout=30)
            viewer.close()
            latest = s.latest
        assert process.poll() is None, server_log(tmp_path / "rec")
    internals = latest.internals
    assert set(internals) == {"move_probs", *SCALARS}
    moves = internals["move_probs"]
    assert len(moves) == 9 and math.isclose(sum(moves), 1.0, abs_tol=1e-5)
    assert all(0.0 <= internals[k] <= 1.0 for k in SCALARS if k != "value")

    rows: dict[str, int] = {}
    for chunk in rerun.chunk.RrdReader(str(rrd)).stream():
        rows[chunk.entity_path] = rows.get(chunk.entity_path, 0) + chunk.num_rows
    assert rows.get("/policy_bars/move_probs", 0) >= 5
    for name in SCALARS:
        assert rows.get(f"/policy/{name}", 0) >= 5, (name, sorted(rows))
    assert rows.get("/solver", 0) >= 5


def test_a_hosted_reward_model_publishes_the_solvers_reward_and_the_viewer_plots_it(tmp_path):
    torch.manual_seed(0)
    save_discriminator(Discriminator(DISCRIMINATOR_PRESETS["tiny"]), tmp_path / "rm")
    rrd = tmp_path / "reward.rrd"
    with running_server(tmp_path / "rec", "--reward-model", str(tmp_path / "rm")) as (process, endpoint):
        with Session.connect(endpoint, seed=3, timeout=120.0) as s:
            viewer = Viewer("file", path=str(rrd))
            s.listeners.append(viewer)
            first = s.wait_for(lambda st: "reward" in st.internals, timeout=60)
            s.say("lift the red robot")
            later = s.wait_for(lambda st: st.step >= first.step + 10, timeout=30)
            viewer.close()
        assert process.poll() is None, server_log(tmp_path / "rec")
    assert set(later.internals) == {"reward"}  # the scripted solver has no internals of its own
    assert math.isfinite(later.internals["reward"]) and later.internals["reward"] > 0
    rows: dict[str, int] = {}
    for chunk in rerun.chunk.RrdReader(str(rrd)).stream():
        rows[chunk.entity_path] = rows.get(chunk.entity_path, 0) + chunk.num_rows
    assert rows.get("/reward", 0) >= 5, sorted(rows)


def test_a_reward_model_directory_without_weights_is_refused(tmp_path):
    with pytest.raises(ValueError, match="reward_model"):
        ServerConfig(reward_model=str(tmp_path))
