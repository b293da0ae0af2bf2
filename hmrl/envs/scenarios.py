"""Arenas and scenarios: the procedural arena of the paper, and fixed maps from files.

An :class:`Arena` is static geometry in the world frame (metres): oriented boxes and cylinders,
plus the rectangle ``bounds`` in which starts and goals may be placed. A :class:`Scenario` is an
arena with a start pose and a goal. A *scenario source* (:class:`ProceduralArena` or
:class:`FixedMapSource`) draws a fresh scenario for every episode from a numpy ``Generator``.

Map files (see ``docs/maps.md``):

* a YAML list of primitives (``obstacles:`` with ``box`` / ``cylinder`` entries);
* the ROS ``map_server`` format: a YAML with ``image``, ``resolution``, ``origin``, ``negate``,
  ``occupied_thresh``, ``free_thresh`` next to a .pgm/.png occupancy image.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np
import yaml

from hmrl.envs.family_config import (
    ClutterConfig,
    CulDeSacConfig,
    MazeConfig,
    OfficeConfig,
    RoomsConfig,
)
from hmrl.geometry import box_distance, cylinder_distance

#: the benchmark families (generators in hmrl.envs.families)
SUITE_FAMILIES = ("cul_de_sac", "rooms", "office", "clutter", "maze")

__all__ = [
    "Arena",
    "FixedMap",
    "FixedMapSource",
    "MapError",
    "ProceduralArena",
    "Scenario",
    "ScenarioConfig",
    "ScenarioError",
    "ScenarioSource",
    "load_map",
    "make_scenario_source",
]


class MapError(ValueError):
    """A map file is missing, malformed or unusable; the message names the file and the problem."""


class ScenarioError(RuntimeError):
    """No scenario satisfying the configured constraints could be sampled."""


@dataclass(frozen=True)
class Arena:
    """Static geometry in the world frame.

    ``boxes``: ``[K, 5]`` float64 array, rows ``(cx, cy, half_x, half_y, yaw)``;
    ``cylinders``: ``[C, 3]`` rows ``(cx, cy, radius)``; ``bounds``: ``(xmin, ymin, xmax, ymax)``
    of the region where starts and goals may be placed.
    """

    boxes: np.ndarray
    cylinders: np.ndarray
    bounds: tuple[float, float, float, float]
    name: str = "arena"

    def clearance(self, points) -> np.ndarray:
        """Distance (m) from ``[..., 2]`` points to the nearest obstacle surface (< 0 inside)."""
        points = np.asarray(points, dtype=np.float64)
        best = np.full(points.shape[:-1], math.inf)
        if len(self.boxes):
            best = np.minimum(best, box_distance(points, self.boxes).min(-1))
        if len(self.cylinders):
            best = np.minimum(best, cylinder_distance(points, self.cylinders).min(-1))
        return best


@dataclass(frozen=True)
class Scenario:
    """One episode's world: arena, start pose ``(x, y, yaw)`` and goal ``(x, y)``, world frame.

    ``index`` numbers scenarios of a fixed set (e.g. the evaluation scenarios); else None.
    """

    arena: Arena
    start: tuple[float, float, float]
    goal: tuple[float, float]
    index: int | None = None
    path_length: float | None = None  # shortest collision-free path (m), when planned
    family: str | None = None


class ScenarioSource(Protocol):
    """Anything that draws a scenario per episode. ``static`` sources keep the same arena."""

    static: bool

    def sample(self, rng: np.random.Generator) -> Scenario: ...


@dataclass(frozen=True)
class ScenarioConfig:
    """How scenarios are drawn. ``family``: ``procedural`` (the paper's arena, or the map in
    ``map_file``), one of the benchmark families ``cul_de_sac``, ``rooms``, ``office``,
    ``clutter``, ``maze`` (parameters in the sub-config of that name, ``difficulty`` in
    [0, 1]), ``maps`` (every map file in ``maps_dir``) or ``mixed`` (each episode from a family
    drawn with the weights in ``mix``, e.g. ``{procedural: 1, maze: 2}``).

    Benchmark families always check that the goal is reachable at ``plan_clearance`` m from
    obstacles (grid planner) and record the path length; ``check_solvable`` does it for the
    procedural arena and map files too. Lengths in metres. Clearances are distances from the
    robot centre to obstacle surfaces.
    """

    map_file: str | None = None
    arena_size: float = 10.0
    wall_thickness: float = 0.15
    num_u_traps: int = 2
    u_trap_width: float = 1.6
    u_trap_depth: float = 1.2
    num_l_walls: int = 2
    l_wall_length: float = 1.5
    obstacle_thickness: float = 0.15
    num_boxes: int = 4
    box_size: tuple[float, float] = (0.3, 1.0)
    num_cylinders: int = 3
    cylinder_radius: tuple[float, float] = (0.15, 0.4)
    obstacle_gap: float = 0.8
    start_clearance: float = 0.6
    goal_clearance: float = 0.6
    min_start_goal_distance: float = 3.0
    max_tries: int = 200
    family: str = "procedural"
    difficulty: float = 0.5
    check_solvable: bool = False
    plan_clearance: float = 0.4
    maps_dir: str | None = None
    mix: dict[str, float] = field(default_factory=dict)
    cul_de_sac: CulDeSacConfig = field(default_factory=CulDeSacConfig)
    rooms: RoomsConfig = field(default_factory=RoomsConfig)
    office: OfficeConfig = field(default_factory=OfficeConfig)
    clutter: ClutterConfig = field(default_factory=ClutterConfig)
    maze: MazeConfig = field(default_factory=MazeConfig)

    def __post_init__(self) -> None:
        families = ("procedural", *SUITE_FAMILIES, "maps", "mixed")
        if self.family not in families:
            raise ValueError(f"scenario.family must be one of {families}, got {self.family!r}")
        if not 0.0 <= self.difficulty <= 1.0:
            raise ValueError(f"scenario.difficulty must be in [0, 1], got {self.difficulty}")
        if self.family == "maps" and not self.maps_dir:
            raise ValueError("scenario.family=maps needs scenario.maps_dir")
        if self.family == "mixed":
            unknown = set(self.mix) - {"procedural", *SUITE_FAMILIES}
            if not self.mix or unknown:
                raise ValueError("scenario.mix must map families (procedural, "
                                 f"{', '.join(SUITE_FAMILIES)}) to weights, got {self.mix}")
        if not self.plan_clearance > 0:
            raise ValueError(f"scenario.plan_clearance must be > 0 m, got "
                             f"{self.plan_clearance}")
        positive = ("arena_size", "wall_thickness", "u_trap_width", "u_trap_depth",
                    "l_wall_length", "obstacle_thickness", "obstacle_gap", "max_tries")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"scenario.{name} must be > 0, got {getattr(self, name)}")
        for name in ("num_u_traps", "num_l_walls", "num_boxes", "num_cylinders"):
            if getattr(self, name) < 0:
                raise ValueError(f"scenario.{name} must be >= 0, got {getattr(self, name)}")
        for name in ("start_clearance", "goal_clearance", "min_start_goal_distance"):
            if getattr(self, name) < 0:
                raise ValueError(f"scenario.{name} must be >= 0 m, got {getattr(self, name)}")
        for name in ("box_size", "cylinder_radius"):
            lo, hi = getattr(self, name)
            if not 0 < lo <= hi:
                raise ValueError(f"scenario.{name} must be (low, high) with 0 < low <= high, "
                                 f"got {getattr(self, name)}")
        if self.u_trap_width <= 2 * self.obstacle_thickness:
            raise ValueError("scenario.u_trap_width must exceed twice obstacle_thickness")
        if self.min_start_goal_distance >= self.arena_size * math.sqrt(2):
            raise ValueError(
                f"scenario.min_start_goal_distance={self.min_start_goal_distance} m cannot fit "
                f"in a {self.arena_size} m arena"
            )


# --------------------------------------------------------------------------- primitives

def _box_row(cx: float, cy: float, sx: float, sy: float, yaw: float = 0.0) -> list[float]:
    return [cx, cy, sx / 2, sy / 2, yaw]


def _place(rows: list[list[float]], x: float, y: float, yaw: float) -> list[list[float]]:
    """Rotate local box rows by ``yaw`` about the shape origin and translate them to (x, y)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return [[x + c * r[0] - s * r[1], y + s * r[0] + c * r[1], r[2], r[3], r[4] + yaw]
            for r in rows]


