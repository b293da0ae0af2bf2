"""Scripted policies on TensorDicts: baselines for demos and tests (no learning)."""

from __future__ import annotations

import math

import torch
from tensordict import TensorDictBase

from hmrl.geometry import wrap_angle

__all__ = ["ConstantPolicy", "GapFollowerPolicy"]


class ConstantPolicy:
    """Always the same actor-space action, e.g. ``(1, 0)`` = full speed ahead."""

    def __init__(self, action: tuple[float, float]) -> None:
        self.action = torch.tensor(action, dtype=torch.float32)

    def __call__(self, tensordict: TensorDictBase) -> TensorDictBase:
        tensordict.set("action", self.action.expand(*tensordict.batch_size, 2).clone())
        return tensordict


class GapFollowerPolicy:
    """A reactive follow-the-gap controller over the 20 lidar sectors.

    Scores each sector direction by its clearance and its closeness to the goal bearing, turns
    towards the best one, and slows down near obstacles. It reaches open goals and gets trapped
    by U-shaped obstacles, which makes it a useful reference for the local-optimum problem.
    Reads ``("nav","sectors")`` and ``("nav","goal_polar")``; writes ``"action"`` in [-1, 1]^2.
    """

    def __init__(self, fov: float = math.pi, safe_distance: float = 1.0, v_max: float = 1.0,
                 w_max: float = 1.0) -> None:
        self.fov = fov
        self.safe_distance = safe_distance
        self.v_max = v_max
        self.w_max = w_max

    def __call__(self, tensordict: TensorDictBase) -> TensorDictBase:
        sectors = tensordict.get(("nav", "sectors"))
        goal = tensordict.get(("nav", "goal_polar"))
        k = sectors.shape[-1]
        centres = -self.fov / 2 + (torch.arange(k, dtype=sectors.dtype) + 0.5) * self.fov / k
        # a sector is usable if it and its neighbours are clear
        padded = torch.nn.functional.pad(sectors.unsqueeze(-2), (1, 1), mode="replicate")
        clear = torch.minimum(torch.minimum(padded[..., 0, :-2], padded[..., 0, 2:]), sectors)
        reach = torch.minimum(clear, goal[..., :1])
        heading_cost = (centres - goal[..., 1:2]).abs()
        score = torch.where(clear > self.safe_distance, reach - 2.0 * heading_cost,
                            torch.full_like(clear, -1e3) + clear)
        best = centres[score.argmax(-1)]
        goal_visible = (goal[..., 1].abs() < self.fov / 2)
        w = torch.clamp(2.0 * wrap_angle(best), -self.w_max, self.w_max)
        front = sectors[..., k // 2 - 2: k // 2 + 2].amin(-1)
        v = torch.clamp(0.6 * front - 0.3, 0.0, self.v_max) * (1.0 - 0.6 * w.abs() / self.w_max)
        v = torch.where(goal_visible | (front > 1.0), v, torch.zeros_like(v))
        action = torch.stack((2.0 * v / self.v_max - 1.0, w / self.w_max), dim=-1)
        tensordict.set("action", action.clamp(-1.0, 1.0))
        return tensordict
