"""Privileged referent targets: view cells, per-step labels from recorded positions, the loss, stored
memory across unrolls, and episode ids that repeat across sessions."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from recordings.reader import SessionReader
from recordings.unroll import UnrollConfig
from sim import Playroom, SimConfig
from training.agent.data import UnrollDataset, room_objects
from training.agent.policy import init_weights, load_agent
from training.agent.referents import CLASSES, GRID, NO_TARGET, NOT_IN_VIEW, referent_labels, view_cell
from training.agent.trainer import MEMORY, TrainConfig, train
from training.generate import GenerateConfig, generate, session_of


@pytest.fixture(scope="module")
def sessions(tmp_path_factory):
    """Two generate runs of other seeds: their episode ids are both 0 and 1."""
    out = []
    for seed, prompts in ((3, ("question about colour",)), (5, ("lift",))):
        root = tmp_path_factory.mktemp(f"demos{seed}")
        generate(GenerateConfig(out=str(root), episodes=2, seed=seed, prompts=prompts), progress=False)
        out.append(root / session_of(0))
    return out


def test_view_cells_are_raster_order_from_the_top_left():
    rows, cols = GRID
    assert CLASSES == 1 + rows * cols
    assert view_cell(-1.0, 1.0) == 0
    assert view_cell(0.999, 1.0) == cols - 1
    assert view_cell(-1.0, -1.0) == (rows - 1) * cols
    assert view_cell(1.0, -1.0) == rows * cols - 1  # the frame's edge belongs to the last cell
    assert view_cell(0.0, 0.0) == (rows // 2) * cols + cols // 2


def test_colour_answers_look_at_the_referent(sessions):
    world = Playroom(SimConfig(rendered_roles=()))
    for episode in SessionReader(sessions[0]):
        labels = referent_labels(episode, world)
        says = episode.table(["setter.say", "solver.say"])
        asked = next(t for t, s in enumerate(says.column("setter.say").to_pylist()) if s)
        answered = next(t for t, s in enumerate(says.column("solver.say").to_pylist()) if s)
        assert (labels[:asked] == NO_TARGET).all(), "nothing to point at before the instruction"
        assert (labels[asked:] >= NOT_IN_VIEW).all()
        # The expert turns to the object before saying its colour: at the answer it is in the middle rows.
        rows, cols = GRID
        cell = int(labels[answered]) - 1
        assert cell >= 0 and abs(cell // cols - rows // 2) <= 1 and abs(cell % cols - (cols - 1) / 2) <= 1.5
    world.close()


def test_view_coordinates_put_the_grasp_target_near_the_centre(sessions):
    world = Playroom(SimConfig(rendered_roles=()))
    episode = next(iter(SessionReader(sessions[1])))  # lift: the expert aims at the object to grab it
    from recordings.schema import fixed_column
    from sim.room_spec import RoomSpec

    world.reset(RoomSpec.from_json(episode.start.roomspec_json))
    table = episode.table(["qpos", "solver.grab", "solver.held"])
    qpos, held = fixed_column(table, "qpos", "<f8"), table.column("solver.held").to_numpy()
    grabbed = next(t for t in range(1, len(held)) if held[t] >= 0 and held[t - 1] < 0)
    world.pose_kinematics(qpos[grabbed - 1])  # the step whose grab took it: the object is under the reticle
    objects, _ = world.view_coordinates("solver")
    x, y, depth = objects[held[grabbed]]
    assert depth > 0 and abs(x) < 0.35 and abs(y) < 0.35
    world.close()


def test_repeated_episode_ids_keep_their_own_rooms(sessions):
    episodes = [e for s in sessions for e in SessionReader(s)]
    assert [e.start.episode_id for e in episodes] == [0, 1, 0, 1]
    dataset = UnrollDataset(episodes, UnrollConfig(length=8, role="solver"), referents=True)
    rooms = [room_objects(e) for e in episodes]
    for item in dataset.items:
        # Every visible (colour, type) pair is one of its own episode's objects.
        for t in range(len(item["valid"])):
            pairs = item["visible"][t][item["visible"][t][:, 0] >= 0].numpy()
            if not len(pairs):
                continue
            source = int(item["source"][t])
            own = {tuple(p) for p in rooms[source]}
            assert {tuple(p) for p in pairs} <= own
        assert item["referent"].shape == item["valid"].shape
    labelled = torch.cat([item["referent"] for item in dataset.items])
    assert (labelled > NOT_IN_VIEW).any() and (labelled == NO_TARGET).any()


def _config(sessions, out, **overrides):
    values = dict(
        data=tuple(str(s) for s in sessions), out=str(out), preset="tiny", steps=4, batch_size=3, unroll=8,
        lr=1e-3, checkpoint_every=2, log_every=1, seed=7, carry_memory=True, timeline=False,
        agent={"referent_weight": 2.0},
    )  # fmt: skip
    return TrainConfig(**{**values, **overrides})


def test_referent_loss_and_carried_memory_resume_bit_identically(sessions, tmp_path):
    lines = train(_config(sessions, tmp_path / "straight"))
    assert all(0 < line["referent"] < 2 * np.log(CLASSES) for line in lines)
    memory = tmp_path / "straight" / "checkpoints" / "step_00000004" / MEMORY
    from safetensors.torch import load_file

    stored = load_file(str(memory))
    assert stored["h"].abs().sum() > 0, "trained unrolls left their memory to their successors"
    train(_config(sessions, tmp_path / "split", steps=2))
    train(_config(sessions, tmp_path / "split"), resume=True)
    a, _ = load_agent(tmp_path / "straight" / "checkpoints" / "step_00000004")
    b, _ = load_agent(tmp_path / "split" / "checkpoints" / "step_00000004")
    for (name, x), (_, y) in zip(a.state_dict().items(), b.state_dict().items(), strict=True):
        torch.testing.assert_close(y, x, rtol=0, atol=0, msg=name)


def test_a_referent_head_starts_fresh_from_a_checkpoint_without_one(sessions, tmp_path):
    train(_config(sessions, tmp_path / "plain", agent={}, carry_memory=False, steps=2))
    source = tmp_path / "plain" / "checkpoints" / "step_00000002"
    with_head = _config(sessions, tmp_path / "head", init_from=str(source), steps=2)
    from training.agent.modeling import Agent

    agent = Agent(with_head.agent_config())
    fresh = {k: v.clone() for k, v in agent.state_dict().items() if k.startswith("referent_head.")}
    init_weights(agent, source)
    plain, _ = load_agent(source)
    for name, value in plain.state_dict().items():
        torch.testing.assert_close(agent.state_dict()[name], value, rtol=0, atol=0, msg=name)
    for name, value in fresh.items():
        torch.testing.assert_close(agent.state_dict()[name], value, rtol=0, atol=0, msg=name)
    with pytest.raises(ValueError, match="differs in"):
        init_weights(
            Agent(_config(sessions, tmp_path / "x", agent={"lstm_hidden": 8}).agent_config()), source
        )


def test_object_cells_name_the_cell_of_every_object_in_the_frame(sessions):
    from recordings.schema import fixed_column
    from sim.room_spec import RoomSpec
    from training.agent.referents import object_cells

    world = Playroom(SimConfig(rendered_roles=()))
    episode = next(iter(SessionReader(sessions[1])))
    cells = object_cells(episode, world)
    table = episode.table(["qpos", "solver.visible"])
    assert cells.shape == (table.num_rows, len(RoomSpec.from_json(episode.start.roomspec_json).objects))
    qpos = fixed_column(table, "qpos", "<f8")
    for t in (0, table.num_rows // 2, table.num_rows - 1):
        world.pose_kinematics(qpos[t])
        xy, _ = world.view_coordinates("solver")
        for i, (x, y, depth) in enumerate(xy):
            inside = depth > 0 and abs(x) <= 1 and abs(y) <= 1
            assert cells[t, i] == (view_cell(x, y) if inside else -1)
        # An object the recording saw has its centre or top in the frame: nearly always a cell.
    seen = [(t, i) for t, v in enumerate(table.column("solver.visible").to_pylist()) for i in v]
    assert seen and np.mean([cells[t, i] >= 0 for t, i in seen]) > 0.9
    world.close()


def test_the_view_map_targets_mark_the_proposed_pairs_cells():
    from training.agent.losses import object_in_view_targets

    visible = torch.tensor([[[[3, 7], [4, 8], [-1, -1]]]])  # (B=1, T=1, K=3, 2)
    cells = torch.tensor([[[5, 29, -1]]])
    candidates = torch.tensor([[3, 7], [9, 9]])
    for seed in range(20):
        plain = object_in_view_targets(visible, candidates, torch.Generator().manual_seed(seed))
        mapped = object_in_view_targets(visible, candidates, torch.Generator().manual_seed(seed), cells)
        assert plain.cells is None
        assert torch.equal(plain.pair, mapped.pair) and torch.equal(plain.label, mapped.label), "same draws"
        pair = tuple(mapped.pair[0, 0].tolist())
        expected = {(3, 7): {5}, (4, 8): {29}}.get(pair, set())
        assert set(torch.nonzero(mapped.cells[0, 0]).flatten().tolist()) == expected
        assert bool(mapped.label[0, 0]) == bool(expected)


def test_the_view_map_trains_from_cached_sessions_and_from_a_checkpoint_without_it(sessions, tmp_path):
    lines = train(_config(sessions, tmp_path / "plain", agent={}, carry_memory=False, steps=2))
    assert "view_map" not in lines[-1]
    source = tmp_path / "plain" / "checkpoints" / "step_00000002"
    config = _config(
        sessions, tmp_path / "map", agent={"view_map_weight": 5.0}, init_from=str(source), unroll_cache=True
    )
    lines = train(config)
    # Zero-initialised last layer: every logit starts at 0, so the first loss is ln 2 per cell.
    assert lines[0]["view_map"] == pytest.approx(np.log(2), abs=1e-3)
    assert all(0 < line["view_map"] < 1 for line in lines)
    agent, _ = load_agent(tmp_path / "map" / "checkpoints" / "step_00000004")
    assert hasattr(agent, "view_map_mlp")


def test_bearings_follow_the_referent_in_and_out_of_view(sessions):
    from recordings.schema import fixed_column
    from sim.room_spec import RoomSpec
    from training.agent.referents import referent_bearings

    world = Playroom(SimConfig(rendered_roles=()))
    episode = next(iter(SessionReader(sessions[1])))  # lift: one object the words name
    bearings = referent_bearings(episode, world)
    labels = referent_labels(episode, world)
    assert bearings.shape == (episode.num_steps, 2) and bearings.dtype == np.float32
    assert np.array_equal(np.isnan(bearings).any(1), labels == NO_TARGET), "a bearing wherever a label"
    known = ~np.isnan(bearings[:, 0])
    assert (np.abs(bearings[known, 0]) <= np.pi).all() and (np.abs(bearings[known, 1]) <= np.pi / 2).all()
    table = episode.table(["qpos", "solver.held"])
    qpos, held = fixed_column(table, "qpos", "<f8"), table.column("solver.held").to_numpy()
    world.reset(RoomSpec.from_json(episode.start.roomspec_json))
    tan_x = world._tan_half_fov_xy[0]
    grabbed = next(t for t in range(1, len(held)) if held[t] >= 0 and held[t - 1] < 0)
    # The step whose grab took it: the object is under the reticle (its centre within |x| 0.35 of the
    # frame's middle, as test_view_coordinates_put_the_grasp_target_near_the_centre has it: 15 degrees).
    assert np.hypot(*bearings[grabbed - 1]) < np.radians(15)
    world.pose_kinematics(qpos[grabbed - 1])
    (x, y, depth), target = world.view_coordinates("solver")[0][held[grabbed]], held[grabbed]
    assert bearings[grabbed - 1, 0] == pytest.approx(np.arctan(x * tan_x), abs=1e-5)  # the same yaw
    assert np.sign(bearings[grabbed - 1, 1]) == np.sign(y) or abs(y) < 1e-3
    # Out of view too: somewhere before the grab the object is outside the frame, and still has a bearing.
    out = []
    for t in np.flatnonzero(known):
        world.pose_kinematics(qpos[t])
        x, y, depth = world.view_coordinates("solver")[0][target]
        if depth <= 0 or abs(x) > 1 or abs(y) > 1:
            out.append(t)
    assert out and np.isfinite(bearings[out]).all()
    assert np.abs(bearings[out]).max() > np.radians(30), "outside the frame is beyond its half-angles"
    world.close()


def test_the_bearing_loss_by_hand():
    from types import SimpleNamespace

    from torch import nn

    from training.agent.losses import Batch, bearing_directions, referent_bearing

    half = np.pi / 2
    directions = bearing_directions(torch.tensor([[0.0, 0.0], [half, 0.0], [-half, 0.0], [0.0, half]]))
    expected = torch.tensor([[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    torch.testing.assert_close(directions, expected, atol=1e-6, rtol=0)
    # A head that always points straight ahead (x2: only its direction counts).
    head = nn.Linear(1, 3)
    nn.init.zeros_(head.weight)
    head.bias.data = torch.tensor([0.0, 0.0, -2.0])
    agent = SimpleNamespace(bearing_head=head)
    output = SimpleNamespace(core=torch.zeros(1, 3, 1))
    bearing = torch.tensor([[[0.0, 0.0], [half, 0.0], [float("nan"), float("nan")]]])
    batch = Batch(inputs=None, actions=None, valid=torch.ones(1, 3, dtype=torch.bool), bearing=bearing)
    # Right on (0) and 90 degrees off (chord sqrt 2); the unlabelled step does not count.
    assert float(referent_bearing(agent, output, batch).detach()) == pytest.approx(np.sqrt(2) / 2, abs=1e-4)
    batch = batch._replace(valid=torch.tensor([[True, False, True]]))
    assert float(referent_bearing(agent, output, batch).detach()) == pytest.approx(0.0, abs=1e-3)


def test_the_bearing_head_trains_from_cached_sessions_and_resumes(sessions, tmp_path):
    plain = _config(sessions, tmp_path / "plain", agent={}, carry_memory=False, steps=2)
    train(plain)
    source = tmp_path / "plain" / "checkpoints" / "step_00000002"
    agent = {"bearing_weight": 2.0}
    config = _config(sessions, tmp_path / "b", agent=agent, init_from=str(source), unroll_cache=True, steps=2)
    lines = train(config)
    assert all(0 < line["bearing"] <= 2 for line in lines)
    lines = train(_config(sessions, tmp_path / "b", agent=agent, unroll_cache=True), resume=True)
    assert lines[-1]["step"] == 4 and "bearing" in lines[-1]
    assert hasattr(load_agent(tmp_path / "b" / "checkpoints" / "step_00000004")[0], "bearing_head")
    lines = train(_config(sessions, tmp_path / "u", agent=agent, steps=1))  # decoded without a cache
    assert 0 < lines[0]["bearing"] <= 2


def test_a_run_saved_before_a_field_existed_resumes(sessions, tmp_path):
    import json

    from training.agent.trainer import TRAIN_CONFIG

    run = tmp_path / "old"
    train(_config(sessions, run, agent={}, carry_memory=False, steps=2))
    saved = json.loads((run / TRAIN_CONFIG).read_text())
    del saved["agent"]["bearing_weight"]  # as a run from before the bearing loss wrote it
    (run / TRAIN_CONFIG).write_text(json.dumps(saved))
    lines = train(_config(sessions, run, agent={}, carry_memory=False), resume=True)
    assert lines[-1]["step"] == 4
    saved["agent"]["lstm_hidden"] += 1  # a real difference still refuses
    (run / TRAIN_CONFIG).write_text(json.dumps(saved))
    with pytest.raises(ValueError, match="another AgentConfig"):
        train(_config(sessions, run, agent={}, carry_memory=False, steps=6), resume=True)
