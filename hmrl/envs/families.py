"""Arena families of the benchmark suite: procedural scenario sources whose layouts separate
the methods (deep cul-de-sacs, rooms joined by doors, an office floor plan, dense clutter,
mazes), plus a folder of the user's maps and a weighted mix of families.

Every source draws a fresh layout, start and goal per episode from the ``Generator`` it is
given (so evaluation scenario ``j`` is the same for everyone), checks that the goal is
reachable with a grid planner (cells at least ``plan_clearance`` m from every obstacle: the
collision distance 0.35 m plus a margin), re-draws otherwise, and records the shortest
collision-free path length in :attr:`Scenario.path_length` (for SPL). World frame, metres,
radians. ``difficulty`` in [0, 1] moves every "how hard" parameter within its documented range
(0: its low end, 1: its high end; each draw spreads +-0.25 around it). Why each range was chosen
is in ``docs/benchmark.md``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hmrl.envs.family_config import (
    ClutterConfig,
    CulDeSacConfig,
    MazeConfig,
    OfficeConfig,
    RoomsConfig,
)
from hmrl.envs.scenarios import (
    SUITE_FAMILIES,
    Arena,
    Scenario,
    ScenarioError,
    _arena,
    _box_row,
    _place,
    boundary_walls,
    load_map,
    sample_start_goal,
)
from hmrl.planning import clearance_grid, cost_to_go, shortest_path_length, world_to_cell

__all__ = [
    "SUITE_FAMILIES",
    "ClutterConfig",
    "CulDeSacConfig",
    "MapsFolderSource",
    "MazeConfig",
    "MixedSource",
    "OfficeConfig",
    "RoomsConfig",
    "SolvableSource",
    "family_source",
    "write_map_server",
]


def _pick(rng: np.random.Generator, low: float, high: float, difficulty: float) -> float:
    """A value in [low, high] near ``low + difficulty (high - low)`` (+-0.25 of the range)."""
    t = float(np.clip(difficulty + rng.uniform(-0.25, 0.25), 0.0, 1.0))
    return low + t * (high - low)


# --------------------------------------------------------------------------- solvability

@dataclass
class SolvableSource:
    """Wraps a source: re-draws until the goal is reachable at ``clearance`` m from every
    obstacle (grid planner, ``resolution`` m cells) and records the path length and family."""

    source: object
    family: str
    clearance: float = 0.4
    resolution: float = 0.1
    max_tries: int = 50

    @property
    def static(self) -> bool:
        return getattr(self.source, "static", False)

    def sample(self, rng: np.random.Generator) -> Scenario:
        for _ in range(self.max_tries):
            scenario = self.source.sample(rng)
            length = shortest_path_length(scenario.arena, scenario.start, scenario.goal,
                                          self.clearance, self.resolution)
            if math.isfinite(length):
                return dataclasses.replace(scenario, path_length=length, family=self.family)
        raise ScenarioError(f"{self.family}: no solvable scenario (goal reachable at "
                            f"{self.clearance} m clearance) in {self.max_tries} draws")


@dataclass
class _FamilySource:
    """A family's generator: its config and the difficulty (0..1) it draws at; ``sample(rng)``
    returns an unchecked :class:`Scenario` (:class:`SolvableSource` checks it)."""

    config: object
    difficulty: float = 0.5
    static: bool = False


def _start_goal_ok(arena: Arena, start, goal, clearance: float) -> bool:
    return bool((arena.clearance(np.array([start[:2], goal[:2]])) >= clearance).all())


# --------------------------------------------------------------------------- cul-de-sac

def _trap_rows(kind: str, depth: float, width: float, t: float) -> tuple[list, float, float]:
    """Box rows of a trap in its local frame (opening towards -x, closed end at x = 0), its
    extent in front (towards the start) and behind (towards the goal), m."""
    if kind == "u":
        rows = [_box_row(t / 2, 0.0, t, width + 2 * t),
                _box_row(-depth / 2, width / 2 + t / 2, depth, t),
                _box_row(-depth / 2, -width / 2 - t / 2, depth, t)]
        return rows, depth, t
    if kind == "v":
        half = width / 2
        length = math.hypot(depth, half)
        yaw = math.atan2(half, depth)
        rows = [[-depth / 2, side * half / 2, length / 2, t / 2, -side * yaw]
                for side in (1.0, -1.0)]
        rows.append(_box_row(t / 2, 0.0, t, t * 2))  # closes the apex
        return rows, depth, t
    inner, _, _ = _trap_rows("u", depth, width, t)  # double_u: a U in a larger U
    outer, _, _ = _trap_rows("u", depth + 2.0, width + 2 * t + 2.0, t)
    outer = [[r[0] + 1.0 + t, *r[1:]] for r in outer]  # back wall 1 m behind the inner one
    return inner + outer, depth + 1.0, 1.0 + 2 * t


@dataclass
class CulDeSacSource(_FamilySource):
    config: CulDeSacConfig

    def sample(self, rng: np.random.Generator) -> Scenario:
        cfg, half = self.config, self.config.size / 2
        t = 0.15
        for _ in range(200):
            kind = str(rng.choice(cfg.kinds))
            depth = _pick(rng, *cfg.depth, self.difficulty)
            width = _pick(rng, *cfg.width, self.difficulty)
            rows, front, behind = _trap_rows(kind, depth, width, t)
            d = rng.uniform(*cfg.goal_distance)
            back = rng.uniform(front + 1.2, d - cfg.goal_behind - behind) \
                if d - cfg.goal_behind - behind > front + 1.2 else None
            if back is None:
                continue
            yaw = rng.uniform(-math.pi, math.pi)
            u = np.array([math.cos(yaw), math.sin(yaw)])
            mid = rng.uniform(-half + 0.7, half - 0.7, size=2)
            start, goal = mid - u * d / 2, mid + u * d / 2
            if np.abs(np.concatenate((start, goal))).max() > half - 0.7:
                continue
            apex = start + u * back
            boxes = boundary_walls(-half, -half, half, half, t) + _place(rows, *apex, yaw)
            cylinders = []
            for _ in range(cfg.num_distractors):
                xy = rng.uniform(-half + 1.0, half - 1.0, size=2)
                cylinders.append([*xy, rng.uniform(0.15, 0.3)])
            arena = _arena(boxes, cylinders, (-half, -half, half, half), f"cul_de_sac_{kind}")
            # distractors that sit on the trap, the start or the goal are dropped
            keep = [c for c in cylinders if Arena(arena.boxes, np.zeros((0, 3)), arena.bounds)
                    .clearance(np.array(c[:2])) > c[2] + 0.8
                    and min(np.hypot(*(np.array(c[:2]) - p)) for p in (start, goal)) > 1.5]
            arena = _arena(boxes, keep, arena.bounds, arena.name)
            s = (float(start[0]), float(start[1]), float(yaw + rng.uniform(-0.5, 0.5)))
            g = (float(goal[0]), float(goal[1]))
            if _start_goal_ok(arena, s, g, 0.6):
                return Scenario(arena, s, g)
        raise ScenarioError("cul_de_sac: could not lay out a trap between start and goal; "
                            "lower depth or goal_distance range, or enlarge size")


# --------------------------------------------------------------------------- rooms

def _wall_with_door(axis: str, at: float, lo: float, hi: float, door: float, width: float,
                    t: float) -> list:
    """A wall along ``axis`` ('x': horizontal at y=at, from x=lo to hi) with a door of
    ``width`` centred at ``door``."""
    rows = []
    for a, b in ((lo, door - width / 2), (door + width / 2, hi)):
        if b - a > 1e-6:
            c = (a + b) / 2
            rows.append(_box_row(c, at, b - a, t) if axis == "x" else _box_row(at, c, t, b - a))
    return rows


@dataclass
class RoomsSource(_FamilySource):
    config: RoomsConfig

    def sample(self, rng: np.random.Generator) -> Scenario:
        cfg, half, t = self.config, self.config.size / 2, 0.15
        for _ in range(200):
            n = int(rng.integers(cfg.rooms[0], cfg.rooms[1] + 1))
            door_w = _pick(rng, *cfg.door_width, self.difficulty)
            flip = bool(rng.integers(2))  # walls across x or across y
            if n == 4:
                cx, cy = rng.uniform(-1.0, 1.0, size=2)
                rooms = [(-half, -half, cx, cy), (cx, -half, half, cy), (cx, cy, half, half),
                         (-half, cy, cx, half)]  # counter-clockwise: 0 and 2 are diagonal
                segments = [("y", cx, -half, cy), ("x", cy, cx, half), ("y", cx, cy, half),
                            ("x", cy, -half, cx)]
                closed = [segments.pop(int(rng.integers(4)))]  # 3 doors: a chain of rooms
                first, last = 0, 2
            else:
                cuts = sorted(rng.uniform(-half + 2.5, half - 2.5, size=n - 1)) if n == 2 else \
                    [-half + cfg.size / 3 + rng.uniform(-0.5, 0.5),
                     -half + 2 * cfg.size / 3 + rng.uniform(-0.5, 0.5)]
                edges = [-half, *cuts, half]
                rooms = [(edges[k], -half, edges[k + 1], half) for k in range(n)]
                segments = [("y", c, -half, half) for c in cuts]
                closed = []
                first, last = 0, n - 1
            if flip:  # mirror x <-> y
                rooms = [(y0, x0, y1, x1) for x0, y0, x1, y1 in rooms]
                segments = [("x" if a == "y" else "y", at, lo, hi) for a, at, lo, hi in segments]
                closed = [("x" if a == "y" else "y", at, lo, hi) for a, at, lo, hi in closed]
            start = self._inside(rooms[first], rng)
            goal = self._inside(rooms[last], rng)
            boxes = boundary_walls(-half, -half, half, half, t)
            ok = True
            for axis, at, lo, hi in segments:
                door = self._door(axis, at, lo, hi, door_w, start, goal, rng)
                if door is None:
                    ok = False
                    break
                boxes += _wall_with_door(axis, at, lo, hi, door, door_w, t)
            if not ok:
                continue
            for axis, at, lo, hi in closed:  # a full wall: a door width beyond its end
                boxes += _wall_with_door(axis, at, lo, hi, hi + door_w / 2, door_w, t)
            for room in rooms:
                for _ in range(int(rng.integers(cfg.furniture[0], cfg.furniture[1] + 1))):
                    x, y = self._inside(room, rng, margin=0.9)
                    sx, sy = rng.uniform(0.4, 1.0, size=2)
                    boxes.append(_box_row(x, y, sx, sy))
            arena = _arena(boxes, [], (-half, -half, half, half), f"rooms_{n}")
            s = (*start, float(rng.uniform(-math.pi, math.pi)))
            if _start_goal_ok(arena, s, goal, 0.6):
                return Scenario(arena, s, goal)
        raise ScenarioError("rooms: could not place doors off the start-goal line")

    @staticmethod
    def _inside(room, rng, margin: float = 0.7) -> tuple[float, float]:
        x0, y0, x1, y1 = room
        return (float(rng.uniform(x0 + margin, max(x0 + margin, x1 - margin))),
                float(rng.uniform(y0 + margin, max(y0 + margin, y1 - margin))))

    def _door(self, axis, at, lo, hi, width, start, goal, rng) -> float | None:
        """A door centre on the segment, ``door_offset`` m or more from where the straight
        start-goal line crosses the wall's line (if it does)."""
        a, b = (0, 1) if axis == "x" else (1, 0)  # a: along the wall, b: across
        cross = None
        if (start[b] - at) * (goal[b] - at) < 0:
            f = (at - start[b]) / (goal[b] - start[b])
            cross = start[a] + f * (goal[a] - start[a])
        for _ in range(20):
            door = rng.uniform(lo + width / 2 + 0.3, hi - width / 2 - 0.3)
            if cross is None or abs(door - cross) >= self.config.door_offset + width / 2:
                return float(door)
        return None