def u_trap(width: float, depth: float, thickness: float) -> list[list[float]]:
    """A U-shaped trap centred on its bounding box, opening towards local +x."""
    return [
        _box_row(-depth / 2 + thickness / 2, 0.0, thickness, width),
        _box_row(0.0, width / 2 - thickness / 2, depth, thickness),
        _box_row(0.0, -width / 2 + thickness / 2, depth, thickness),
    ]


def l_wall(length: float, thickness: float) -> list[list[float]]:
    """An L-shaped wall centred on its bounding box, corner at local (-L/2, -L/2)."""
    half = length / 2
    return [
        _box_row(0.0, -half + thickness / 2, length, thickness),
        _box_row(-half + thickness / 2, 0.0, thickness, length),
    ]


def boundary_walls(xmin: float, ymin: float, xmax: float, ymax: float,
                   t: float) -> list[list[float]]:
    """Four walls whose inner faces are exactly the given rectangle."""
    w, h = xmax - xmin, ymax - ymin
    cx, cy = (xmin + xmax) / 2, (ymin + ymax) / 2
    return [
        _box_row(xmin - t / 2, cy, t, h + 2 * t),
        _box_row(xmax + t / 2, cy, t, h + 2 * t),
        _box_row(cx, ymin - t / 2, w, t),
        _box_row(cx, ymax + t / 2, w, t),
    ]


