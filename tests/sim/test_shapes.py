"""Every catalogue type's shape: budgets, sizes, surfaces, physics at rest, and that each looks different."""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
import pytest

from sim import shapes
from sim.catalogue import CONTAINERS, DETAIL_RGB, FURNITURE, OBJECT_COLOURS, SMALL_OBJECTS
from sim.contact_sheet import contact_sheet, render_shape, save_contact_sheet, shape_scene, upscale
from sim.furniture import PLACE_MARGIN_M
from sim.mjcf import shape_geoms, vec
from sim.shape_registry import BUILDERS, get_shape, registered_shapes

ALL = SMALL_OBJECTS + FURNITURE
BALLS = ("basketball", "football")
FLOOR_RGB = np.array([0.74, 0.68, 0.6]) * 255


def triangles(shape: shapes.Shape) -> int:
    return sum(len(p.mesh.faces) for p in shape.parts)


def visual_points(shape: shapes.Shape) -> np.ndarray:
    return np.concatenate([p.mesh.vertices for p in shape.parts])  # (N, 3)


def collider_points(shape: shapes.Shape) -> np.ndarray:
    return np.concatenate([c.corners() for c in shape.colliders])  # (8 * C, 3)


def test_every_catalogue_type_has_a_shape():
    assert sorted(registered_shapes()) == sorted(ALL)


@pytest.mark.parametrize("name", SMALL_OBJECTS)
def test_small_object_budgets_and_size(name):
    shape = get_shape(name)
    assert len(shape.parts) <= 3, "at most 3 draw calls per small object"
    assert triangles(shape) <= 200
    assert len(shape.colliders) <= 4
    hx, hy, height = shape.half_extents
    assert hx <= 0.2 + 1e-9 and hy <= 0.2 + 1e-9, f"footprint half extents {hx:.3f}, {hy:.3f} > 0.2 m"
    assert 0.06 <= height <= 0.4 + 1e-9
    assert 0.1 <= shape.mass_kg <= 1.0
    assert not shape.surfaces


@pytest.mark.parametrize("name", FURNITURE)
def test_furniture_budgets_and_size(name):
    shape = get_shape(name)
    assert len(shape.parts) <= 4, "at most 4 draw calls per furniture item"
    assert triangles(shape) <= 250
    assert all(c.type == "box" for c in shape.colliders)
    hx, hy, height = shape.half_extents
    max_depth, max_width = (2.0, 1.4) if name == "bed" else (1.0, 2.0)
    assert 2 * hx <= max_depth + 1e-9 and 2 * hy <= max_width + 1e-9 and height <= 2.1
    assert height >= 0.3, "furniture is human-scale"


@pytest.mark.parametrize("name", ALL)
def test_shape_rests_on_the_floor_and_colliders_cover_it(name):
    shape = get_shape(name)
    seen, felt = visual_points(shape), collider_points(shape)
    assert abs(seen[:, 2].min()) < 0.005 and abs(felt[:, 2].min()) < 0.005
    tolerance = 0.035 if name in SMALL_OBJECTS else 0.06
    np.testing.assert_array_less(felt.min(axis=0), seen.min(axis=0) + tolerance)
    np.testing.assert_array_less(seen.max(axis=0), felt.max(axis=0) + tolerance)


@pytest.mark.parametrize("name", ALL)
def test_parts_are_closed_outward_meshes_in_known_colours(name):
    shape = get_shape(name)
    assert shape.parts[0].colour == "main", "the first part carries the object's colour"
    for part in shape.parts:
        assert part.colour == "main" or part.colour in DETAIL_RGB
        v, f = part.mesh.vertices, part.mesh.faces
        assert f.min() >= 0 and f.max() < len(v)
        # Positive signed volume: faces wound counter-clockwise seen from outside.
        volume = np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() / 6
        assert volume > 0


@pytest.mark.parametrize("name", FURNITURE)
def test_furniture_surfaces_hold_objects(name):
    shape = get_shape(name)
    if name == "wardrobe":
        assert not shape.surfaces, "the wardrobe's top is out of reach"
        return
    assert shape.surfaces
    assert any(s.container for s in shape.surfaces) == (name in CONTAINERS)
    hx, hy, _ = shape.half_extents
    boxes = [c for c in shape.colliders if c.euler_deg == (0.0, 0.0, 0.0)]
    for s in shape.surfaces:
        (cx, cy), (sx, sy) = s.center_xy, s.half_xy
        assert abs(cx) + sx + PLACE_MARGIN_M <= hx + 1e-9 and abs(cy) + sy + PLACE_MARGIN_M <= hy + 1e-9
        assert 0.05 < s.clearance_m and s.z_m + s.clearance_m <= 2.1 + 1.0
        lo = np.array([cx - sx, cy - sy, s.z_m + 0.005])
        hi = np.array([cx + sx, cy + sy, s.z_m + s.clearance_m - 0.005])
        for c in boxes:
            c_lo, c_hi = np.array(c.pos) - c.size, np.array(c.pos) + c.size
            assert not np.all((c_lo < hi) & (c_hi > lo)), (
                f"a collider at {c.pos} blocks the surface at z={s.z_m}"
            )
        supports = [
            c
            for c in boxes
            if abs(c.pos[2] + c.size[2] - s.z_m) < 0.01
            and abs(cx - c.pos[0]) < c.size[0]
            and abs(cy - c.pos[1]) < c.size[1]
        ]
        assert supports, f"nothing to stand on under the surface at z={s.z_m}"


