"""`SceneState`: a plain-data snapshot of a room that tasks judge and scripted players plan from.

Task checks are pure functions of a `SceneState` and the chat transcript, so they can be unit-tested on
hand-built states without physics; `Playroom.scene()` makes one from the live simulation. Everything
here is privileged knowledge (true positions, what touches what): agents never see it.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class SceneObject:
    """A small object's identity and current pose."""

    index: int
    """Index in `RoomSpec.objects`."""
    type: str
    """Catalogue type ("rubber duck")."""
    colour: str
    """Catalogue colour ("red")."""
    size: str
    """"small", "medium" or "large"."""
    pos_m: tuple[float, float, float]
    """Position of the shape origin (centre of its base when upright)."""
    centre_m: tuple[float, float, float]
    """Centre of its bounding box."""
    aabb_min_m: tuple[float, float, float]
    """World axis-aligned bounding box, low corner."""
    aabb_max_m: tuple[float, float, float]
    """World axis-aligned bounding box, high corner."""
    held_by: str | None = None
    """Role holding it, if any."""

    @property
    def key(self) -> str:
        """Returns the entity key used in `SceneState.contacts` ("object:3")."""
        return f"object:{self.index}"


@dataclass(frozen=True)
class SceneFurniture:
    """A furniture item (static) and where objects can rest on it."""

    index: int
    """Index in `RoomSpec.furniture`."""
    type: str
    """Catalogue type ("dining table")."""
    colour: str
    """Catalogue colour."""
    size: str
    """"small", "medium" or "large"."""
    pos_m: tuple[float, float]
    """Centre of its footprint."""
    yaw_rad: float
    """Heading of its front."""
    aabb_min_m: tuple[float, float, float]
    """World bounding box, low corner."""
    aabb_max_m: tuple[float, float, float]
    """World bounding box, high corner."""
    surfaces: tuple[tuple[tuple[float, float, float, float], float], ...] = ()
    """Resting areas as ((x0, y0, x1, y1), height_m) in world coordinates."""
    container: bool = False
    """True for storage box and chest."""

    @property
    def key(self) -> str:
        """Returns the entity key used in `SceneState.contacts` ("furniture:1")."""
        return f"furniture:{self.index}"


@dataclass(frozen=True)
class Landmark:
    """A door, window or wall shelf: something one can go to but not move."""

    kind: str
    """"door", "window" or "shelf"."""
    index: int
    """Index among features of this kind, in spec order."""
    pos_m: tuple[float, float, float]
    """Centre of the feature (on the wall surface; a shelf's board centre)."""
    wall: int
    """The wall it is on."""

    @property
    def key(self) -> str:
        """Returns the entity key ("shelf:0")."""
        return f"{self.kind}:{self.index}"


@dataclass(frozen=True)
class SceneAvatar:
    """An avatar's pose and what it holds."""

    role: str
    """"setter" or "solver"."""
    pos_m: tuple[float, float]
    """Base position on the floor."""
    yaw_rad: float
    """Heading; 0 looks along +x."""
    pitch_rad: float
    """View pitch; positive looks up."""
    camera_pos_m: tuple[float, float, float]
    """First-person camera position."""
    held: int = -1
    """Index of the held object, or -1."""
    visible: tuple[int, ...] = ()
    """Objects in its view this step."""
    visible_furniture: tuple[int, ...] = ()
    """Furniture in its view this step."""


@dataclass(frozen=True)
class SceneState:
    """Everything tasks and scripted players may know about a room at one step."""

    step: int
    """Observation steps since reset."""
    time_s: float
    """Simulated seconds since reset."""
    room_size_m: tuple[float, float]
    """(W, D) of the L-shaped room (see `RoomSpec`)."""
    notch_m: tuple[float, float]
    """The notch cut from the rectangle."""
    objects: tuple[SceneObject, ...]
    """Small objects, in spec order."""
    furniture: tuple[SceneFurniture, ...]
    """Furniture, in spec order."""
    landmarks: tuple[Landmark, ...]
    """Doors, windows and shelves."""
    avatars: dict[str, SceneAvatar]
    """Per role."""
    contacts: frozenset[tuple[str, str]] = field(default_factory=frozenset)
    """Pairs of entity keys in contact now, each pair sorted ("furniture:0", "object:2"); "floor", "wall",
    "setter", "solver" stand for the room shell and the avatars."""
    transcript: tuple[tuple[int, str, str], ...] = ()
    """Every utterance so far as (step, role, text)."""

    def touching(self, a: str, b: str) -> bool:
        """Returns whether two entities (by key) are in contact."""
        return tuple(sorted((a, b))) in self.contacts

    def utterances(self, role: str) -> tuple[str, ...]:
        """Returns everything `role` has said, in order."""
        return tuple(text for _, who, text in self.transcript if who == role)