def _arena(boxes: list[list[float]], cylinders: list[list[float]], bounds, name: str) -> Arena:
    return Arena(
        boxes=np.asarray(boxes, dtype=np.float64).reshape(-1, 5),
        cylinders=np.asarray(cylinders, dtype=np.float64).reshape(-1, 3),
        bounds=tuple(float(b) for b in bounds),
        name=name,
    )


def sample_start_goal(
    arena: Arena,
    rng: np.random.Generator,
    start_clearance: float,
    goal_clearance: float,
    min_distance: float,
    max_tries: int = 200,
    batch: int = 64,
) -> tuple[tuple[float, float, float], tuple[float, float]]:
    """Draw a start pose and a goal in free space with the given clearances (m)."""
    xmin, ymin, xmax, ymax = arena.bounds
    for _ in range(max_tries):
        pts = rng.uniform((xmin, ymin), (xmax, ymax), size=(2 * batch, 2))
        clear = arena.clearance(pts)
        starts = pts[:batch][clear[:batch] >= start_clearance]
        goals = pts[batch:][clear[batch:] >= goal_clearance]
        if not len(starts) or not len(goals):
            continue
        dist = np.linalg.norm(starts[:, None] - goals[None], axis=-1)
        ok = np.argwhere(dist >= min_distance)
        if len(ok):
            i, j = ok[0]
            yaw = float(rng.uniform(-math.pi, math.pi))
            return (float(starts[i, 0]), float(starts[i, 1]), yaw), (float(goals[j, 0]),
                                                                     float(goals[j, 1]))
    raise ScenarioError(
        f"no start/goal pair in arena '{arena.name}' with start clearance {start_clearance} m, "
        f"goal clearance {goal_clearance} m and distance >= {min_distance} m after "
        f"{max_tries * batch} draws; lower the clearances or the distance, or free the map"
    )


# --------------------------------------------------------------------------- sources

