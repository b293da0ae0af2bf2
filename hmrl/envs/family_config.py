"""Parameters of the benchmark suite's arena families (``scenario.<family>`` in the env
config); the generators are in :mod:`hmrl.envs.families`. Units: metres. Ranges are
``(low, high)`` of what the family's ``difficulty`` moves between: 0 gives the first value, 1
the second (so a range may run downwards, like a door that narrows as it gets harder)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["ClutterConfig", "CulDeSacConfig", "MazeConfig", "OfficeConfig", "RoomsConfig"]


def _check_range(name: str, value: tuple[float, float], positive: bool = True) -> None:
    lo, hi = value
    if not (lo <= hi and (lo > 0 or not positive)):
        raise ValueError(f"{name} must be (low, high) with {'0 < ' if positive else ''}"
                         f"low <= high, got {value}")



@dataclass(frozen=True)
class CulDeSacConfig:
    """A deep trap between start and goal, opening towards the start, the goal behind its
    closed end (the paper's local-optimum situation). ``kinds``: ``u``, ``v`` (two walls
    meeting at an apex) and ``double_u`` (a U inside a larger U, 1 m corridor between them).
    ``depth`` (m) grows and ``width`` (m, inner opening) shrinks with difficulty."""

    size: float = 10.0
    depth: tuple[float, float] = (2.0, 4.0)
    width: tuple[float, float] = (2.6, 1.8)
    kinds: tuple[str, ...] = ("u", "v", "double_u")
    goal_distance: tuple[float, float] = (6.0, 10.0)
    goal_behind: float = 1.0
    num_distractors: int = 3

    def __post_init__(self) -> None:
        _check_range("cul_de_sac.depth", self.depth)
        _check_range("cul_de_sac.goal_distance", self.goal_distance)
        if min(self.width) <= 1.0:
            raise ValueError(f"cul_de_sac.width must be > 1 m, got {self.width}")
        unknown = set(self.kinds) - {"u", "v", "double_u"}
        if not self.kinds or unknown:
            raise ValueError(f"cul_de_sac.kinds must be a non-empty subset of u, v, double_u; "
                             f"got {self.kinds}")


@dataclass(frozen=True)
class RoomsConfig:
    """2-4 rooms joined by doors (gaps in 0.15 m walls) that are at least ``door_offset`` m
    off the straight start-goal line; start and goal in the two rooms farthest apart.
    ``door_width`` (m) narrows with difficulty; a few boxes as furniture per room."""

    size: float = 10.0
    rooms: tuple[int, int] = (2, 4)
    door_width: tuple[float, float] = (1.2, 0.9)
    door_offset: float = 1.0
    furniture: tuple[int, int] = (0, 2)

    def __post_init__(self) -> None:
        if not 2 <= self.rooms[0] <= self.rooms[1] <= 4:
            raise ValueError(f"rooms.rooms must be (low, high) within 2..4, got {self.rooms}")
        if min(self.door_width) < 0.85:
            raise ValueError("rooms.door_width below 0.85 m leaves no collision-free passage "
                             f"for the robot (collision at 0.35 m), got {self.door_width}")


@dataclass(frozen=True)
class OfficeConfig:
    """A corridor along x with offices on both sides, one door each, desks and cabinets
    inside; start and goal in two different offices. Geometry is axis-aligned and snapped to
    ``resolution`` (m) so that :func:`write_map_server` exports it exactly."""

    length: float = 14.0
    depth: float = 10.0
    corridor_width: tuple[float, float] = (2.2, 1.6)
    office_width: tuple[float, float] = (4.0, 2.6)
    door_width: tuple[float, float] = (1.1, 0.9)
    furniture: tuple[int, int] = (1, 3)
    resolution: float = 0.05

    def __post_init__(self) -> None:
        if min(self.door_width) < 0.85:
            raise ValueError(f"office.door_width must be >= 0.85 m, got {self.door_width}")
        if self.depth - max(self.corridor_width) < 4.0:
            raise ValueError("office.depth leaves less than 2 m deep offices")


@dataclass(frozen=True)
class ClutterConfig:
    """``count`` (grows with difficulty) boxes and cylinders in a walled square, bounding
    circles at least ``gap`` m apart (so every gap between obstacles is >= ``gap``), start and
    goal at least ``min_distance`` m apart."""

    size: float = 12.0
    count: tuple[int, int] = (20, 35)
    gap: float = 0.8
    box_size: tuple[float, float] = (0.2, 0.6)
    cylinder_radius: tuple[float, float] = (0.1, 0.3)
    min_distance: float = 6.0


@dataclass(frozen=True)
class MazeConfig:
    """A perfect maze of ``cells`` x ``cells`` square cells over a ``size`` m square (more
    cells, narrower corridors with difficulty), a share ``loops`` of the remaining inner walls
    removed; the goal ``path_distance`` m from the start along the maze."""

    size: float = 10.0
    cells: tuple[int, int] = (4, 6)
    loops: float = 0.1
    path_distance: tuple[float, float] = (8.0, 15.0)

    def __post_init__(self) -> None:
        if self.size / max(self.cells) < 1.3:
            raise ValueError("maze: corridors narrower than 1.3 m (size / cells)")