# --------------------------------------------------------------------------- office

@dataclass
class OfficeSource(_FamilySource):
    config: OfficeConfig

    def sample(self, rng: np.random.Generator) -> Scenario:
        cfg, t, res = self.config, 0.15, self.config.resolution
        snap = lambda v: round(v / res) * res  # noqa: E731 (exact pgm export)
        length, depth = cfg.length, cfg.depth
        for _ in range(100):
            cw = snap(_pick(rng, *cfg.corridor_width, self.difficulty))
            y0 = snap((depth - cw) / 2)  # corridor: y in [y0, y0 + cw]
            boxes = boundary_walls(0.0, 0.0, length, depth, t)
            offices = []
            for side, (ya, yb) in (("bottom", (0.0, y0)), ("top", (y0 + cw, depth))):
                wall_y = y0 - t / 2 if side == "bottom" else y0 + cw + t / 2
                x = 0.0
                walls_x = []
                while length - x > 1e-6:
                    w = snap(_pick(rng, *cfg.office_width, self.difficulty))
                    if length - x - w < min(cfg.office_width):
                        w = length - x
                    offices.append((x, ya, x + w, yb))
                    walls_x.append((x, x + w))
                    x += w
                for k, (xa, xb) in enumerate(walls_x):
                    door_w = 2 * snap(_pick(rng, *cfg.door_width, self.difficulty) / 2)
                    door = snap(rng.uniform(xa + door_w / 2 + 0.4, xb - door_w / 2 - 0.4))
                    boxes += _wall_with_door("x", wall_y, xa, xb, door, door_w, t)
                    if k:  # partition between this office and the previous one
                        boxes.append(_box_row(xa + t / 2, (ya + yb) / 2, t, yb - ya))
            for (xa, ya, xb, yb) in offices:
                for _ in range(int(rng.integers(cfg.furniture[0], cfg.furniture[1] + 1))):
                    sx, sy = [(1.2, 0.6), (0.6, 1.2), (0.8, 0.4), (0.4, 0.8)][int(rng.integers(4))]
                    x = snap(rng.uniform(xa + 0.4 + sx / 2, max(xa + 0.4 + sx / 2,
                                                               xb - 0.4 - sx / 2)))
                    y = snap(rng.uniform(ya + 0.4 + sy / 2, max(ya + 0.4 + sy / 2,
                                                               yb - 0.4 - sy / 2)))
                    boxes.append(_box_row(x, y, sx, sy))
            arena = _arena(boxes, [], (0.0, 0.0, length, depth), "office")
            a, b = rng.choice(len(offices), size=2, replace=False)
            start = RoomsSource._inside(offices[a], rng, margin=0.6)
            goal = RoomsSource._inside(offices[b], rng, margin=0.6)
            s = (*start, float(rng.uniform(-math.pi, math.pi)))
            if math.dist(start, goal) >= 4.0 and _start_goal_ok(arena, s, goal, 0.6):
                return Scenario(arena, s, goal)
        raise ScenarioError("office: could not place start and goal in two offices")