@dataclass
class ProceduralArena:
    """The paper's training arena: a walled square with U-traps, L-walls, boxes and cylinders.

    Every obstacle is re-sampled per episode. Obstacles are kept apart by ``obstacle_gap``
    between their bounding circles (and from the walls), which keeps the free space connected
    for a robot narrower than the gap, so every sampled goal is reachable.
    """

    config: ScenarioConfig = field(default_factory=ScenarioConfig)
    static: bool = False

    def sample(self, rng: np.random.Generator) -> Scenario:
        cfg = self.config
        half = cfg.arena_size / 2
        shapes: list[tuple[list[list[float]], float]] = []  # (local rows, bounding radius)
        u = u_trap(cfg.u_trap_width, cfg.u_trap_depth, cfg.obstacle_thickness)
        shapes += [(u, math.hypot(cfg.u_trap_width, cfg.u_trap_depth) / 2)] * cfg.num_u_traps
        lw = l_wall(cfg.l_wall_length, cfg.obstacle_thickness)
        shapes += [(lw, cfg.l_wall_length / math.sqrt(2))] * cfg.num_l_walls
        for _ in range(cfg.num_boxes):
            sx, sy = rng.uniform(*cfg.box_size, size=2)
            shapes.append(([_box_row(0.0, 0.0, sx, sy)], math.hypot(sx, sy) / 2))
        cyl_radii = rng.uniform(*cfg.cylinder_radius, size=cfg.num_cylinders)
        shapes += [(None, float(r)) for r in cyl_radii]

        for _ in range(cfg.max_tries):
            centres = self._layout(shapes, rng)
            if centres is not None:
                break
        else:
            raise ScenarioError(
                f"could not place {len(shapes)} obstacles with gap {cfg.obstacle_gap} m in a "
                f"{cfg.arena_size} m arena after {cfg.max_tries} layouts; use fewer obstacles "
                "or a smaller gap"
            )
        boxes = boundary_walls(-half, -half, half, half, cfg.wall_thickness)
        cylinders: list[list[float]] = []
        for (rows, radius), (x, y) in zip(shapes, centres, strict=True):
            if rows is None:
                cylinders.append([x, y, radius])
            else:
                boxes += _place(rows, x, y, float(rng.uniform(-math.pi, math.pi)))
        arena = _arena(boxes, cylinders, (-half, -half, half, half), "procedural")
        start, goal = sample_start_goal(arena, rng, cfg.start_clearance, cfg.goal_clearance,
                                        cfg.min_start_goal_distance, cfg.max_tries)
        return Scenario(arena, start, goal)

    def _layout(self, shapes, rng: np.random.Generator) -> list[tuple[float, float]] | None:
        """Sequentially place bounding circles apart by the gap; None on a dead end."""
        cfg = self.config
        half = cfg.arena_size / 2
        placed = np.zeros((0, 3))  # x, y, radius
        for _, radius in shapes:
            margin = radius + cfg.obstacle_gap
            if margin >= half:
                raise ScenarioError(f"an obstacle of radius {radius:.2f} m with gap "
                                    f"{cfg.obstacle_gap} m does not fit in the arena")
            candidates = rng.uniform(-half + margin, half - margin, size=(64, 2))
            dist = np.hypot(candidates[:, None, 0] - placed[:, 0],
                            candidates[:, None, 1] - placed[:, 1])
            ok = np.flatnonzero((dist >= placed[:, 2] + radius + cfg.obstacle_gap).all(-1))
            if not len(ok):
                return None
            placed = np.vstack((placed, [*candidates[ok[0]], radius]))
        return [(float(x), float(y)) for x, y, _ in placed]


@dataclass(frozen=True)
class FixedMap:
    """A map loaded from a file: its arena and an optional fixed start pose and goal."""

    arena: Arena
    start: tuple[float, float, float] | None = None
    goal: tuple[float, float] | None = None
    source: str | None = None  # the file it was loaded from (for messages)


