"""The SLTP: a fixed-capacity memory of local target points per robot (paper: 400).

Pure tensor functions over ``[N, C]`` slots (world frame, m); the transform owns one
:class:`LTPMemory`. Rules: a new point is dropped when a stored one (or an earlier new one)
lies within the de-duplication radius, or when the memory is full; points are removed when
the robot comes within the reach radius (visited), when a return of the current scan lies
within the obstacle clearance (the point turned out to be on or next to an obstacle), and
when a selected point was not reached within its step budget (unreachable).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

__all__ = ["LTPMemory", "insert_points", "nearest_distance", "within"]


@dataclass
class LTPMemory:
    """``xy`` ``[N, C, 2]`` (world frame, m), ``valid`` ``[N, C]`` (slot in use),
    ``near_obstacle`` ``[N, C]`` (an obstacle has been seen within the P_o radius)."""

    xy: torch.Tensor
    valid: torch.Tensor
    near_obstacle: torch.Tensor

    @classmethod
    def empty(cls, num_robots: int, capacity: int, dtype=torch.float32) -> LTPMemory:
        if capacity < 1:
            raise ValueError(f"LTP memory capacity must be >= 1, got {capacity}")
        return cls(torch.zeros(num_robots, capacity, 2, dtype=dtype),
                   torch.zeros(num_robots, capacity, dtype=torch.bool),
                   torch.zeros(num_robots, capacity, dtype=torch.bool))

    @property
    def capacity(self) -> int:
        return self.valid.shape[-1]

    def used(self) -> int:
        """One past the highest slot in use by any robot (slots fill lowest first)."""
        rows = self.valid.any(0).nonzero()
        return int(rows[-1]) + 1 if rows.numel() else 0

    def count(self) -> torch.Tensor:
        """Points stored per robot, ``[N]``."""
        return self.valid.sum(-1)

    def clear(self, robots: torch.Tensor) -> None:
        """Forget everything for the robots where the ``[N]`` bool mask is True."""
        self.valid[robots] = False
        self.near_obstacle[robots] = False


def nearest_distance(points: torch.Tensor, others: torch.Tensor, others_valid: torch.Tensor
                     ) -> torch.Tensor:
    """``[N, C]``: distance (m) from each of ``points`` ``[N, C, 2]`` to the nearest valid
    point of ``others`` ``[N, P, 2]`` (``inf`` when there is none)."""
    if others.shape[-2] == 0 or points.shape[-2] == 0:
        return torch.full(points.shape[:-1], torch.inf, dtype=points.dtype)
    dist = torch.cdist(points, others.to(points.dtype))  # [N, C, P]
    return dist.masked_fill_(~others_valid.unsqueeze(-2), torch.inf).amin(-1)


def within(points: torch.Tensor, others: torch.Tensor, others_valid: torch.Tensor,
           radius: float) -> torch.Tensor:
    """``[N, C]``: does any valid point of ``others`` ``[N, P, 2]`` lie within ``radius`` (m)
    of ``points`` ``[N, C, 2]``?"""
    return nearest_distance(points, others, others_valid) < radius


def insert_points(memory: LTPMemory, xy: torch.Tensor, valid: torch.Tensor,
                  dedup_radius: float, near_obstacle: torch.Tensor | None = None
                  ) -> torch.Tensor:
    """Store the valid new points ``xy`` ``[N, M, 2]`` that are not duplicates, in free slots,
    in place, with their ``near_obstacle`` flags ``[N, M]`` (default False). Returns the
    ``[N, M]`` mask of points stored.

    A new point is a duplicate if a stored point, or a valid new point earlier in the list,
    lies within ``dedup_radius`` (m). Points beyond the free capacity are dropped.
    """
    n, m = valid.shape
    xy = xy.to(memory.xy.dtype)
    used = memory.used()
    fresh = valid & ~within(xy, memory.xy[:, :used], memory.valid[:, :used], dedup_radius)
    if m > 1:
        close = torch.cdist(xy, xy) < dedup_radius  # [N, M, M]
        earlier = torch.ones(m, m, dtype=torch.bool).tril(-1)  # [j, i]: i before j
        fresh &= ~(close & earlier & valid.unsqueeze(-2)).any(-1)
    capacity = memory.capacity
    # free slots first (stable), then the k-th accepted point goes into the k-th free slot
    free_slots = torch.argsort(memory.valid.to(torch.int8), dim=-1, stable=True)
    num_free = (~memory.valid).sum(-1, keepdim=True)
    rank = fresh.cumsum(-1) - 1
    stored = fresh & (rank < num_free)
    slot = torch.gather(free_slots, -1, rank.clamp(0, capacity - 1))
    slot = torch.where(stored, slot, torch.full_like(slot, capacity))  # dropped: spare slot
    spare_xy = torch.cat((memory.xy, memory.xy.new_zeros(n, 1, 2)), 1)
    spare_valid = torch.cat((memory.valid, memory.valid.new_zeros(n, 1)), 1)
    spare_near = torch.cat((memory.near_obstacle, memory.near_obstacle.new_zeros(n, 1)), 1)
    spare_xy.scatter_(1, slot.unsqueeze(-1).expand(n, m, 2), xy)
    spare_valid.scatter_(1, slot, stored)
    near = torch.zeros_like(stored) if near_obstacle is None else near_obstacle & stored
    spare_near.scatter_(1, slot, near)
    memory.xy, memory.valid = spare_xy[:, :capacity], spare_valid[:, :capacity]
    memory.near_obstacle = spare_near[:, :capacity]
    return stored
