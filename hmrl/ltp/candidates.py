"""Local-target-point (LTP) candidates from one scan (paper Sec. 3.2, Fig. 5a).

All functions are pure, batched over robots (leading dims ``[...]``), and return world-frame
points. Scans are ordered right to left (robot frame, as :func:`hmrl.geometry.beam_angles`).

Rules (Table 1 values are the config defaults):

1. *free close-range sector*: no return within ``l_c`` = 1.5 m over a sector of ``alpha`` =
   pi/3 -> a point on the sector's bisector;
2. *free long-range sector*: no return within ``l_r`` = 2.5 m over ``beta`` = pi/6 -> a point
   on its bisector;
3. *gap*: consecutive readings differing by more than ``d`` = 1.5 m -> a point at the centre
   of the gap, i.e. the midpoint of the two beams' end points (:func:`gap_candidates`, the
   paper); or in the opening beside the gap's near edge (:func:`opening_candidates`).

Sectors slide over the scan by ``stride`` beams; the last window is aligned with the scan's
left edge, so sectors touching either edge are always tested. A rule-1/2 point lies at
``depth`` x the sector radius along the bisector (1.0: on the boundary of the space the scan
shows free).
"""

from __future__ import annotations

import math

import torch

__all__ = ["endpoints", "gap_candidates", "opening_candidates", "pull_back",
           "sector_candidates", "sector_windows"]


def endpoints(ranges: torch.Tensor, beam_angles: torch.Tensor, pose: torch.Tensor
              ) -> torch.Tensor:
    """World-frame end points ``[..., B, 2]`` of ranges ``[..., B]`` (m) from ``pose``
    ``[..., 3]`` (x m, y m, yaw rad); ``beam_angles`` ``[B]`` in the robot frame (rad)."""
    angle = pose[..., 2:3] + beam_angles
    return torch.stack((pose[..., 0:1] + ranges * torch.cos(angle),
                        pose[..., 1:2] + ranges * torch.sin(angle)), -1)


def sector_windows(num_beams: int, width_beams: int, stride: int) -> torch.Tensor:
    """Start indices of the sliding sectors: every ``stride`` beams, plus one flush with the
    last beam."""
    if not 1 <= width_beams <= num_beams or stride < 1:
        raise ValueError(f"sector of {width_beams} beams (stride {stride}) does not fit a "
                         f"{num_beams}-beam scan")
    starts = list(range(0, num_beams - width_beams + 1, stride))
    if starts[-1] != num_beams - width_beams:
        starts.append(num_beams - width_beams)
    return torch.tensor(starts, dtype=torch.int64)


def sector_candidates(ranges: torch.Tensor, beam_angles: torch.Tensor, pose: torch.Tensor,
                      angle: float, radius: float, stride: int = 5, depth: float = 1.0
                      ) -> tuple[torch.Tensor, torch.Tensor]:
    """Rules 1 and 2: points on the bisectors of sectors free of returns within ``radius``.

    ``angle`` (rad) is the sector's width, rounded to whole beams. Returns ``xy``
    ``[..., W, 2]`` (world frame, m) and ``valid`` ``[..., W]`` (the sector is free).
    """
    num_beams = ranges.shape[-1]
    spacing = float(beam_angles[1] - beam_angles[0]) if num_beams > 1 else math.pi
    width = max(1, min(num_beams, round(angle / spacing)))
    starts = sector_windows(num_beams, width, stride)
    index = starts[:, None] + torch.arange(width)  # [W, width]
    window = ranges[..., index]  # [..., W, width]
    valid = window.amin(-1) > radius
    bisector = 0.5 * (beam_angles[starts] + beam_angles[starts + width - 1])  # [W]
    heading = pose[..., 2:3] + bisector
    xy = torch.stack((pose[..., 0:1] + depth * radius * torch.cos(heading),
                      pose[..., 1:2] + depth * radius * torch.sin(heading)), -1)
    return xy, valid