@dataclass
class FixedMapSource:
    """Scenarios on one fixed arena; start and goal are fixed if given, else sampled."""

    fixed_map: FixedMap
    config: ScenarioConfig = field(default_factory=ScenarioConfig)
    static: bool = True

    def __post_init__(self) -> None:
        fm, cfg = self.fixed_map, self.config
        for label, point, need in (("start", fm.start, cfg.start_clearance),
                                   ("goal", fm.goal, cfg.goal_clearance)):
            if point is not None:
                clear = float(fm.arena.clearance(point[:2]))
                if clear < need:
                    where = fm.source or f"map '{fm.arena.name}'"
                    what = ("lies inside an obstacle" if clear < 0 else
                            f"is {clear:.2f} m from an obstacle")
                    raise MapError(f"{where}: the {label} {tuple(point)} {what}, needs >= "
                                   f"{need} m of clearance")

    def sample(self, rng: np.random.Generator) -> Scenario:
        fm, cfg = self.fixed_map, self.config
        start, goal = fm.start, fm.goal
        if start is None or goal is None:
            s, g = sample_start_goal(fm.arena, rng, cfg.start_clearance, cfg.goal_clearance,
                                     cfg.min_start_goal_distance, cfg.max_tries)
            start = s if start is None else start
            goal = g if goal is None else goal
        return Scenario(fm.arena, tuple(start), tuple(goal))


def make_scenario_source(config: ScenarioConfig):
    """The source a config asks for (see :class:`ScenarioConfig`): the procedural arena or the
    map in ``config.map_file``, a benchmark family, a folder of maps, or a mix."""
    from hmrl.envs import families

    family = config.family
    if family == "procedural":
        source = ProceduralArena(config) if config.map_file is None else \
            FixedMapSource(load_map(config.map_file), config)
        if not config.check_solvable:
            return source
    elif family in SUITE_FAMILIES:
        source = families.family_source(family, getattr(config, family), config.difficulty)
    elif family == "maps":
        source = families.MapsFolderSource(config.maps_dir, config.start_clearance,
                                           config.goal_clearance,
                                           config.min_start_goal_distance)
    else:  # mixed: each member as its own config would draw it, checked and tagged
        members = {name: make_scenario_source(dataclasses.replace(config, family=name,
                                                                  check_solvable=True))
                   for name in config.mix}
        return families.MixedSource(members, dict(config.mix))
    return families.SolvableSource(source, family, config.plan_clearance)


# --------------------------------------------------------------------------- map files

def _require(doc: dict, key: str, path: Path, kind: str):
    if key not in doc:
        raise MapError(f"{path}: {kind} is missing the key '{key}'")
    return doc[key]


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _number(value, what: str, path: Path) -> float:
    """A finite number (a YAML int or float; not a string, not a bool)."""
    if not _is_number(value) or not math.isfinite(value):
        raise MapError(f"{path}: {what} must be a finite number, got {value!r}")
    return float(value)


def _vector(value, n: int, what: str, path: Path) -> list[float]:
    if not isinstance(value, (list, tuple)) or not all(_is_number(v) for v in value):
        raise MapError(f"{path}: {what} must be a list of {n} numbers, got {value!r}")
    out = [float(v) for v in value]
    if len(out) != n or not all(math.isfinite(v) for v in out):
        raise MapError(f"{path}: {what} must be a list of {n} finite numbers, got {value!r}")
    return out


def load_map(path: str | Path) -> FixedMap:
    """Load a primitives YAML or a ROS ``map_server`` YAML (the one with an ``image`` key)."""
    path = Path(path)
    if not path.is_file():
        raise MapError(f"map file not found: {path}")
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as err:
        raise MapError(f"{path}: not UTF-8 text ({err.reason} at byte {err.start})") from None
    except yaml.YAMLError as err:
        raise MapError(f"{path}: not valid YAML ({err})") from None
    if not isinstance(doc, dict):
        raise MapError(f"{path}: expected a YAML mapping at the top level")
    fm = _load_occupancy_map(doc, path) if "image" in doc else _load_primitive_map(doc, path)
    xmin, ymin, xmax, ymax = fm.arena.bounds
    for label, n in (("start", 3), ("goal", 2)):
        if doc.get(label) is not None:
            value = _vector(doc[label], n, label, path)
            if not (xmin <= value[0] <= xmax and ymin <= value[1] <= ymax):
                raise MapError(f"{path}: {label} ({value[0]}, {value[1]}) lies outside the "
                               f"map's bounds {tuple(fm.arena.bounds)}")
            fm = dataclasses.replace(fm, **{label: tuple(value)})
    return dataclasses.replace(fm, source=str(path))


