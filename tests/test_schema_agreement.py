"""The simulator and the recordings schema agree on names they both spell out (neither imports the other)."""

from __future__ import annotations

from recordings import protocol
from sim import actions, room_spec


def test_move_names_agree():
    assert protocol.MOVES == actions.MOVES


def test_role_names_agree():
    assert protocol.ROLES == room_spec.ROLES


def test_a_playroom_is_captured_as_the_schema_says():
    # recordings.capture reads a Playroom by attribute (recordings may not import sim): the names must hold.
    import numpy as np

    from recordings.capture import role_info, start_message, step_message
    from sim import Playroom, SimConfig
    from sim.players import IdlePlayer

    world = Playroom(SimConfig(rendered_roles=("solver",)))
    observations = world.reset(seed=3)
    roles = {role: role_info(IdlePlayer()) for role in protocol.ROLES}
    start = protocol.decode(protocol.encode(start_message(world, "s0", 0, roles, prompt="Lift")))
    assert (start.room_seed, start.nq, start.nv, start.cameras) == (
        3,
        world.model.nq,
        world.model.nv,
        ("solver",),
    )
    assert (start.frame_width, start.frame_height) == world.config.view_size
    assert start.roomspec_json == world.spec.to_json() and start.roles["setter"].name == "idle"
    moves = {"setter": actions.AvatarAction(move=1, say="hi"), "solver": actions.AvatarAction(look=(0.5, 0))}
    step = protocol.decode(protocol.encode(step_message(0, world, observations, moves, "pending")))
    assert (step.step, step.sim_time_s, step.task_check) == (world.step_count, world.time_s, "pending")
    np.testing.assert_array_equal(step.qpos, world.data.qpos)
    setter, solver = step.avatars["setter"], step.avatars["solver"]
    assert (setter.move, setter.say, solver.look.tolist()) == (1, "hi", [0.5, 0.0])
    pose = observations["solver"].pose
    assert solver.pos_m.tolist() == np.float32([*pose.pos_m, pose.camera_pos_m[2]]).tolist()
    assert solver.yaw_rad == np.float32(pose.yaw_rad) and solver.held == observations["solver"].held
    np.testing.assert_array_equal(step.frames["solver"], observations["solver"].rgb)
    assert set(step.frames) == {"solver"}
