"""The map the robot's own lidar has revealed, and d_g measured along it.

The paper's d_g (Eq. 8) is the straight-line distance from a candidate to the goal. Behind a
wall that the robot has already seen (the back of a U, a room's wall between it and the goal)
the straight line is the wrong measure: the point nearest the goal in Euclidean distance is
the one deepest in the trap. ``LTPConfig.goal_distance = "revealed"`` replaces it with the
length of the shortest path on the robot's own map: an occupancy grid of every lidar return
seen in the episode, obstacles grown by ``map_inflation``, unseen space counted free. It uses
nothing a person at the console does not see (no true map).

Grids are square, ``[H, W]`` cells of ``resolution`` m per robot; ``origin`` ``[N, 2]`` is the
world-frame corner of cell (0, 0), cell ``(r, c)`` covers x in ``origin_x + [c, c + 1) res``,
y in ``origin_y + [r, r + 1) res``. Pure functions; :class:`~hmrl.ltp.LTPGoal` holds the state.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from hmrl.planning import cost_to_go, dilate

__all__ = ["grid_cells", "mark_returns", "path_field", "path_goal_distance", "seen_points"]


def grid_cells(xy: torch.Tensor, origin: torch.Tensor, resolution: float, size: int
               ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Rows, columns (``int64``) and an inside-the-grid mask of world points ``xy``
    ``[N, P, 2]`` on the grids with corners ``origin`` ``[N, 2]``."""
    cell = torch.floor((xy - origin[:, None, :]) / resolution).long()
    inside = ((cell >= 0) & (cell < size)).all(-1)
    cell = cell.clamp(0, size - 1)
    return cell[..., 1], cell[..., 0], inside


def mark_returns(seen: torch.Tensor, origin: torch.Tensor, resolution: float,
                 returns_xy: torch.Tensor, returns_ok: torch.Tensor) -> torch.Tensor:
    """Set the cells of ``seen`` ``[N, S, S]`` (bool, in place) that hold a lidar return:
    ``returns_xy`` ``[N, B, 2]`` world-frame end points, ``returns_ok`` ``[N, B]`` (a real
    return, not max range). Returns outside the grid are dropped. Returns ``[N]``: whether
    a robot's map gained a cell."""
    rows, cols, inside = grid_cells(returns_xy, origin, resolution, seen.shape[-1])
    keep = returns_ok & inside
    robot = torch.arange(seen.shape[0])[:, None].expand_as(rows)
    index = (robot[keep], rows[keep], cols[keep])
    changed = torch.zeros(seen.shape[0], dtype=torch.bool)
    changed[index[0][~seen[index]]] = True
    seen[index] = True
    return changed


def seen_points(seen: torch.Tensor, origin: torch.Tensor, resolution: float,
                rows: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
    """The centres of the seen cells of ``seen`` ``[N, S, S]`` as world points ``[N', P, 2]``
    with a mask ``[N', P]`` (padded to the largest count), for the robots ``rows`` (default
    all; ``N'`` of them)."""
    if rows is not None:
        seen, origin = seen[rows], origin[rows]
    n, side = seen.shape[0], seen.shape[-1]
    flat = seen.reshape(n, -1)
    counts = flat.sum(-1)
    p = int(counts.max()) if n and side else 0
    xy = torch.zeros(n, p, 2, dtype=origin.dtype)
    valid = torch.zeros(n, p, dtype=torch.bool)
    if p:
        robot, cell = flat.nonzero(as_tuple=True)  # ordered by robot
        slot = torch.arange(len(robot)) - (torch.cumsum(counts, 0) - counts)[robot]
        centre = torch.stack((cell % side, cell // side), -1).to(origin.dtype) + 0.5
        xy[robot, slot] = origin[robot] + centre * resolution
        valid[robot, slot] = True
    return xy, valid


def path_field(seen: np.ndarray, goal_cell: tuple[int, int], resolution: float,
               inflation: float) -> np.ndarray:
    """Shortest 8-connected path length (m) from every cell to ``goal_cell`` on one robot's
    map ``seen`` ``[S, S]`` with returns grown by ``ceil(inflation / resolution)`` cells
    (a square); ``inf`` where the map shows no path. The goal's own neighbourhood of the
    same size is kept free, so a goal next to a seen wall stays reachable."""
    k = int(math.ceil(inflation / resolution - 1e-9))
    blocked = dilate(seen, k)
    r, c = goal_cell
    blocked[max(0, r - k):r + k + 1, max(0, c - k):c + k + 1] = False
    return cost_to_go(~blocked, goal_cell, resolution)


def path_goal_distance(field: torch.Tensor, origin: torch.Tensor, resolution: float,
                       xy: torch.Tensor, goal_xy: torch.Tensor, has_field: torch.Tensor,
                       unreachable: float) -> torch.Tensor:
    """d_g ``[N, C]`` (m) of points ``xy`` ``[N, C, 2]``: the path length on the revealed map
    (``field`` ``[N, S, S]`` from :func:`path_field`) where the robot has one (``has_field``
    ``[N]``) and the point lies in a cell the map connects to the goal; elsewhere the
    straight-line distance to ``goal_xy`` ``[N, 2]``, plus ``unreachable`` m where the field
    shows no path (so such points rank after those it does)."""
    euclid = torch.linalg.vector_norm(goal_xy[:, None, :] - xy, dim=-1)
    if field.shape[-1] == 0 or not bool(has_field.any()):
        return euclid
    rows, cols, inside = grid_cells(xy, origin, resolution, field.shape[-1])
    robot = torch.arange(field.shape[0])[:, None].expand_as(rows)
    on_map = field[robot, rows, cols].to(xy.dtype)
    use = has_field[:, None] & inside
    blocked = use & ~torch.isfinite(on_map)
    return torch.where(use & ~blocked, on_map, euclid + blocked.to(xy.dtype) * unreachable)
