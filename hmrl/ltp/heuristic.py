"""Scoring and choosing local target points: the paper's Eqs. (6)-(8), and when to use them.

``H = w1 (d_c + |beta2|) + w2 d_g + P_o`` with d_c the robot-candidate distance (m), beta2 the
bearing of the candidate relative to the heading (rad, wrapped to [-pi, pi]), d_g the
candidate-goal distance (m) and P_o the obstacle term. The best candidate is argmin H.

Two choices the paper leaves open (see docs/design-choices.md):

- beta2 uses atan2 (the paper's arccos of Eq. (7) gives only [0, pi] and loses the side);
- P_o = ``obstacle_penalty`` when an obstacle lies within the P_o radius of the candidate.
  The paper's value is -1, which under argmin *favours* candidates next to obstacles; the
  default is +1 (a penalty) and either sign is a config value.
"""

from __future__ import annotations

import math

import torch

from hmrl.geometry import wrap_angle

__all__ = ["first_in_sight", "goal_blocked", "goal_in_sight", "line_clearance", "ltp_scores",
           "rank_candidates"]


def ltp_scores(xy: torch.Tensor, pose: torch.Tensor, goal_xy: torch.Tensor,
               near_obstacle: torch.Tensor, w1: float = 1.3, w2: float = 0.7,
               obstacle_penalty: float = 1.0, goal_distance: torch.Tensor | None = None
               ) -> torch.Tensor:
    """H ``[N, C]`` for candidates ``xy`` ``[N, C, 2]`` from ``pose`` ``[N, 3]`` towards
    ``goal_xy`` ``[N, 2]`` (world frame); ``near_obstacle`` ``[N, C]`` bool. ``goal_distance``
    ``[N, C]`` (m): d_g measured otherwise (e.g. along the revealed map,
    :func:`~hmrl.ltp.revealed.path_goal_distance`); default the straight line."""
    delta = xy - pose[:, None, :2]
    d_c = torch.linalg.vector_norm(delta, dim=-1)
    beta2 = wrap_angle(torch.atan2(delta[..., 1], delta[..., 0]) - pose[:, None, 2])
    d_g = (torch.linalg.vector_norm(goal_xy[:, None, :] - xy, dim=-1) if goal_distance is None
           else goal_distance)
    return w1 * (d_c + beta2.abs()) + w2 * d_g + obstacle_penalty * near_obstacle.to(xy.dtype)


def rank_candidates(scores: torch.Tensor, valid: torch.Tensor, k: int = 10
                    ) -> tuple[torch.Tensor, torch.Tensor]:
    """The ``k`` best (lowest H) valid candidates, best first: slot indices ``[N, k]`` and a
    ``[N, k]`` mask (False where fewer than ``k`` are stored)."""
    masked = torch.where(valid, scores, torch.full_like(scores, math.inf))
    k_eff = min(k, scores.shape[-1])
    best, index = torch.topk(masked, k_eff, dim=-1, largest=False, sorted=True)
    ok = torch.isfinite(best)
    if k_eff < k:
        pad = k - k_eff
        index = torch.cat((index, index.new_zeros(index.shape[0], pad)), -1)
        ok = torch.cat((ok, ok.new_zeros(ok.shape[0], pad)), -1)
    return index, ok


def _goal_in_view(beam_angles: torch.Tensor, pose: torch.Tensor, goal_xy: torch.Tensor
                  ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, float]:
    """The goal's distance (m) and robot-frame bearing (rad) ``[N]``, whether it lies inside
    the scan's field of view ``[N]``, and the beam spacing (rad)."""
    delta = goal_xy - pose[:, :2]
    distance = torch.linalg.vector_norm(delta, dim=-1)
    bearing = wrap_angle(torch.atan2(delta[:, 1], delta[:, 0]) - pose[:, 2])
    spacing = float(beam_angles[1] - beam_angles[0]) if beam_angles.numel() > 1 else math.pi
    in_view = bearing.abs() <= float(beam_angles.abs().max()) + 0.5 * spacing
    return distance, bearing, in_view, spacing


