"""Grid planning on an arena, as pure numpy functions: clearance rasters, cost-to-go, and the
shortest collision-free path length of a scenario (for solvability checks and SPL).

Grids cover an arena's ``bounds`` (world frame, m) with square cells of ``resolution`` m; cell
``(r, c)`` has its centre at ``(xmin + (c + 0.5) res, ymin + (r + 0.5) res)``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["clearance_grid", "collision_slack", "cost_to_go", "dilate", "field_distance",
           "goal_distance_field", "obstacle_distance", "rollout", "shortest_path_length",
           "world_to_cell"]


_MOVES = ((-1, 0, 1.0), (1, 0, 1.0), (0, -1, 1.0), (0, 1, 1.0),
          (-1, -1, math.sqrt(2)), (-1, 1, math.sqrt(2)), (1, -1, math.sqrt(2)),
          (1, 1, math.sqrt(2)))


def cost_to_go(free: np.ndarray, goal_cell: tuple[int, int], resolution: float,
               cell_cost: np.ndarray | None = None) -> np.ndarray:
    """Shortest 8-connected path cost from every free cell to ``goal_cell``.

    ``free`` is a boolean ``[H, W]`` grid; blocked and unreachable cells get ``inf``. Without
    ``cell_cost`` the cost is the path length (m); with it (``[H, W]``, >= 1, per metre), a
    move costs its length times the mean of the two cells' costs. Dijkstra
    (``scipy.sparse.csgraph``) from the goal over the grid's moves between free cells (the
    goal cell counts as free).
    """
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    if not free[goal_cell]:
        free = free.copy()
        free[goal_cell] = True
    h, w = free.shape
    index = np.arange(h * w).reshape(h, w)
    sources, targets, weights = [], [], []
    for dr, dc, length in _MOVES:
        a = (slice(max(0, -dr), h - max(0, dr)), slice(max(0, -dc), w - max(0, dc)))
        b = (slice(max(0, dr), h - max(0, -dr)), slice(max(0, dc), w - max(0, -dc)))
        both = free[a] & free[b]
        if cell_cost is None:
            weight = np.full(int(both.sum()), length * resolution)
        else:
            weight = (length * resolution * 0.5 * (cell_cost[a] + cell_cost[b]))[both]
        sources.append(index[a][both])
        targets.append(index[b][both])
        weights.append(weight)
    graph = csr_matrix((np.concatenate(weights), (np.concatenate(sources),
                                                  np.concatenate(targets))), shape=(h * w,) * 2)
    return dijkstra(graph, directed=True, indices=int(index[goal_cell])).reshape(h, w)


def clearance_grid(arena, resolution: float = 0.1) -> np.ndarray:
    """Exact distance (m) from every cell centre to the nearest obstacle surface of ``arena``
    (negative inside an obstacle), ``[H, W]`` over ``arena.bounds``."""
    xmin, ymin, xmax, ymax = arena.bounds
    cols = max(1, int(round((xmax - xmin) / resolution)))
    rows = max(1, int(round((ymax - ymin) / resolution)))
    xs = xmin + (np.arange(cols) + 0.5) * resolution
    ys = ymin + (np.arange(rows) + 0.5) * resolution
    points = np.stack(np.meshgrid(xs, ys), axis=-1)  # [rows, cols, 2]
    out = np.empty((rows, cols))
    for r0 in range(0, rows, 32):  # bounded memory for maps of many boxes
        out[r0:r0 + 32] = arena.clearance(points[r0:r0 + 32])
    return out


def world_to_cell(arena, xy, resolution: float, shape: tuple[int, int]) -> tuple[int, int]:
    """The grid cell holding the world-frame point ``xy`` (clipped to the grid)."""
    xmin, ymin = arena.bounds[0], arena.bounds[1]
    c = int(np.clip((xy[0] - xmin) // resolution, 0, shape[1] - 1))
    r = int(np.clip((xy[1] - ymin) // resolution, 0, shape[0] - 1))
    return r, c


def shortest_path_length(arena, start, goal, clearance: float, resolution: float = 0.1,
                         grid: np.ndarray | None = None) -> float:
    """Length (m) of the shortest 8-connected grid path from ``start`` to ``goal`` (world
    frame) through cells at least ``clearance`` m from every obstacle (the robot's radius plus
    a margin), plus the two end segments to the cell centres; ``inf`` when there is none.

    An upper bound of the continuous shortest path by at most ~8 % (8-connected moves) plus a
    cell. ``grid``: a precomputed :func:`clearance_grid` of the same resolution.
    """
    grid = clearance_grid(arena, resolution) if grid is None else grid
    free = grid >= clearance
    s = world_to_cell(arena, start, resolution, free.shape)
    g = world_to_cell(arena, goal, resolution, free.shape)
    if not (free[s] and free[g]):
        return math.inf
    dist = cost_to_go(free, g, resolution)
    return float(dist[s]) if math.isfinite(dist[s]) else math.inf


def goal_distance_field(arena, goal, clearance: float, resolution: float = 0.1) -> np.ndarray:
    """Path distance (m) to ``goal`` (world frame) from every cell of ``arena``'s grid through
    cells at least ``clearance`` m from every obstacle (:func:`cost_to_go` over
    :func:`clearance_grid`); ``inf`` where blocked or cut off."""
    free = clearance_grid(arena, resolution) >= clearance
    return cost_to_go(free, world_to_cell(arena, goal, resolution, free.shape), resolution)


def field_distance(field: np.ndarray, corner: tuple[float, float], resolution: float,
                   xy) -> float:
    """Distance (m) to the goal from the world point ``xy`` read off a cost-to-go ``field``
    whose cell ``(0, 0)`` has its lower-left corner at ``corner`` (world frame, m): the
    smallest ``field[cell] + |xy - centre(cell)|`` over the 3 x 3 cells around ``xy``'s, so
    the value changes continuously within a cell instead of in ``resolution`` steps (exact
    on a straight free line to the goal, up to the field's own 8-connected error). ``inf``
    when none of those cells is reachable."""
    h, w = field.shape
    c = int(np.clip((xy[0] - corner[0]) // resolution, 0, w - 1))
    r = int(np.clip((xy[1] - corner[1]) // resolution, 0, h - 1))
    r0, c0 = max(r - 1, 0), max(c - 1, 0)
    block = field[r0:r + 2, c0:c + 2]
    ys = corner[1] + (np.arange(r0, r0 + block.shape[0]) + 0.5) * resolution
    xs = corner[0] + (np.arange(c0, c0 + block.shape[1]) + 0.5) * resolution
    offset = np.hypot(xs[None, :] - xy[0], ys[:, None] - xy[1])
    return float((block + offset).min())


def obstacle_distance(occupied: np.ndarray, resolution: float, up_to: float) -> np.ndarray:
    """Approximate distance (m, Chebyshev rings: k cells in any direction count k *
    ``resolution``) from every cell to the nearest occupied one, saturated at ``up_to``."""
    from scipy.ndimage import distance_transform_cdt

    if not occupied.any():
        return np.full(occupied.shape, float(up_to))
    rings = distance_transform_cdt(~occupied, metric="chessboard")
    return np.minimum(rings * resolution, float(up_to))


def dilate(mask: np.ndarray, k: int) -> np.ndarray:
    """True where any cell of the ``(2k + 1)^2`` square around it is True (prefix sums).

    A square (not a disc) on purpose: it inflates corners more, which keeps the pure-pursuit
    chord clear of them."""
    if k <= 0:
        return mask.copy()
    h, w = mask.shape
    s = 2 * k + 1
    c = np.pad(np.pad(mask.astype(np.int32), k).cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    total = c[s:s + h, s:s + w] - c[:h, s:s + w] - c[s:s + h, :w] + c[:h, :w]
    return total > 0


def rollout(pose: np.ndarray, prefix: np.ndarray, commands: np.ndarray, steps: int,
            dt: float) -> np.ndarray:
    """Poses ``[A, steps, 3]`` (world frame) reached from ``pose`` ``[3]`` by first executing
    the ``prefix`` ``[P, 2]`` of (v m/s, omega rad/s) commands already under way, then holding
    each of ``commands`` ``[A, 2]`` for ``steps`` control periods of ``dt`` s: the env's own
    kinematics (:func:`hmrl.geometry.unicycle_step`), noise-free, one pose per period."""
    from hmrl.geometry import unicycle_step

    here = np.asarray(pose, dtype=float)
    for command in np.asarray(prefix, dtype=float).reshape(-1, 2):
        here = unicycle_step(here, command, dt)
    commands = np.asarray(commands, dtype=float)
    here = np.broadcast_to(here, (len(commands), 3))
    out = np.empty((len(commands), steps, 3))
    for k in range(steps):
        here = unicycle_step(here, commands, dt)
        out[:, k] = here
    return out


def collision_slack(poses: np.ndarray, points: np.ndarray, collision_range: float,
                    radius: float) -> np.ndarray:
    """Margin (m) of each pose ``[..., 3]`` (x, y, yaw; world frame) to hmrl's collision rule
    against obstacle points ``[M, 2]`` (world frame): the lidar's nearest return over its
    front half-plane (bearing within +-90 deg) must stay at least ``collision_range`` away and
    every point at least ``radius`` (the disc). Returns the smaller of the two margins,
    ``[...]``; negative means the pose counts as a collision, ``inf`` without points."""
    poses, points = np.asarray(poses, dtype=float), np.asarray(points, dtype=float)
    if len(points) == 0:
        return np.full(poses.shape[:-1], np.inf)
    offset = points - poses[..., None, :2]  # [..., M, 2]
    distance = np.hypot(offset[..., 0], offset[..., 1])
    ahead = (offset[..., 0] * np.cos(poses[..., 2:3])
             + offset[..., 1] * np.sin(poses[..., 2:3])) >= 0.0
    front = np.where(ahead, distance, np.inf).min(-1)
    return np.minimum(front - collision_range, distance.min(-1) - radius)