def gap_candidates(ranges: torch.Tensor, beam_angles: torch.Tensor, pose: torch.Tensor,
                   threshold: float, max_range: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Rule 3: the centre of every gap between consecutive readings differing by more than
    ``threshold`` (m); ranges are capped at ``max_range``. Returns ``xy`` ``[..., B-1, 2]``
    (world frame, m) and ``valid`` ``[..., B-1]``."""
    capped = ranges.clamp(max=max_range)
    ends = endpoints(capped, beam_angles, pose)
    valid = (capped[..., 1:] - capped[..., :-1]).abs() > threshold
    return 0.5 * (ends[..., 1:, :] + ends[..., :-1, :]), valid


def opening_candidates(ranges: torch.Tensor, beam_angles: torch.Tensor, pose: torch.Tensor,
                       threshold: float, max_range: float, max_offset: float = 1.0
                       ) -> tuple[torch.Tensor, torch.Tensor]:
    """Rule 3 with the point placed *in the opening* a gap reveals.

    The paper's gap point (:func:`gap_candidates`) lies half-way between the near and the far
    end point, on the line that grazes the near edge (a door jamb, a box corner): driving to
    it clips that edge. Here the point starts at the near edge ``J`` (the shorter reading's
    end point) and moves towards ``O``, the nearest return on the gap's far side (the other
    jamb of a door), by ``min(|JO| / 2, max_offset)`` m: the centre of a door, or
    ``max_offset`` beside a free-standing edge. With no return on the far side it moves
    ``max_offset`` perpendicular to the near beam, into the gap. Gaps as in
    :func:`gap_candidates` (readings capped at ``max_range``). Returns ``xy`` ``[N, B-1, 2]``
    (world frame, m) and ``valid`` ``[N, B-1]``.
    """
    capped = ranges.clamp(max=max_range)
    ends = endpoints(capped, beam_angles, pose)  # [N, B, 2]
    num_beams = ranges.shape[-1]
    before, after = capped[..., :-1], capped[..., 1:]
    valid = (after - before).abs() > threshold
    near_first = before < after  # the opening lies towards higher beam indices (left)
    jamb = torch.where(near_first[..., None], ends[..., :-1, :], ends[..., 1:, :])
    gap = torch.arange(num_beams - 1)[:, None]
    beam = torch.arange(num_beams)[None, :]
    far_side = torch.where(near_first[..., None], beam > gap, beam <= gap)  # [N, G, B]
    returns = (ranges < max_range - 1e-3)[..., None, :]
    dist = torch.cdist(jamb, ends).masked_fill(~(far_side & returns), torch.inf)
    width, nearest = dist.min(-1)  # [N, G]
    other = torch.gather(ends, -2, nearest[..., None].expand(*nearest.shape, 2))
    bounded = torch.isfinite(width)
    towards = (other - jamb) / torch.where(bounded, width, 1.0)[..., None]
    # unbounded: perpendicular to the near beam, turned towards the far side
    angle = pose[..., 2:3] + torch.where(near_first, beam_angles[:-1], beam_angles[1:])
    side = torch.where(near_first, 1.0, -1.0)
    perpendicular = torch.stack((-side * torch.sin(angle), side * torch.cos(angle)), -1)
    towards = torch.where(bounded[..., None], towards, perpendicular)
    offset = torch.where(bounded, (0.5 * width).clamp(max=max_offset),
                         torch.full_like(width, max_offset))
    return jamb + offset[..., None] * towards, valid


def pull_back(points: torch.Tensor, origin: torch.Tensor, hits: torch.Tensor,
              hits_valid: torch.Tensor, clearance: float,
              fractions: tuple[float, ...] = (1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3)
              ) -> tuple[torch.Tensor, torch.Tensor]:
    """Move candidates back towards the robot until they keep ``clearance`` (m) from every
    return of the scan.

    ``points`` ``[N, M, 2]`` and ``origin`` ``[N, 1, 2]`` (the robot, world frame); ``hits``
    ``[N, B, 2]`` the scan's end points, ``hits_valid`` ``[N, B]`` (real returns). Each point
    goes to the farthest of ``origin + f (point - origin)`` over ``fractions`` (largest
    first) whose nearest return is at least ``clearance`` away. Returns the moved points
    ``[N, M, 2]`` and ``[N, M]`` True where some fraction kept the clearance (the point
    stays where it was otherwise).
    """
    from hmrl.ltp.memory import nearest_distance

    n, m = points.shape[:2]
    if m == 0:
        return points, torch.zeros(n, 0, dtype=torch.bool)
    f = torch.tensor(fractions, dtype=points.dtype)
    offset = points - origin
    placed = origin + f[0] * offset  # the first fraction (1.0: the point itself)
    found = nearest_distance(placed, hits, hits_valid) >= clearance
    robot, index = (~found).nonzero(as_tuple=True)  # only these need moving
    if robot.numel():
        tried = (origin[robot] + f[1:, None] * offset[robot, index][:, None, :])  # [K, F-1, 2]
        ok = nearest_distance(tried, hits[robot], hits_valid[robot]) >= clearance
        first = ok.to(torch.int8).argmax(-1)  # the largest fraction that keeps the clearance
        moved = tried[torch.arange(len(robot)), first]
        some = ok.any(-1)
        placed[robot, index] = torch.where(some[:, None], moved, placed[robot, index])
        found[robot, index] = some
    return torch.where(found[..., None], placed, points), found