def test_dining_table_has_room_underneath():
    table = get_shape("dining table")
    top = max(c.pos[2] + c.size[2] for c in table.colliders)
    under = [
        c for c in table.colliders if abs(c.pos[0]) < 0.3 and abs(c.pos[1]) < 0.5 and c.pos[2] < top - 0.1
    ]
    assert not under


def _grasp_model(name: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(shape_scene(name, "red", 8, 8, yaw_deg=0.0))


@pytest.mark.parametrize("name", SMALL_OBJECTS)
def test_small_object_is_hit_by_a_camera_ray(name):
    model = _grasp_model(name)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    target = np.array([0.0, 0.0, get_shape(name).height_m / 2])
    groups = np.array([0, 0, 0, 1, 0, 0], dtype=np.uint8)  # colliders only
    geom = np.zeros(1, dtype=np.int32)
    for yaw in np.radians([0, 90, 180, 270]):
        eye = np.array([np.cos(yaw), np.sin(yaw), 1.2])
        assert mujoco.mj_ray(model, data, eye, target - eye, groups, 1, -1, geom) > 0, (
            f"ray from yaw {yaw:.2f} missed"
        )


def _drop_model(name: str) -> mujoco.MjModel:
    assets: dict[str, str] = {}
    geoms = shape_geoms(get_shape(name), 1.0, "red", assets, collide="2 15", mass=True)
    return mujoco.MjModel.from_xml_string(
        '<mujoco><compiler angle="radian"/><option timestep="0.002" integrator="implicitfast" cone="pyramidal"/>'
        '<default><geom solref="0.01 1" friction="0.8 0.01 0.001"/></default>'
        f"<asset>{''.join(assets.values())}</asset><worldbody>"
        '<geom type="plane" size="5 5 0.1" contype="8" conaffinity="15"/>'
        f'<body pos="{vec((0, 0, 0.002))}"><freejoint/>{geoms}</body></worldbody></mujoco>'
    )


@pytest.mark.parametrize("name", SMALL_OBJECTS)
def test_small_object_stays_put_on_the_floor(name):
    model = _drop_model(name)
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=500)
    up = data.xmat[1].reshape(3, 3)[:, 2]
    assert up[2] > 0.97 or name in BALLS, f"tipped over: up axis {up}"
    assert np.linalg.norm(data.xpos[1][:2]) < 0.03, f"slid or rolled to {data.xpos[1]}"


@pytest.mark.parametrize("name", ALL)
def test_building_twice_gives_identical_geometry(name):
    first, second = BUILDERS[name](), BUILDERS[name]()  # builders, bypassing the cache
    assert len(first.parts) == len(second.parts)
    for a, b in zip(first.parts, second.parts, strict=True):
        np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)
        np.testing.assert_array_equal(a.mesh.faces, b.mesh.faces)
    assert first.colliders == second.colliders and first.surfaces == second.surfaces


@pytest.fixture(scope="module")
def renders() -> dict[str, np.ndarray]:
    return {name: render_shape(name, "red").astype(np.float64) for name in ALL}


def test_every_type_renders_a_shape_that_fills_its_tile(renders):
    for name, image in renders.items():
        assert image.shape == (72, 96, 3)
        covered = np.mean(np.abs(image - FLOOR_RGB).max(axis=2) > 30)
        assert covered > 0.1, f"{name} covers only {covered:.0%} of its tile"


def test_every_type_looks_different_from_every_other(renders):
    for a, b in itertools.combinations(renders, 2):
        difference = np.abs(renders[a] - renders[b]).mean()
        assert difference > 10, f"{a!r} and {b!r} look alike at 96x72 (mean abs difference {difference:.1f})"


def test_contact_sheet_tiles_every_type(tmp_path):
    sheet = contact_sheet(label=False)
    rows = -(-len(ALL) // 6)
    assert sheet.shape == (rows * 72, 6 * 96, 3)
    np.testing.assert_array_equal(sheet[:72, :96], render_shape(ALL[0], OBJECT_COLOURS[0]))
    path = save_contact_sheet(str(tmp_path / "sheet.png"), scale=2)
    import cv2

    assert cv2.imread(path).shape == (rows * (72 + 14) * 2, 6 * 96 * 2, 3)


def test_upscale_repeats_pixels():
    image = np.arange(12, dtype=np.uint8).reshape(2, 2, 3)
    big = upscale(image, 3)
    assert big.shape == (6, 6, 3)
    np.testing.assert_array_equal(big[::3, ::3], image)
    np.testing.assert_array_equal(big[2, 5], image[0, 1])
