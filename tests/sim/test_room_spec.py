"""RoomSpec: exact JSON round trips, rebuilds bit for bit, and clear errors for bad JSON."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest

from sim.mjcf import BuildOptions, build_mjcf
from sim.room_spec import RoomSpec
from sim.sampling import sample_room

OPTIONS = BuildOptions(timestep_s=1 / 240, max_view_width=96, max_view_height=72)


@pytest.mark.parametrize("seed", range(10))
def test_json_round_trip_is_exact(seed):
    spec = sample_room(seed)
    again = RoomSpec.from_json(spec.to_json())
    assert again == spec
    assert again.to_json() == spec.to_json()


def test_rebuilding_from_json_gives_the_same_model_bit_for_bit():
    spec = sample_room(3)
    again = RoomSpec.from_json(spec.to_json())
    xml_a, xml_b = build_mjcf(spec, OPTIONS), build_mjcf(again, OPTIONS)
    assert xml_a == xml_b
    a, b = mujoco.MjModel.from_xml_string(xml_a), mujoco.MjModel.from_xml_string(xml_b)
    for field in (
        "geom_pos",
        "geom_quat",
        "geom_size",
        "geom_rgba",
        "body_pos",
        "body_quat",
        "body_mass",
        "mesh_vert",
    ):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)


@pytest.mark.parametrize(
    ("mutate", "field"),
    [
        (lambda d: d.update(size_m=[5.0, 8.0]), "size_m"),
        (lambda d: d.update(notch_m=[5.0, 1.0]), "notch_m"),
        (lambda d: d.update(wall_colour="beige"), "wall_colour"),
        (lambda d: d["objects"][0].update(type="spaceship"), "objects[0].type"),
        (lambda d: d["objects"][0].update(colour="teal"), "objects[0].colour"),
        (lambda d: d["objects"][0].update(support="ceiling"), "objects[0].support"),
        (lambda d: d["objects"][0].update(pos_m=[1.0, "x", 0.0]), "objects[0].pos_m"),
        (lambda d: d["objects"][0].update(wings=2), "objects[0]"),
        (lambda d: d["furniture"][0].update(size="huge"), "furniture[0].size"),
        (lambda d: d["avatars"].pop("setter"), "avatars"),
        (lambda d: d.update(version=99), "version"),
        (lambda d: d.pop("features"), "features"),
    ],
)
def test_bad_json_names_the_field(mutate, field):
    raw = json.loads(sample_room(1).to_json())
    mutate(raw)
    with pytest.raises(ValueError, match=field.replace("[", r"\[").replace("]", r"\]")):
        RoomSpec.from_json(json.dumps(raw))


@pytest.mark.parametrize("text", ["", "{", "[]", "null", b"\xff\xfe", '{"version": 1}'])
def test_malformed_json_is_a_value_error(text):
    with pytest.raises(ValueError, match="RoomSpec"):
        RoomSpec.from_json(text)