_PRIMITIVE_KEYS = {"obstacles", "size", "bounds", "walls", "wall_thickness", "name", "start",
                   "goal"}
_OBSTACLE_KEYS = {"box": {"type", "center", "size", "yaw"},
                  "cylinder": {"type", "center", "radius"}}


def _known_keys(doc: dict, known: set[str], where: str, path: Path) -> None:
    unknown = sorted(str(k) for k in set(doc) - known)
    if unknown:
        raise MapError(f"{path}: unknown key(s) {unknown} in {where}; known: {sorted(known)}")


def _load_primitive_map(doc: dict, path: Path) -> FixedMap:
    _known_keys(doc, _PRIMITIVE_KEYS, "the map", path)
    obstacles = _require(doc, "obstacles", path, "a primitives map")
    if not isinstance(obstacles, list):
        raise MapError(f"{path}: 'obstacles' must be a list")
    boxes: list[list[float]] = []
    cylinders: list[list[float]] = []
    for i, ob in enumerate(obstacles):
        where = f"obstacles[{i}]"
        if not isinstance(ob, dict):
            raise MapError(f"{path}: {where} must be a mapping")
        kind = _require(ob, "type", path, where)
        if kind in _OBSTACLE_KEYS:
            _known_keys(ob, _OBSTACLE_KEYS[kind], where, path)
        cx, cy = _vector(_require(ob, "center", path, where), 2, f"{where}.center", path)
        if kind == "box":
            sx, sy = _vector(_require(ob, "size", path, where), 2, f"{where}.size", path)
            if sx <= 0 or sy <= 0:
                raise MapError(f"{path}: {where}.size must be positive, got {[sx, sy]}")
            boxes.append(_box_row(cx, cy, sx, sy, _number(ob.get("yaw", 0.0),
                                                          f"{where}.yaw", path)))
        elif kind == "cylinder":
            r = _number(_require(ob, "radius", path, where), f"{where}.radius", path)
            if r <= 0:
                raise MapError(f"{path}: {where}.radius must be positive, got {r}")
            cylinders.append([cx, cy, r])
        else:
            raise MapError(f"{path}: {where}.type must be 'box' or 'cylinder', got {kind!r}")
    size = doc.get("size")
    if size is not None and doc.get("bounds") is not None:
        raise MapError(f"{path}: give either 'size' or 'bounds', not both")
    if size is not None:
        sx, sy = _vector(size, 2, "size", path)
        bounds = (-sx / 2, -sy / 2, sx / 2, sy / 2)
    elif "bounds" in doc:
        bounds = tuple(_vector(doc["bounds"], 4, "bounds", path))
    else:
        raise MapError(f"{path}: a primitives map needs 'size: [w, h]' or "
                       "'bounds: [xmin, ymin, xmax, ymax]'")
    if bounds[2] <= bounds[0] or bounds[3] <= bounds[1]:
        raise MapError(f"{path}: empty bounds {bounds}")
    walls = doc.get("walls", True)
    if not isinstance(walls, bool):
        raise MapError(f"{path}: walls must be true or false, got {walls!r}")
    thickness = _number(doc.get("wall_thickness", 0.15), "wall_thickness", path)
    if thickness <= 0:
        raise MapError(f"{path}: wall_thickness must be > 0 m, got {thickness}")
    if walls:
        boxes += boundary_walls(*bounds, thickness)
    return FixedMap(_arena(boxes, cylinders, bounds, str(doc.get("name", path.stem))))


