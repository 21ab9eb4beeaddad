"""Low-level control for scripted players: turning, pitching and walking with `AvatarAction`s only.

Everything here maps a wanted heading, view direction or waypoint to the move/look values a person would
press: look dx turns (positive turns right, i.e. lowers yaw), look dy pitches (positive looks up), and
moves are relative to the current heading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.actions import AvatarAction
from sim.config import SimConfig
from sim.mjcf import CAMERA_FORWARD_M, EYE_HEIGHT_M

FORWARD, BACK, LEFT, RIGHT = 1, 2, 3, 4
FORWARD_LEFT, FORWARD_RIGHT = 5, 6


def wrap(angle: float) -> float:
    """Returns an angle wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


@dataclass(frozen=True)
class Motor:
    """Turns wanted angles into look and move commands at one simulator's rates."""

    yaw_step_rad: float
    """Yaw change per step at look dx = 1."""
    pitch_step_rad: float
    """Pitch change per step at look dy = 1."""
    pitch_limit_rad: float
    """Largest reachable |pitch|."""
    step_m: float
    """Distance walked per step."""

    @classmethod
    def of(cls, config: SimConfig) -> Motor:
        """Returns the motor for a simulator configuration."""
        dt = config.step_s
        return cls(
            math.radians(config.max_yaw_rate_deg_s) * dt,
            math.radians(config.max_pitch_rate_deg_s) * dt,
            math.radians(config.pitch_limit_deg),
            config.move_speed_m_s * dt,
        )

    def turn(self, yaw: float, wanted: float, gain: float = 0.8) -> float:
        """Returns look dx that turns from `yaw` toward `wanted` without overshooting."""
        return float(np.clip(-gain * wrap(wanted - yaw) / self.yaw_step_rad, -1.0, 1.0))

    def pitch(self, pitch: float, wanted: float, gain: float = 0.8) -> float:
        """Returns look dy that pitches toward `wanted` (clamped to the reachable range)."""
        wanted = max(-self.pitch_limit_rad, min(self.pitch_limit_rad, wanted))
        return float(np.clip(gain * (wanted - pitch) / self.pitch_step_rad, -1.0, 1.0))

    def aim(self, pose, point) -> tuple[tuple[float, float], float]:
        """Returns ((dx, dy) toward a 3D point from the camera, angular error in radians)."""
        cx, cy, cz = pose.camera_pos_m
        # Yaw from the base: the camera sits in front of the pivot and swings with the heading.
        bx, by = pose.pos_m
        yaw = math.atan2(point[1] - by, point[0] - bx)
        horizontal = max(1e-6, math.hypot(point[0] - cx, point[1] - cy))
        pitch = math.atan2(point[2] - cz, horizontal)
        dyaw, dpitch = wrap(yaw - pose.yaw_rad), pitch - pose.pitch_rad
        look = (self.turn(pose.yaw_rad, yaw), self.pitch(pose.pitch_rad, pitch))
        return look, math.hypot(dyaw, dpitch)

    def walk(self, pose, waypoint, last: bool, pitch_to: float | None = 0.0) -> AvatarAction:
        """Returns the step toward a waypoint: turn to face it, walk forward when roughly facing it."""
        x, y = pose.pos_m
        dist = math.hypot(waypoint[0] - x, waypoint[1] - y)
        heading = math.atan2(waypoint[1] - y, waypoint[0] - x)
        err = wrap(heading - pose.yaw_rad)
        dy = 0.0 if pitch_to is None else self.pitch(pose.pitch_rad, pitch_to, gain=0.5)
        if last and dist < 0.5 and abs(err) > 0.6:
            return AvatarAction(move=strafe(err), look=(0.0, dy))  # close: sidestep instead of turning
        dx = self.turn(pose.yaw_rad, heading)
        if abs(err) > 0.7:
            return AvatarAction(look=(dx, dy))
        if last and dist < self.step_m:
            return AvatarAction(look=(dx, dy))
        move = FORWARD if abs(err) < 0.25 else (FORWARD_LEFT if err > 0 else FORWARD_RIGHT)
        return AvatarAction(move=move, look=(dx, dy))


def strafe(err: float) -> int:
    """Returns the move whose direction is nearest a bearing relative to the heading (radians, left +)."""
    sectors = (FORWARD, FORWARD_LEFT, LEFT, 7, BACK, 8, RIGHT, FORWARD_RIGHT)  # 7, 8: back_left, back_right
    return sectors[int(round(wrap(err) / (math.pi / 4))) % 8]


def hold_reach_m(hold_distance_m: float) -> float:
    """Returns how far a held object's centre sits from the head pivot along the view axis."""
    return CAMERA_FORWARD_M + hold_distance_m


def pitch_for_height(height_m: float, reach_m: float, limit_rad: float) -> float:
    """Returns the pitch that holds an object's centre at `height_m` (clamped to the pitch limit)."""
    s = max(-1.0, min(1.0, (height_m - EYE_HEIGHT_M) / reach_m))
    return max(-limit_rad, min(limit_rad, math.asin(s)))