def goal_in_sight(ranges: torch.Tensor, beam_angles: torch.Tensor, pose: torch.Tensor,
                  goal_xy: torch.Tensor, max_distance: float, corridor: float
                  ) -> torch.Tensor:
    """``[N]``: the goal is within ``max_distance`` (m), inside the scan's field of view and
    every beam of the corridor of half-width ``corridor`` (m) towards it reaches past it."""
    distance, bearing, in_view, spacing = _goal_in_view(beam_angles, pose, goal_xy)
    half = torch.asin((corridor / distance.clamp(min=1e-6)).clamp(max=1.0)) + 0.5 * spacing
    in_corridor = (beam_angles[None, :] - bearing[:, None]).abs() <= half[:, None]
    clear = torch.where(in_corridor, ranges >= distance[:, None], True).all(-1)
    return (distance <= max_distance) & in_view & clear


def goal_blocked(ranges: torch.Tensor, beam_angles: torch.Tensor, pose: torch.Tensor,
                 goal_xy: torch.Tensor, block_distance: float, corridor: float
                 ) -> torch.Tensor:
    """``[N]``: the goal lies inside the scan's field of view and a return of the scan
    (``ranges`` [N, B] at robot-frame ``beam_angles`` [B], rad) lies in the rectangle of
    half-width ``corridor`` (m) that runs from the robot towards the goal for
    ``block_distance`` m or up to the goal if it is nearer: driving straight at the goal
    meets an obstacle that soon (world-frame ``pose`` [N, 3], ``goal_xy`` [N, 2])."""
    distance, bearing, in_view, _ = _goal_in_view(beam_angles, pose, goal_xy)
    off = beam_angles[None, :] - bearing[:, None]  # [N, B], beam angle off the goal's line
    ahead = ranges * torch.cos(off)
    side = ranges * torch.sin(off)
    reach = distance.clamp(max=block_distance)[:, None]
    inside = (ahead > 0) & (ahead < reach) & (side.abs() <= corridor)
    return in_view & inside.any(-1)


def line_clearance(start: torch.Tensor, ends: torch.Tensor, obstacles: torch.Tensor,
                   obstacles_valid: torch.Tensor) -> torch.Tensor:
    """``[N, K]``: the distance (m) from each straight segment ``start`` ``[N, 2]`` ->
    ``ends`` ``[N, K, 2]`` (world frame) to the nearest valid obstacle point ``obstacles``
    ``[N, P, 2]`` (``obstacles_valid`` ``[N, P]``); ``inf`` where there is none."""
    if obstacles.shape[-2] == 0 or ends.shape[-2] == 0:
        return torch.full(ends.shape[:-1], torch.inf, dtype=ends.dtype)
    a = start[:, None, None, :]  # [N, 1, 1, 2]
    ab = ends[:, :, None, :] - a  # [N, K, 1, 2]
    ap = obstacles[:, None, :, :] - a  # [N, 1, P, 2]
    length2 = (ab * ab).sum(-1).clamp(min=1e-12)
    t = ((ap * ab).sum(-1) / length2).clamp(0.0, 1.0)  # [N, K, P]
    gap = torch.linalg.vector_norm(ap - t[..., None] * ab, dim=-1)
    return gap.masked_fill_(~obstacles_valid[:, None, :], torch.inf).amin(-1)


def first_in_sight(index: torch.Tensor, ok: torch.Tensor, clear: torch.Tensor) -> torch.Tensor:
    """``[N]``: the slot of the best ranked candidate (``index``/``ok`` ``[N, k]`` from
    :func:`rank_candidates`) whose line is clear (``clear`` ``[N, k]``, in rank order); the
    best one where none of the ``k`` is clear; -1 where none is stored."""
    usable = ok & clear
    rank = torch.where(usable.any(-1), usable.to(torch.int8).argmax(-1), 0)
    chosen = torch.gather(index, 1, rank[:, None])[:, 0]
    return torch.where(ok[:, 0], chosen, -1)
