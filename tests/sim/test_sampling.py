"""The room sampler: the paper's counts and ranges, no interpenetration, determinism, the held-out orange duck."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from sim.catalogue import OBJECT_COLOURS, SMALL_OBJECTS
from sim.mjcf import BuildOptions, build_mjcf
from sim.room_spec import ROLES
from sim.sampling import HELD_OUT_PAIRS, colours_for, held_out_pairs_in, sample_room, sample_room_from

OPTIONS = BuildOptions(timestep_s=1 / 240, max_view_width=96, max_view_height=72)
SEEDS = range(100)


def test_same_seed_same_room_and_generator_is_explicit():
    assert sample_room(7) == sample_room(7)
    assert sample_room(7) != sample_room(8)
    assert sample_room_from(np.random.default_rng(5)) == sample_room_from(np.random.default_rng(5))


@pytest.mark.parametrize("bad", [-1, 1.5, "3", None, True])
def test_bad_seed_is_rejected(bad):
    with pytest.raises(ValueError, match="seed"):
        sample_room(bad)


def test_counts_and_ranges_over_100_seeds():
    for seed in SEEDS:
        spec = sample_room(seed)
        w, d = spec.size_m
        nw, nd = spec.notch_m
        assert 6 <= w <= 10 and 6 <= d <= 10, seed  # the two longest walls
        assert w - nw >= 4 and d - nd >= 4, seed  # no part narrower than 4 m
        lengths = sorted(math.dist(a, b) for a, b in spec.walls())
        assert lengths[-2:] == sorted([w, d])
        assert 2 <= len(spec.furniture) <= 4, seed
        assert 0 <= len(spec.shelves) <= 8, seed
        assert any(f.kind == "door" for f in spec.features), seed
        floor = [o for o in spec.objects if o.support == "floor"]
        raised = [o for o in spec.objects if o.support != "floor"]
        assert 2 <= len(floor) <= 6 and 2 <= len(raised) <= 6, seed
        for role in ROLES:
            assert spec.contains(*spec.avatars[role].pos_m, margin=0.25), (seed, role)


def _penetrations(model, data, tolerance_m=1e-3):
    bad = []
    for c in data.contact[: data.ncon]:
        if c.dist < -tolerance_m:
            names = [
                mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, model.geom_bodyid[g])
                for g in (c.geom1, c.geom2)
            ]
            bad.append((names, c.dist))
    return bad


def test_nothing_interpenetrates_at_reset_and_objects_rest_within_half_a_second():
    steps = round(0.5 / OPTIONS.timestep_s)
    for seed in SEEDS:
        spec = sample_room(seed)
        model = mujoco.MjModel.from_xml_string(build_mjcf(spec, OPTIONS))
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        assert _penetrations(model, data) == [], seed
        mujoco.mj_step(model, data, nstep=steps)
        free = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
        for j in free:
            v = data.qvel[model.jnt_dofadr[j] : model.jnt_dofadr[j] + 6]
            assert np.linalg.norm(v[:3]) < 0.05, (
                seed,
                mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j),
                v,
            )
        for i, o in enumerate(spec.objects):
            z0 = o.pos_m[2]
            body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"object_{i}")
            assert abs(data.xpos[body][2] - z0) < 0.05, (seed, i, o.type, o.support)


DUCK = ("orange", "rubber duck")
EXCLUSION_SEEDS = range(2000)  # ~2.5% of unrestricted rooms hold an orange duck, so ~50 of these


def test_held_out_pair_is_the_papers_orange_duck_in_catalogue_names():
    assert HELD_OUT_PAIRS == (DUCK,)
    assert DUCK[0] in OBJECT_COLOURS and DUCK[1] in SMALL_OBJECTS
    assert colours_for("rubber duck") == tuple(c for c in OBJECT_COLOURS if c != "orange")
    assert colours_for("rubber duck", exclude=()) == OBJECT_COLOURS
    assert colours_for("car") == OBJECT_COLOURS


def test_no_orange_duck_by_default_but_its_colour_and_type_still_appear():
    orange_other, duck_other = 0, 0
    for seed in EXCLUSION_SEEDS:
        room = sample_room(seed)
        assert held_out_pairs_in(room) == (), seed
        assert not any((o.colour, o.type) == DUCK for o in room.objects), seed
        orange_other += sum(o.colour == "orange" for o in room.objects)
        duck_other += sum(o.type == "rubber duck" for o in room.objects)
    # The paper's point: orange and ducks are both seen, only never together.
    assert orange_other > 500 and duck_other > 500, (orange_other, duck_other)


def test_exclude_empty_restores_the_unrestricted_distribution_with_orange_ducks():
    ducks = [s for s in range(300) if held_out_pairs_in(sample_room(s, exclude=())) == (DUCK,)]
    assert len(ducks) >= 3, ducks  # ~2.5% of rooms


def test_exclusion_keeps_sampling_deterministic_per_seed_and_generator():
    seed = _first_seed_with_orange_duck_unrestricted()
    assert sample_room(seed) == sample_room(seed)
    assert sample_room_from(np.random.default_rng(seed)) == sample_room_from(np.random.default_rng(seed))
    assert sample_room(seed, exclude=()) == sample_room(seed, exclude=())
    assert held_out_pairs_in(sample_room(seed, exclude=())) == (DUCK,)
    assert held_out_pairs_in(sample_room(seed)) == ()


def test_exclude_can_name_other_pairs_and_furniture():
    seeds = range(100)
    counts = {}
    for seed in seeds:
        for f in sample_room(seed, exclude=()).furniture:
            counts[(f.colour, f.type)] = counts.get((f.colour, f.type), 0) + 1
    pair = max(counts, key=counts.get)  # a furniture pair that these seeds do draw
    for seed in seeds:
        room = sample_room(seed, exclude=(pair, DUCK))
        assert held_out_pairs_in(room, (pair, DUCK)) == (), seed


@pytest.mark.parametrize(
    ("exclude", "match"),
    [
        ("orange", "pairs"),
        ((("orange",),), "pair"),
        ((("beige", "rubber duck"),), "colour 'beige'.*allowed"),
        ((("orange", "duck"),), "type 'duck'.*allowed"),
        (tuple((c, "car") for c in OBJECT_COLOURS), "every colour of 'car'"),
    ],
)
def test_bad_exclude_is_rejected_naming_the_field(exclude, match):
    with pytest.raises(ValueError, match=f"exclude.*{match}"):
        sample_room(0, exclude=exclude)


def _first_seed_with_orange_duck_unrestricted() -> int:
    return next(s for s in EXCLUSION_SEEDS if held_out_pairs_in(sample_room(s, exclude=())))