def write_map_server(arena: Arena, yaml_path: str | Path, resolution: float = 0.05,
                     margin: float = 0.15) -> Path:
    """Write ``arena`` as a ROS ``map_server`` map: ``<name>.pgm`` (occupied cells black,
    free white) and ``yaml_path``; :func:`~hmrl.envs.load_map` reads it back. The image covers
    the bounds plus ``margin`` (m, the boundary walls). Exact for axis-aligned boxes on the
    ``resolution`` grid (the office); other shapes are rasterised at cell centres."""
    from PIL import Image

    yaml_path = Path(yaml_path)
    xmin, ymin, xmax, ymax = arena.bounds
    grown = dataclasses.replace(arena, bounds=(xmin - margin, ymin - margin, xmax + margin,
                                               ymax + margin))
    occupied = clearance_grid(grown, resolution) < 0
    image = np.where(occupied[::-1], 0, 254).astype(np.uint8)  # row 0 = top (largest y)
    pgm = yaml_path.with_suffix(".pgm")
    yaml_path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(image, mode="L").save(pgm)
    yaml_path.write_text(
        f"image: {pgm.name}\nresolution: {resolution}\n"
        f"origin: [{grown.bounds[0]:.6f}, {grown.bounds[1]:.6f}, 0.0]\nnegate: 0\n"
        f"occupied_thresh: 0.65\nfree_thresh: 0.196\nname: {arena.name}\n")
    return yaml_path


