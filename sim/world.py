"""`Playroom`: the two-avatar simulation that the server, the scripted players and `PlayroomEnv` drive.

Each `step` takes one action per role, advances physics by one observation step (1/30 s) and returns one
`AvatarObservation` per role: the first-person RGB image with the grasp target outlined, the words the
other avatar said this step, and privileged data (poses, held object, objects in view, grasp target).

Holding: each avatar has a mocap "hand" placed on its view axis; grabbing activates a soft weld between
the hand and the object. The object keeps colliding, so it pushes, touches and rests on things, and it
follows the view: looking up lifts it. All holding state lives in `MjData` (`mocap_pos`, `mocap_quat`,
`eq_active`), so `get_state`/`set_state` capture it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from sim.actions import MOVE_DIRECTIONS, AvatarAction
from sim.catalogue import SIZE_SCALE
from sim.config import SimConfig
from sim.mjcf import (
    CAMERA_FORWARD_M,
    EYE_HEIGHT_M,
    GROUP_AVATAR,
    GROUP_CEILING,
    GROUP_MESH,
    GROUP_SHELL,
    BuildOptions,
    build_mjcf,
    furniture_body,
    hold_weld,
    object_body,
)
from sim.render import RoomRenderer, draw_box_outline, project
from sim.room_scene import furniture_of, landmarks_of
from sim.room_spec import ROLES, RoomSpec
from sim.sampling import AVATAR_RADIUS_M, sample_room
from sim.scene import SceneAvatar, SceneObject, SceneState
from sim.shape_registry import get_shape

_RAY_GROUPS = np.array([1, 0, 0, 1, 0, 0], dtype=np.uint8)  # shell + colliders: what blocks sight and grasp
_SHELL_GROUP = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)  # walls, floor, shelves, doors and windows
BOX_RGB = (255, 255, 255)
"""Colour of the grasp-target outline drawn into observations."""


@dataclass(frozen=True)
class AvatarPose:
    """Where an avatar is and where it looks."""

    pos_m: tuple[float, float]
    """Base position on the floor."""
    yaw_rad: float
    """Heading; 0 looks along +x, positive turns left."""
    pitch_rad: float
    """View pitch; positive looks up."""
    camera_pos_m: tuple[float, float, float]
    """Position of the first-person camera."""


@dataclass(frozen=True, eq=False)
class AvatarObservation:
    """What one avatar perceives after a step, plus privileged data for training and task checks."""

    rgb: np.ndarray | None
    """(H, W, 3) uint8 first-person view with the grasp target's bounding box outlined (None when the role
    is not in `SimConfig.rendered_roles`)."""
    heard: str
    """Words the other avatar said this step ("" if none)."""
    pose: AvatarPose
    """Privileged: the avatar's pose."""
    held: int
    """Privileged: index of the held small object, or -1."""
    grasp_target: int
    """Privileged: index of the object `grab` would take now, or -1."""
    visible: tuple[int, ...]
    """Privileged: indices of small objects in view (centre or top unoccluded and in the frame)."""
    visible_furniture: tuple[int, ...]
    """Privileged: indices of furniture items in view."""