def occupancy_to_boxes(occupied: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Cover a boolean grid with axis-aligned rectangles ``(row0, col0, rows, cols)``.

    Runs of occupied cells along each row are merged with identical runs in the rows below.
    """
    rects: list[tuple[int, int, int, int]] = []
    open_runs: dict[tuple[int, int], int] = {}  # (col0, col1) -> first row
    for r in range(occupied.shape[0] + 1):
        runs: set[tuple[int, int]] = set()
        if r < occupied.shape[0]:
            row = np.concatenate(([False], occupied[r], [False])).astype(np.int8)
            edges = np.flatnonzero(np.diff(row))
            runs = {(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)}
        for run in list(open_runs):
            if run not in runs:
                r0 = open_runs.pop(run)
                rects.append((r0, run[0], r - r0, run[1] - run[0]))
        for run in runs:
            open_runs.setdefault(run, r)
    return rects


def _load_occupancy_map(doc: dict, path: Path) -> FixedMap:
    from PIL import Image

    image_path = path.parent / str(doc["image"])
    if not image_path.is_file():
        raise MapError(f"{path}: image not found: {image_path}")
    resolution = _number(_require(doc, "resolution", path, "a map_server map"), "resolution",
                         path)
    if not resolution > 0:
        raise MapError(f"{path}: resolution must be > 0 m/cell, got {resolution}")
    ox, oy, oyaw = _vector(_require(doc, "origin", path, "a map_server map"), 3, "origin", path)
    occ_t = _number(doc.get("occupied_thresh", 0.65), "occupied_thresh", path)
    free_t = _number(doc.get("free_thresh", 0.196), "free_thresh", path)
    if not 0 <= free_t <= occ_t <= 1:
        raise MapError(f"{path}: need 0 <= free_thresh <= occupied_thresh <= 1, "
                       f"got {free_t}, {occ_t}")
    try:
        pixels = np.asarray(Image.open(image_path).convert("L"), dtype=np.float64) / 255.0
    except (OSError, ValueError) as err:  # PIL: OSError, or ValueError for a broken header
        raise MapError(f"{path}: cannot read image {image_path} ({err})") from None
    negate = doc.get("negate", 0)
    if negate not in (0, 1) or isinstance(negate, float):
        raise MapError(f"{path}: negate must be 0 or 1, got {negate!r}")
    p_occ = pixels if negate else 1.0 - pixels
    # Unknown cells (between the thresholds) are obstacles: the robot must not plan through them.
    blocked = p_occ > free_t
    if not (~blocked).any():
        raise MapError(f"{path}: the map has no free cell")
    height, width = blocked.shape
    from hmrl.envs.world import MAX_MESH_VERTICES  # (world imports this module)

    rects = occupancy_to_boxes(blocked)
    limit = MAX_MESH_VERTICES // 8 - 4  # 8 vertices per box in one mesh; 4 border walls
    if len(rects) > limit:
        raise MapError(f"{path}: the occupied cells make {len(rects):,} rectangles, more than "
                       f"the {limit:,} one arena can hold: use a coarser resolution or clean "
                       "isolated cells (speckle) from the image")
    local = [  # map frame: x along image columns, y up; image row 0 is the top (largest y)
        _box_row((c0 + nc / 2) * resolution, (height - r0 - nr / 2) * resolution,
                 nc * resolution, nr * resolution)
        for r0, c0, nr, nc in rects
    ]
    # Beyond the image is unknown: close the map with walls along its border.
    local += boundary_walls(0.0, 0.0, width * resolution, height * resolution, resolution)
    boxes = _place(local, ox, oy, oyaw)
    c, s = math.cos(oyaw), math.sin(oyaw)
    corners = np.array([[0, 0], [width, 0], [0, height], [width, height]]) * resolution
    xs = ox + c * corners[:, 0] - s * corners[:, 1]
    ys = oy + s * corners[:, 0] + c * corners[:, 1]
    bounds = (xs.min(), ys.min(), xs.max(), ys.max())
    return FixedMap(_arena(boxes, [], bounds, str(doc.get("name", path.stem))))