# --------------------------------------------------------------------------- clutter

@dataclass
class ClutterSource(_FamilySource):
    config: ClutterConfig

    def sample(self, rng: np.random.Generator) -> Scenario:
        from hmrl.envs.scenarios import ProceduralArena, ScenarioConfig

        cfg = self.config
        count = int(round(_pick(rng, *cfg.count, self.difficulty)))
        boxes = int(rng.integers(count // 3, 2 * count // 3 + 1))
        procedural = ProceduralArena(ScenarioConfig(
            arena_size=cfg.size, num_u_traps=0, num_l_walls=0, num_boxes=boxes,
            num_cylinders=count - boxes, box_size=cfg.box_size,
            cylinder_radius=cfg.cylinder_radius, obstacle_gap=cfg.gap,
            min_start_goal_distance=cfg.min_distance, max_tries=2000))
        scenario = procedural.sample(rng)
        return dataclasses.replace(scenario, arena=dataclasses.replace(scenario.arena,
                                                                       name="clutter"))


# --------------------------------------------------------------------------- maze

@dataclass
class MazeSource(_FamilySource):
    config: MazeConfig

    def sample(self, rng: np.random.Generator) -> Scenario:
        cfg, t = self.config, 0.15
        k = int(round(_pick(rng, *cfg.cells, self.difficulty)))
        cell = cfg.size / k
        half = cfg.size / 2
        # walls[(r, c, "e")]: between (r, c) and (r, c+1); "n": between (r, c) and (r+1, c)
        walls = {(r, c, d) for r in range(k) for c in range(k) for d in "en"
                 if (d == "e" and c < k - 1) or (d == "n" and r < k - 1)}
        stack = [(int(rng.integers(k)), int(rng.integers(k)))]
        seen = {stack[0]}
        while stack:  # randomised depth-first search: a perfect maze
            r, c = stack[-1]
            nbrs = [(r + dr, c + dc) for dr, dc in ((0, 1), (1, 0), (0, -1), (-1, 0))
                    if 0 <= r + dr < k and 0 <= c + dc < k and (r + dr, c + dc) not in seen]
            if not nbrs:
                stack.pop()
                continue
            nr, nc = nbrs[int(rng.integers(len(nbrs)))]
            walls.discard((min(r, nr), min(c, nc), "e" if nr == r else "n"))
            seen.add((nr, nc))
            stack.append((nr, nc))
        inner = sorted(walls)
        for idx in rng.permutation(len(inner))[: int(round(cfg.loops * len(inner)))]:
            walls.discard(inner[idx])
        boxes = boundary_walls(-half, -half, half, half, t)
        for r, c, d in sorted(walls):
            x0, y0 = -half + c * cell, -half + r * cell
            boxes.append(_box_row(x0 + cell, y0 + cell / 2, t, cell + t) if d == "e"
                         else _box_row(x0 + cell / 2, y0 + cell, cell + t, t))
        arena = _arena(boxes, [], (-half, -half, half, half), f"maze_{k}x{k}")
        centres = np.array([[-half + (c + 0.5) * cell, -half + (r + 0.5) * cell]
                            for r in range(k) for c in range(k)])
        grid = clearance_grid(arena, 0.1)
        free = grid >= 0.4
        si = int(rng.integers(len(centres)))
        dist = cost_to_go(free, world_to_cell(arena, centres[si], 0.1, free.shape), 0.1)
        by_path = np.array([dist[world_to_cell(arena, p, 0.1, free.shape)] for p in centres])
        lo, hi = cfg.path_distance
        ok = np.flatnonzero((by_path >= lo) & (by_path <= hi) & np.isfinite(by_path))
        gi = int(rng.choice(ok)) if len(ok) else int(np.nanargmax(np.where(
            np.isfinite(by_path), by_path, -1)))
        jitter = cell / 2 - 0.6
        start = centres[si] + rng.uniform(-jitter, jitter, size=2)
        goal = centres[gi] + rng.uniform(-jitter, jitter, size=2)
        s = (float(start[0]), float(start[1]), float(rng.uniform(-math.pi, math.pi)))
        return Scenario(arena, s, (float(goal[0]), float(goal[1])))


# --------------------------------------------------------------------------- maps, mix

@dataclass
class MapsFolderSource:
    """Scenarios on the user's own maps: every ``*.yaml`` map of ``folder`` (primitives or
    ``map_server``); each episode picks a map and samples start and goal on it."""

    folder: str
    start_clearance: float = 0.6
    goal_clearance: float = 0.6
    min_distance: float = 3.0
    static: bool = False

    def __post_init__(self) -> None:
        from hmrl.envs.scenarios import MapError

        paths = sorted(Path(self.folder).glob("*.yaml"))
        if not paths:
            raise MapError(f"maps folder {self.folder}: no *.yaml map files")
        self.maps = [load_map(p) for p in paths]

    def sample(self, rng: np.random.Generator) -> Scenario:
        fm = self.maps[int(rng.integers(len(self.maps)))]
        start, goal = sample_start_goal(fm.arena, rng, self.start_clearance,
                                        self.goal_clearance, self.min_distance)
        return Scenario(fm.arena, fm.start or start, fm.goal or goal)


@dataclass
class MixedSource:
    """Each episode from one of ``sources`` (family -> source), drawn with ``weights``."""

    sources: dict
    weights: dict
    static: bool = False

    def __post_init__(self) -> None:
        self.names = sorted(self.sources)
        w = np.array([float(self.weights[n]) for n in self.names])
        if (w < 0).any() or w.sum() <= 0:
            raise ValueError(f"scenario.mix weights must be >= 0 with a positive sum, "
                             f"got {self.weights}")
        self.p = w / w.sum()

    def sample(self, rng: np.random.Generator) -> Scenario:
        name = self.names[int(rng.choice(len(self.names), p=self.p))]
        return self.sources[name].sample(rng)


def family_source(name: str, config, difficulty: float):
    """The raw (unchecked) source of family ``name`` from its config."""
    kinds = {"cul_de_sac": CulDeSacSource, "rooms": RoomsSource, "office": OfficeSource,
             "clutter": ClutterSource, "maze": MazeSource}
    return kinds[name](config, difficulty)