class Playroom:
    """A Playroom room with a setter and a solver avatar, stepped at `config.control_hz`."""

    def __init__(self, config: SimConfig | None = None) -> None:
        self.config = config or SimConfig()
        self.spec: RoomSpec | None = None
        self.model: mujoco.MjModel | None = None
        self.data: mujoco.MjData | None = None
        self._renderer: RoomRenderer | None = None
        self.step_count = 0
        self.transcript: list[tuple[int, str, str]] = []
        """Every utterance so far as (step, speaker role, text)."""

    # ----------------------------------------------------------------------------------------- lifecycle
    def reset(self, spec: RoomSpec | None = None, *, seed: int | None = None) -> dict[str, AvatarObservation]:
        """Builds the room of `spec` (or samples one from `seed`) and returns the first observations."""
        if spec is None:
            if seed is None:
                raise ValueError("reset: give a RoomSpec or a seed")
            spec = sample_room(seed)
        elif not isinstance(spec, RoomSpec):
            raise ValueError(f"reset: spec is a {type(spec).__name__}; need a RoomSpec")
        width, height = self.config.max_view
        xml = build_mjcf(spec, BuildOptions(self.config.timestep_s, width, height))
        model = mujoco.MjModel.from_xml_string(xml)
        if self._renderer is not None:
            self._renderer.close()
        self.spec, self.model, self.data = spec, model, mujoco.MjData(model)
        self._renderer = None  # made on the first render (~90 ms): rooms that are never drawn skip it
        self._index_model()
        for role in ROLES:
            a = spec.avatars[role]
            self.data.qpos[self._qadr[role]["yaw"]] = a.yaw_rad
            self.data.ctrl[self._act[role]["yaw"]] = a.yaw_rad
        mujoco.mj_forward(model, self.data)
        self.step_count = 0
        self.transcript = []
        self._held = {role: -1 for role in ROLES}
        self._hold = {role: (0.0, np.array([1.0, 0.0, 0.0, 0.0])) for role in ROLES}
        self._heard = {role: "" for role in ROLES}
        return self._observe()

    def close(self) -> None:
        """Frees rendering resources."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ------------------------------------------------------------------------------------------- stepping
    def step(self, actions: Mapping[str, AvatarAction | Mapping | None]) -> dict[str, AvatarObservation]:
        """Applies one action per role for one observation step and returns the new observations.

        A missing role does nothing. Invalid actions raise ValueError before anything changes.
        """
        if self.model is None:
            raise RuntimeError("step before reset: call reset(spec or seed) first")
        if not isinstance(actions, Mapping):
            raise ValueError(f"actions: {type(actions).__name__}; need a mapping role -> action")
        unknown = set(actions) - set(ROLES)
        if unknown:
            raise ValueError(f"actions: unknown roles {sorted(unknown)}; allowed: {list(ROLES)}")
        parsed = {role: AvatarAction.parse(actions.get(role), who=f"actions[{role!r}]") for role in ROLES}
        data, cfg = self.data, self.config
        dt = cfg.step_s
        for role, action in parsed.items():
            act = self._act[role]
            if action.grab:
                self._toggle_grab(role)
            yaw = data.ctrl[act["yaw"]] - math.radians(cfg.max_yaw_rate_deg_s) * action.look[0] * dt
            limit = math.radians(cfg.pitch_limit_deg)
            pitch = min(
                limit,
                max(
                    -limit,
                    data.ctrl[act["pitch"]] + math.radians(cfg.max_pitch_rate_deg_s) * action.look[1] * dt,
                ),
            )
            data.ctrl[act["yaw"]] = yaw
            data.ctrl[act["pitch"]] = pitch
            forward, left = MOVE_DIRECTIONS[action.move] * cfg.move_speed_m_s
            c, s = math.cos(yaw), math.sin(yaw)
            if self._held[role] >= 0 and forward > 0:
                forward = self._blocked_forward(role, c, s, forward)
            data.ctrl[act["vx"]] = c * forward - s * left
            data.ctrl[act["vy"]] = s * forward + c * left
            if self._held[role] >= 0:
                self._place_hand(role, yaw, pitch)
        mujoco.mj_step(self.model, data, nstep=cfg.substeps)
        self.step_count += 1
        for role, other in (("setter", "solver"), ("solver", "setter")):
            self._heard[role] = parsed[other].say
        for role in ROLES:
            if parsed[role].say:
                self.transcript.append((self.step_count, role, parsed[role].say))
        return self._observe()

    @property
    def time_s(self) -> float:
        """Returns the simulated time since reset."""
        return float(self.data.time) if self.data is not None else 0.0

    # ---------------------------------------------------------------------------------------------- state
    _DATA_FIELDS = ("qpos", "qvel", "act", "ctrl", "qacc_warmstart", "mocap_pos", "mocap_quat", "eq_active")

    def get_state(self) -> dict[str, np.ndarray]:
        """Returns a copy of the full simulation state: physics, holding, step count (for exact replay)."""
        d = self.data
        state = {name: getattr(d, name).copy() for name in self._DATA_FIELDS}
        state["time"] = np.array([d.time])
        state["step"] = np.array([self.step_count])
        state["held"] = np.array([self._held[r] for r in ROLES], dtype=np.int64)
        state["hold_distance_m"] = np.array([self._hold[r][0] for r in ROLES])
        state["hold_quat_wxyz"] = np.stack([self._hold[r][1] for r in ROLES])
        return state

    def set_state(self, state: Mapping[str, np.ndarray]) -> None:
        """Restores a state from `get_state` of this same room; continuing then matches the original run."""
        if self.model is None:
            raise RuntimeError("set_state before reset: build the room first")
        d = self.data
        for name in (*self._DATA_FIELDS, "time", "step", "held", "hold_distance_m", "hold_quat_wxyz"):
            if name not in state:
                raise ValueError(f"set_state: missing {name!r}; pass a dict from get_state()")
        for name in self._DATA_FIELDS:
            value = np.asarray(state[name])
            if value.shape != getattr(d, name).shape:
                raise ValueError(
                    f"set_state: {name} has shape {value.shape}, this room needs {getattr(d, name).shape}"
                )
            getattr(d, name)[:] = value
        d.time = float(state["time"][0])
        self.step_count = int(state["step"][0])
        for k, role in enumerate(ROLES):
            self._held[role] = int(state["held"][k])
            self._hold[role] = (
                float(state["hold_distance_m"][k]),
                np.array(state["hold_quat_wxyz"][k], dtype=float),
            )
        mujoco.mj_forward(self.model, d)

    def pose_kinematics(self, qpos: np.ndarray) -> None:
        """Moves the room to recorded generalised positions (an episode's `qpos` column) without
        simulating: bodies, sites and cameras follow, velocities and contacts do not (for labelling
        recorded steps from privileged geometry; `set_state` restores a state to continue from)."""
        if self.model is None:
            raise RuntimeError("pose_kinematics before reset: build the room first")
        qpos = np.asarray(qpos, dtype=np.float64)
        if qpos.shape != self.data.qpos.shape:
            raise ValueError(
                f"pose_kinematics: qpos has shape {qpos.shape}, this room needs {self.data.qpos.shape}"
            )
        self.data.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)  # mj_camlight reads it for tracking cameras
        mujoco.mj_camlight(self.model, self.data)  # cameras are not part of mj_kinematics

    def view_coordinates(self, role: str) -> tuple[np.ndarray, np.ndarray]:
        """Returns where each small object's centre and each furniture item's centre lie in `role`'s view.

        Two float64 arrays, objects (n, 3) and furniture (m, 3), of (x, y, depth_m): x and y are the point's
        position across the frame, -1 to 1 from left to right and bottom to top (inside the frame when
        both are in [-1, 1] and depth > 0), depth its distance ahead of the camera. No occlusion test (the
        observation's `visible` has one).
        """
        rel, n = self._in_camera_axes(role, "view_coordinates")
        depth = -rel[:, 2]  # the camera looks down its -z axis
        safe = np.where(depth > 1e-6, depth, 1e-6)
        xy = rel[:, :2] / (safe[:, None] * self._tan_half_fov_xy)
        out = np.concatenate([xy, depth[:, None]], axis=1)
        return out[:n], out[n:]

    def view_bearings(self, role: str) -> tuple[np.ndarray, np.ndarray]:
        """Returns the direction of each small object's centre and each furniture item's centre from
        `role`'s view axis, in or out of the frame: objects (n, 2) and furniture (m, 2) float64 arrays of
        (yaw, pitch) in radians, yaw + right of the axis (in (-pi, pi]: behind is +-pi), pitch + above it
        (in [-pi/2, pi/2], measured from the camera's horizontal plane)."""
        rel, n = self._in_camera_axes(role, "view_bearings")
        yaw = np.arctan2(rel[:, 0], -rel[:, 2])
        pitch = np.arctan2(rel[:, 1], np.hypot(rel[:, 0], rel[:, 2]))
        out = np.stack([yaw, pitch], axis=1)
        return out[:n], out[n:]

    def _in_camera_axes(self, role: str, who: str) -> tuple[np.ndarray, int]:
        """Returns the object then furniture sight points in `role`'s camera axes (x right, y up, -z
        ahead), (n + m, 3), and n."""
        if role not in ROLES:
            raise ValueError(f"{who} role: {role!r}; allowed: {', '.join(ROLES)}")
        if self.model is None:
            raise RuntimeError(f"{who} before reset: build the room first")
        n = len(self.spec.objects)
        cam = self._cam[role]
        points = self.data.site_xpos[np.concatenate([self._sight_sites[:n], self._sight_sites[2 * n :]])]
        return (points - self.data.cam_xpos[cam]) @ self.data.cam_xmat[cam].reshape(3, 3), n

    def held_objects(self) -> dict[str, int]:
        """Returns the held object index (or -1) per role."""
        return dict(self._held)

    def pose(self, role: str) -> AvatarPose:
        """Returns an avatar's pose."""
        q, qpos = self._qadr[role], self.data.qpos
        x0, y0 = self._base0[role]
        return AvatarPose(
            (float(qpos[q["x"]]) + x0, float(qpos[q["y"]]) + y0),
            float(qpos[q["yaw"]]),
            float(qpos[q["pitch"]]),
            tuple(self.data.cam_xpos[self._cam[role]].tolist()),
        )

    def scene(self, observations: Mapping[str, AvatarObservation] | None = None) -> SceneState:
        """Returns a plain-data snapshot of the room now (pass the step's observations to include what each
        avatar sees)."""
        if self.model is None:
            raise RuntimeError("scene before reset: call reset(spec or seed) first")
        data, spec = self.data, self.spec
        held_by = {i: role for role, i in self._held.items() if i >= 0}
        # Every object at once: corners (N, 8, 3) = origin + R @ corner, as lists (one conversion each).
        bodies = self._object_bodies
        origins = data.xpos[bodies]  # (N, 3)
        rotations = data.xmat[bodies].reshape(-1, 3, 3)  # (N, 3, 3)
        corners = origins[:, None, :] + self._object_corners @ rotations.transpose(0, 2, 1)
        los, his = corners.min(axis=1).tolist(), corners.max(axis=1).tolist()
        poses, centres = origins.tolist(), data.site_xpos[self._sight_sites[: len(bodies)]].tolist()
        objects = tuple(
            SceneObject(
                i,
                o.type,
                o.colour,
                o.size,
                tuple(poses[i]),
                tuple(centres[i]),
                tuple(los[i]),
                tuple(his[i]),
                held_by.get(i),
            )
            for i, o in enumerate(spec.objects)
        )
        avatars = {}
        for role in ROLES:
            pose = self.pose(role)
            seen = observations[role] if observations is not None else None
            avatars[role] = SceneAvatar(
                role,
                pose.pos_m,
                pose.yaw_rad,
                pose.pitch_rad,
                pose.camera_pos_m,
                self._held[role],
                seen.visible if seen else (),
                seen.visible_furniture if seen else (),
            )
        contacts = set()
        keys = self._geom_key
        pairs = data.contact.geom[: data.ncon].tolist()  # (ncon, 2) geom ids
        for g1, g2 in pairs:
            a, b = keys[g1], keys[g2]
            if a != b:
                contacts.add((a, b) if a < b else (b, a))
        return SceneState(
            step=self.step_count,
            time_s=self.time_s,
            room_size_m=spec.size_m,
            notch_m=spec.notch_m,
            objects=objects,
            furniture=self._scene_furniture,
            landmarks=self._landmarks,
            avatars=avatars,
            contacts=frozenset(contacts),
            transcript=tuple(self.transcript),
        )

    def object_position(self, i: int) -> np.ndarray:
        """Returns the world position of small object `i`'s origin (the centre of its base)."""
        return self.data.xpos[self._object_bodies[i]].copy()

    def render_view(self, view: str, size: tuple[int, int] | None = None) -> np.ndarray:
        """Returns an RGB image of "setter", "solver" (first person, no outline) or "overhead" at `size`."""
        width, height = size or self.config.viewer_size or self.config.view_size
        if view == "overhead":
            groups = (GROUP_SHELL, GROUP_MESH, *GROUP_AVATAR.values())
            return self._render_context().render(self.data, self._overhead_cam, width, height, groups)
        if view not in ROLES:
            raise ValueError(f"view: {view!r}; allowed: setter, solver, overhead")
        return self._render_context().render(
            self.data, self._cam[view], width, height, self._view_groups[view]
        )

    # ------------------------------------------------------------------------------------------ internals
    def _render_context(self) -> RoomRenderer:
        if self._renderer is None:
            self._renderer = RoomRenderer(self.model)
        return self._renderer

    def _index_model(self) -> None:
        m, spec = self.model, self.spec
        name = mujoco.mj_name2id
        self._qadr, self._act, self._cam, self._base_body, self._base0 = {}, {}, {}, {}, {}
        self._view_groups, self._hand = {}, {}
        for role in ROLES:
            self._qadr[role] = {
                k: int(m.jnt_qposadr[name(m, mujoco.mjtObj.mjOBJ_JOINT, f"{role}_{k}")])
                for k in ("x", "y", "yaw", "pitch")
            }
            self._act[role] = {
                k: name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f"{role}_{k}") for k in ("vx", "vy", "yaw", "pitch")
            }
            self._cam[role] = name(m, mujoco.mjtObj.mjOBJ_CAMERA, role)
            self._base_body[role] = name(m, mujoco.mjtObj.mjOBJ_BODY, role)
            self._base0[role] = spec.avatars[role].pos_m
            self._hand[role] = int(m.body_mocapid[name(m, mujoco.mjtObj.mjOBJ_BODY, f"{role}_hold")])
            other = "solver" if role == "setter" else "setter"
            self._view_groups[role] = (GROUP_SHELL, GROUP_MESH, GROUP_CEILING, GROUP_AVATAR[other])
        self._overhead_cam = name(m, mujoco.mjtObj.mjOBJ_CAMERA, "overhead")
        n = len(spec.objects)
        self._object_bodies = np.array(
            [name(m, mujoco.mjtObj.mjOBJ_BODY, object_body(i)) for i in range(n)], dtype=np.int32
        )
        self._furniture_bodies = np.array(
            [name(m, mujoco.mjtObj.mjOBJ_BODY, furniture_body(i)) for i in range(len(spec.furniture))],
            dtype=np.int32,
        )
        self._weld = {
            role: [name(m, mujoco.mjtObj.mjOBJ_EQUALITY, hold_weld(role, i)) for i in range(n)]
            for role in ROLES
        }
        # body id -> object index (-1 for everything else), for ray hits.
        self._body_to_object = np.full(m.nbody, -1, dtype=np.int32)
        self._body_to_object[self._object_bodies] = np.arange(n, dtype=np.int32)
        self._body_to_furniture = np.full(m.nbody, -1, dtype=np.int32)
        self._body_to_furniture[self._furniture_bodies] = np.arange(len(spec.furniture), dtype=np.int32)
        # geom id -> body id, where index -1 (a ray that hit nothing) lands on an extra body mapped to -1.
        self._geom_body = np.append(m.geom_bodyid, m.nbody).astype(np.int32)
        self._body_to_object = np.append(self._body_to_object, -1)
        self._body_to_furniture = np.append(self._body_to_furniture, -1)
        self._body_to_object_list = self._body_to_object.tolist()  # list indexing beats NumPy scalars
        self._index_scene()
        self._shell_hit = np.zeros(1, dtype=np.int32)
        self._body_to_furniture_list = self._body_to_furniture.tolist()
        # Local bounding boxes (8 corners) and centres of each object, at its size.
        corners, centres, heights = [], [], []
        for o in spec.objects:
            half = get_shape(o.type).half_extents * SIZE_SCALE[o.size]
            corners.append(
                [
                    [sx * half[0], sy * half[1], half[2] * (sz + 1) / 2]
                    for sx in (-1, 1)
                    for sy in (-1, 1)
                    for sz in (-1, 1)
                ]
            )
            centres.append([0.0, 0.0, half[2] / 2])
            heights.append(half[2])
        self._object_corners = np.array(corners, dtype=np.float64).reshape(n, 8, 3)
        self._object_centres = np.array(centres, dtype=np.float64).reshape(n, 3)
        self._object_heights = np.array(heights, dtype=np.float64)
        self._object_radius = np.array(
            [
                float(np.linalg.norm(get_shape(o.type).half_extents[:2])) * SIZE_SCALE[o.size]
                for o in spec.objects
            ]
        )
        cfg = self.config
        # Grasp rays: the reticle centre and 4 around it, in camera axes (x right, y up, -z ahead).
        cone = math.tan(math.radians(cfg.grasp_cone_deg))
        ring = [(0.0, 0.0), (cone, 0.0), (-cone, 0.0), (0.0, cone), (0.0, -cone)]
        self._grasp_rays_cam = np.array([[x, y, -1.0] for x, y in ring], dtype=np.float64)
        self._grasp_rays_cam /= np.linalg.norm(self._grasp_rays_cam, axis=1, keepdims=True)
        self._fovy = {role: float(m.cam_fovy[self._cam[role]]) for role in ROLES}
        # Both first-person cameras share one field of view (sim.mjcf.CAMERA_FOVY_DEG).
        tan_y = math.tan(math.radians(self._fovy["solver"]) / 2)
        self._tan_half_fov_xy = np.array([tan_y * cfg.view_size[0] / cfg.view_size[1], tan_y])
        self._cam_ids = np.array([self._cam[role] for role in ROLES])
        # Sight sites in a fixed order, and which item each belongs to: (is_object, index).
        site = mujoco.mjtObj.mjOBJ_SITE
        names = [f"{object_body(i)}_centre" for i in range(n)] + [f"{object_body(i)}_top" for i in range(n)]
        names += [f"{furniture_body(i)}_centre" for i in range(len(spec.furniture))]
        self._sight_sites = np.array([name(m, site, s) for s in names], dtype=np.int32)
        self._sight_owner = [(True, i) for i in range(n)] * 2 + [
            (False, i) for i in range(len(spec.furniture))
        ]
        rays = len(self._grasp_rays_cam) + len(names)
        self._ray_geomid = np.zeros((2, rays), dtype=np.int32)
        self._ray_dist = np.zeros((2, rays), dtype=np.float64)

    def _index_scene(self) -> None:
        """Precomputes what `scene()` reports that never moves: furniture, landmarks, geom -> entity key."""
        m, spec = self.model, self.spec
        self._scene_furniture, self._landmarks = furniture_of(spec), landmarks_of(spec)
        keys = []
        for g in range(m.ngeom):
            body = int(m.geom_bodyid[g])
            geom_name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
            if self._body_to_object[body] >= 0:
                keys.append(f"object:{self._body_to_object[body]}")
            elif self._body_to_furniture[body] >= 0:
                keys.append(f"furniture:{self._body_to_furniture[body]}")
            elif body in self._base_body.values():
                keys.append("setter" if body == self._base_body["setter"] else "solver")
            elif geom_name.startswith("floor"):
                keys.append("floor")
            elif geom_name.startswith("shelf_"):
                keys.append(f"shelf:{geom_name.split('_')[1]}")
            else:
                keys.append("wall")
        self._geom_key = keys

    def _camera_axes(self, role: str) -> tuple[np.ndarray, np.ndarray]:
        cam = self._cam[role]
        return self.data.cam_xpos[cam], self.data.cam_xmat[cam].reshape(3, 3)

    def _grasp_target(self, role: str) -> tuple[int, float]:
        """Returns (object index or -1, distance) of what `grab` would take now."""
        return self._perceive()[role][0]

    def _toggle_grab(self, role: str) -> None:
        held = self._held[role]
        if held >= 0:
            self.data.eq_active[self._weld[role][held]] = 0
            self._held[role] = -1
            return
        target, _ = self._grasp_target(role)
        if target < 0:
            return
        pos, _ = self._camera_axes(role)
        body = self._object_bodies[target]
        centre = self.data.xpos[body] + self.data.xmat[body].reshape(3, 3) @ self._object_centres[target]
        lo, hi = self.config.hold_distance_m
        distance = min(hi, max(lo, float(np.linalg.norm(centre - pos))))
        # Keep the object's orientation relative to the avatar's heading.
        yaw = float(self.data.qpos[self._qadr[role]["yaw"]])
        q_rel = np.empty(4)
        mujoco.mju_mulQuat(
            q_rel, np.array([math.cos(yaw / 2), 0, 0, -math.sin(yaw / 2)]), self.data.xquat[body]
        )
        self._hold[role] = (distance, q_rel)
        self._held[role] = target
        self._place_hand(
            role,
            float(self.data.ctrl[self._act[role]["yaw"]]),
            float(self.data.ctrl[self._act[role]["pitch"]]),
        )
        self.data.eq_active[self._weld[role][target]] = 1

    def _blocked_forward(self, role: str, c: float, s: float, forward: float) -> float:
        """Returns the forward speed allowed while holding: what is carried in front stops at walls.

        The held object hangs on a kinematic hand, so its contact with a wall cannot push the avatar back;
        instead the avatar may not walk closer to the shell than the object needs in front of it.
        """
        q = self._qadr[role]
        i = self._held[role]
        origin = np.array(
            [
                self.data.qpos[q["x"]] + self._base0[role][0],
                self.data.qpos[q["y"]] + self._base0[role][1],
                min(max(float(self.data.site_xpos[self._sight_sites[i]][2]), 0.05), 2.5),
            ]
        )
        wall = mujoco.mj_ray(
            self.model, self.data, origin, np.array([c, s, 0.0]), _SHELL_GROUP, 1, -1, self._shell_hit
        )
        need = AVATAR_RADIUS_M + 2 * self._object_radius[i] + 0.08
        return forward if wall < 0 or wall > need else 0.0

    def _place_hand(self, role: str, yaw: float, pitch: float) -> None:
        """Moves the role's mocap hand so the held object's centre sits on the commanded view axis."""
        distance, q_rel = self._hold[role]
        i = self._held[role]
        q = self._qadr[role]
        base = np.array(
            [
                self.data.qpos[q["x"]] + self._base0[role][0],
                self.data.qpos[q["y"]] + self._base0[role][1],
                0.0,
            ]
        )
        cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
        eye = base + np.array(
            [cy * cp * CAMERA_FORWARD_M, sy * cp * CAMERA_FORWARD_M, EYE_HEIGHT_M + sp * CAMERA_FORWARD_M]
        )
        view = np.array([cy * cp, sy * cp, sp])
        # Never through a wall: a soft weld pulling the object into the room's shell could push it out of
        # the room, so the hold point stops short of the first wall, floor or shelf on the view axis.
        wall = mujoco.mj_ray(self.model, self.data, eye, view, _SHELL_GROUP, 1, -1, self._shell_hit)
        if wall >= 0:
            distance = max(0.3, min(distance, wall - self._object_radius[i] - 0.03))
        centre = eye + distance * view
        # Never inside the holder's own body: keep the centre out of its cylinder.
        horizontal = math.hypot(centre[0] - base[0], centre[1] - base[1])
        min_h = AVATAR_RADIUS_M + self._object_radius[i] + 0.05
        if horizontal < min_h:
            centre[0] = base[0] + cy * min_h
            centre[1] = base[1] + sy * min_h
        centre[2] = max(centre[2], self._object_heights[i] / 2 + 0.005)
        quat = np.empty(4)
        mujoco.mju_mulQuat(quat, np.array([math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]), q_rel)
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, quat)
        hand = self._hand[role]
        self.data.mocap_pos[hand] = centre - rot.reshape(3, 3) @ self._object_centres[i]
        self.data.mocap_quat[hand] = quat

    def _perceive(self) -> dict[str, tuple[tuple[int, float], tuple[int, ...], tuple[int, ...]]]:
        """Returns per role ((grasp target, distance), visible objects, visible furniture).

        Sight lines go from each camera to every object's centre and top and every furniture centre in
        its frame (sites MuJoCo keeps up to date); an item is visible when a line reaches it first. The
        grasp rays (the reticle and a ring around it) start at the same camera, so one `mj_multiRay` per
        role answers both (a call costs ~15 us before its first ray). This runs every step and NumPy pays
        per call, so both roles share one vectorised pass with as few calls as possible.
        """
        data = self.data
        points = data.site_xpos[self._sight_sites]  # (P, 3): object centres, object tops, furniture centres
        pos = data.cam_xpos[self._cam_ids]  # (2, 3)
        mats = data.cam_xmat[self._cam_ids].reshape(2, 3, 3)  # columns: right, up, back
        offset = points[None] - pos[:, None]  # (2, P, 3)
        rel = np.matmul(offset, mats)  # (2, P, 3) in camera axes
        depth = -rel[..., 2:]
        in_frame = (np.abs(rel[..., :2]) < depth * self._tan_half_fov_xy).all(axis=2) & (depth[..., 0] > 1e-3)
        offset /= np.sqrt((offset * offset).sum(axis=2, keepdims=True))
        grasp_rays = np.matmul(mats, self._grasp_rays_cam.T).transpose(0, 2, 1)  # (2, G, 3)
        g = len(self._grasp_rays_cam)
        to_object, to_furniture = self._body_to_object_list, self._body_to_furniture_list
        owner_of, reach = self._sight_owner, self.config.reach_m
        out = {}
        for r, role in enumerate(ROLES):
            candidates = np.flatnonzero(in_frame[r])  # rays cost in the loop: cast only what is in frame
            rays = np.concatenate([grasp_rays[r], offset[r, candidates]])
            k = len(rays)
            geomid, dist = self._ray_geomid[r, :k], self._ray_dist[r, :k]
            mujoco.mj_multiRay(
                self.model,
                data,
                pos[r],
                rays.ravel(),
                _RAY_GROUPS,
                1,
                self._base_body[role],
                geomid,
                dist,
                None,
                k,
                30.0,
            )
            hit = self._geom_body[geomid].tolist()  # a ray that hit nothing (-1) lands on the sentinel body
            target = (-1, 0.0)
            if self._held[role] < 0:
                other = self._held[ROLES[1 - r]]
                # The centre ray first, then the ring.
                for body, d in zip(hit[:g], dist[:g].tolist(), strict=True):
                    obj = to_object[body]
                    if obj >= 0 and d <= reach and obj != other:
                        target = (obj, d)
                        break
            seen, seen_f = set(), []
            for c, body in zip(candidates.tolist(), hit[g:], strict=True):
                is_object, index = owner_of[c]
                if is_object:
                    if to_object[body] == index:
                        seen.add(index)
                elif to_furniture[body] == index:
                    seen_f.append(index)
            out[role] = (target, tuple(sorted(seen)), tuple(seen_f))
        return out

    def _outline(self, role: str, target: int, image: np.ndarray) -> None:
        body = self._object_bodies[target]
        corners = self.data.xpos[body] + self._object_corners[target] @ self.data.xmat[body].reshape(3, 3).T
        pos, mat = self._camera_axes(role)
        height, width = image.shape[:2]
        uv, in_front = project(corners, pos, mat, self._fovy[role], width, height)
        if not in_front.all():
            return
        x0, y0 = np.floor(uv.min(axis=0)).astype(int)
        x1, y1 = np.ceil(uv.max(axis=0)).astype(int)
        draw_box_outline(image, (x0, y0, x1, y1), BOX_RGB)

    def _observe(self) -> dict[str, AvatarObservation]:
        out = {}
        width, height = self.config.view_size
        perception = self._perceive()
        for role in ROLES:
            (target, _), visible, visible_furniture = perception[role]
            rgb = None
            if role in self.config.rendered_roles:
                rgb = self._render_context().render(
                    self.data, self._cam[role], width, height, self._view_groups[role]
                )
                if target >= 0:
                    self._outline(role, target, rgb)
            out[role] = AvatarObservation(
                rgb=rgb,
                heard=self._heard[role],
                pose=self.pose(role),
                held=self._held[role],
                grasp_target=target,
                visible=visible,
                visible_furniture=visible_furniture,
            )
        return out
