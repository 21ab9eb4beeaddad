"""`SimConfig`: the simulator's timing, control and rendering settings, with the paper's numbers."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SimConfig:
    """Settings of a Playroom simulation; presets are plain instances (see `FAST_PHYSICS`)."""

    control_hz: int = 30
    """Observation steps per second: the paper's data rate (appendix "GAIL Data Processing": "The original
    data was recorded at 30 frames per second")."""
    substeps: int = 8
    """Physics steps per observation step; the physics timestep is 1 / (control_hz * substeps) (4.17 ms)."""
    action_repeat: int = 1
    """Observation steps each `PlayroomEnv.step` action is held for. The paper's agent acts at 15 Hz
    (section "Action Representation"), each action repeated for two steps when trained with GAIL
    (appendices "Outputs", "GAIL Data Processing"; its BC-only agents did better at 30 Hz); demonstrations
    are recorded at 30 Hz."""
    view_size: tuple[int, int] = (96, 72)
    """(width, height) of each avatar's first-person RGB observation (paper: 96x72)."""
    viewer_size: tuple[int, int] | None = None
    """Optional larger (width, height) rendered on request for human viewers (e.g. (480, 360))."""
    move_speed_m_s: float = 2.0
    """Walking speed for the four straight moves; diagonals move at the same speed."""
    max_yaw_rate_deg_s: float = 180.0
    """Turning rate at look dx = +-1."""
    max_pitch_rate_deg_s: float = 120.0
    """Pitch rate at look dy = +-1."""
    pitch_limit_deg: float = 75.0
    """Pitch is clamped to [-limit, +limit]."""
    reach_m: float = 2.0
    """Furthest distance from the camera at which `grab` takes an object."""
    hold_distance_m: tuple[float, float] = (0.6, 1.2)
    """A grabbed object is held on the view axis at its grab-time distance, clamped to this range."""
    grasp_cone_deg: float = 2.5
    """Half-angle of the ring of grasp rays around the reticle (a reticle of a few pixels, as for people)."""
    rendered_roles: tuple[str, ...] = ("setter", "solver")
    """Roles whose first-person RGB is rendered every step; the others' observations carry `rgb=None`."""
    episode_limit_s: float = 120.0
    """Episode length after which `PlayroomEnv` truncates (paper: 2 minutes)."""

    def __post_init__(self) -> None:
        for name in ("control_hz", "substeps", "action_repeat"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ValueError(f"SimConfig.{name}: {value!r}; need a positive integer")
        for name in ("view_size", "viewer_size"):
            value = getattr(self, name)
            if value is None and name == "viewer_size":
                continue
            if len(value) != 2 or not all(isinstance(v, int) and 16 <= v <= 4096 for v in value):
                raise ValueError(f"SimConfig.{name}: {value!r}; need (width, height) integers in 16-4096")
        for name in (
            "move_speed_m_s",
            "max_yaw_rate_deg_s",
            "max_pitch_rate_deg_s",
            "reach_m",
            "episode_limit_s",
        ):
            if not getattr(self, name) > 0:
                raise ValueError(f"SimConfig.{name}: {getattr(self, name)!r}; need a positive number")
        if not set(self.rendered_roles) <= {"setter", "solver"}:
            raise ValueError(
                f"SimConfig.rendered_roles: {self.rendered_roles!r}; allowed roles: setter, solver"
            )
        if not 0 < self.pitch_limit_deg < 90:
            raise ValueError(f"SimConfig.pitch_limit_deg: {self.pitch_limit_deg!r}; allowed (0, 90)")
        lo, hi = self.hold_distance_m
        if not 0.3 <= lo <= hi <= self.reach_m:
            raise ValueError(
                f"SimConfig.hold_distance_m: {self.hold_distance_m}; need 0.3 <= lo <= hi <= reach_m"
            )

    @property
    def timestep_s(self) -> float:
        """Returns the physics timestep."""
        return 1.0 / (self.control_hz * self.substeps)

    @property
    def step_s(self) -> float:
        """Returns the duration of one observation step."""
        return 1.0 / self.control_hz

    @property
    def max_view(self) -> tuple[int, int]:
        """Returns the largest (width, height) any camera renders (sizes the offscreen buffer)."""
        sizes = [self.view_size] + ([self.viewer_size] if self.viewer_size else [])
        return max(s[0] for s in sizes), max(s[1] for s in sizes)
