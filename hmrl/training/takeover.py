"""A cost on the operator's takeovers (``algo.takeover_cost``), after HACO.

With an operator who steps in near obstacles (``human.simulated.danger_distance``) the
policy's own near-crashes end in a rescue, not in the -100 of a collision, so the critic
seldom learns what led there, and without the operator the policy drives on into the wall
(docs/results.md, "A 30k-frame recipe": the 30k policies fail by collisions where the
operator did not drive). HACO (Li et al. 2022) makes the takeover itself a cost of the
agent's action that caused it. Here, the transition after which the operator takes over
(machine in control at step t, operator at t + 1, the same episode) has ``cost`` subtracted
from its env reward; the operator's own driving is not charged. Not in the paper: 0 (off)
in every experiment but those that name it.
"""

from __future__ import annotations

import torch

__all__ = ["charge_takeovers", "takeover_starts"]


def takeover_starts(active: torch.Tensor, done: torch.Tensor) -> torch.Tensor:
    """Steps after which a takeover begins, ``[N, T - 1]`` bool, from trajectories ``[N, T]``.

    ``active[:, t]``: the operator was in control at step t (its ``("human", "active")``);
    ``done[:, t]``: step t ended the episode (then step t + 1 belongs to a new one). Step t
    counts when the machine drove it and the operator drives step t + 1 of the same episode.
    The last step of the trajectories has no known successor and is left out.
    """
    if active.shape != done.shape or active.ndim != 2:
        raise ValueError(f"takeover_starts: active and done must both be [robots, time], got "
                         f"{tuple(active.shape)} and {tuple(done.shape)}")
    active, done = active.bool(), done.bool()
    return ~active[:, :-1] & active[:, 1:] & ~done[:, :-1]


def charge_takeovers(reward: torch.Tensor, active: torch.Tensor, done: torch.Tensor,
                     cost: float) -> torch.Tensor:
    """``reward[:, :-1]`` ``[N, T - 1]`` with ``cost`` subtracted where a takeover begins
    after the step (:func:`takeover_starts`); a new tensor, the input is not changed."""
    if not cost >= 0:
        raise ValueError(f"takeover cost must be >= 0, got {cost}")
    if reward.shape != active.shape:
        raise ValueError(f"charge_takeovers: reward {tuple(reward.shape)} and active "
                         f"{tuple(active.shape)} must have the same [robots, time] shape")
    starts = takeover_starts(active, done)
    return reward[:, :-1] - cost * starts.to(reward.dtype)
