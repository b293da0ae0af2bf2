"""Pure geometry: angles, the paper's action map, kinematics, lidar sectors, clearance.

Every function takes numpy arrays or torch tensors (and returns the same kind), so the env's hot
path runs on cheap numpy arrays while transforms and tests use tensors.

Conventions used everywhere in hmrl:

* lengths in metres, angles in radians, time in seconds;
* the *world frame* is the arena's own frame (x right, y up, yaw counter-clockwise from +x);
  pybullet-internal offsets between arenas never leave :mod:`hmrl.envs.world`;
* the *robot frame* has x forward and y to the left, so a bearing of +pi/2 is the robot's left;
* a pose is ``(x, y, yaw)`` in the world frame; batched arrays put the batch dims first.
"""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np
import torch

__all__ = [
    "action_to_velocity",
    "beam_angles",
    "box_distance",
    "cylinder_distance",
    "goal_polar",
    "mirror_action",
    "mirror_state",
    "sector_minima",
    "unicycle_step",
    "velocity_to_action",
    "wrap_angle",
]

Array = TypeVar("Array", np.ndarray, torch.Tensor)


def _xp(x):
    """The array module of ``x``: torch for tensors, numpy otherwise."""
    return torch if isinstance(x, torch.Tensor) else np


def wrap_angle(angle: Array) -> Array:
    """Wrap angles (rad) to [-pi, pi)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def action_to_velocity(action: Array, v_max: float, w_max: float) -> Array:
    """The paper's Eq. (2): actor output in [-1, 1]^2 -> ``(v, omega)``.

    ``v = v_max (a1 + 1) / 2`` in [0, v_max] m/s (the robot never reverses) and
    ``omega = w_max a2`` in [-w_max, w_max] rad/s. Shape ``[..., 2]`` in and out.
    """
    xp = _xp(action)
    return xp.stack((v_max * (action[..., 0] + 1.0) / 2.0, w_max * action[..., 1]), -1)


def velocity_to_action(velocity: Array, v_max: float, w_max: float) -> Array:
    """Inverse of :func:`action_to_velocity`: ``(v, omega)`` -> actor space [-1, 1]^2."""
    xp = _xp(velocity)
    return xp.stack((2.0 * velocity[..., 0] / v_max - 1.0, velocity[..., 1] / w_max), -1)


def unicycle_step(pose: Array, velocity: Array, dt: float) -> Array:
    """Integrate unicycle kinematics over ``dt`` seconds (midpoint rule).

    ``pose`` is ``[..., 3]`` (x, y, yaw; world frame), ``velocity`` is ``[..., 2]`` (v in m/s,
    omega in rad/s). The midpoint rule is exact for straight lines and for turning in place and
    second-order accurate on arcs. The returned yaw is wrapped to [-pi, pi).
    """
    xp = _xp(pose)
    v, w = velocity[..., 0], velocity[..., 1]
    heading = pose[..., 2] + 0.5 * w * dt
    return xp.stack((pose[..., 0] + v * dt * xp.cos(heading),
                     pose[..., 1] + v * dt * xp.sin(heading),
                     wrap_angle(pose[..., 2] + w * dt)), -1)


def goal_polar(pose: Array, goal_xy: Array) -> Array:
    """Goal in polar robot-frame coordinates: ``[..., 2]`` = (distance m, bearing rad).

    The bearing is the goal direction minus the heading, wrapped to [-pi, pi); positive means
    the goal is to the robot's left.
    """
    xp = _xp(pose)
    dx = goal_xy[..., 0] - pose[..., 0]
    dy = goal_xy[..., 1] - pose[..., 1]
    return xp.stack((xp.hypot(dx, dy), wrap_angle(xp.arctan2(dy, dx) - pose[..., 2])), -1)


def beam_angles(num_beams: int, fov: float = math.pi) -> np.ndarray:
    """Beam directions (rad, robot frame), right to left, at the centres of equal bins.

    With 180 beams over pi, beam i points at ``-pi/2 + (i + 0.5) pi / 180``, so the scan is
    symmetric and every sector of a 20-sector split covers exactly 9 degrees.
    """
    step = fov / num_beams
    return -fov / 2 + (np.arange(num_beams, dtype=np.float64) + 0.5) * step


def sector_minima(ranges: Array, num_sectors: int) -> Array:
    """Reduce ``[..., B]`` ranges to ``[..., num_sectors]`` minima of contiguous beam groups.

    The order is kept (right to left). ``B`` must be a multiple of ``num_sectors``.
    """
    num_beams = ranges.shape[-1]
    if num_beams % num_sectors:
        raise ValueError(f"{num_beams} beams cannot be split into {num_sectors} equal sectors")
    grouped = ranges.reshape(*ranges.shape[:-1], num_sectors, num_beams // num_sectors)
    return _xp(ranges).amin(grouped, -1)


def mirror_state(state: Array, num_sectors: int | None = None) -> Array:
    """The paper's state seen in a mirror through the robot's x axis (left <-> right).

    ``state`` is ``[..., num_sectors + 4]``: sector minima right to left (m), goal distance
    (m), goal bearing (rad, robot frame), last (v m/s, omega rad/s), the order of
    :data:`hmrl.envs.OBSERVATION_KEYS` (``num_sectors`` None: all but the last four entries;
    give it to have the layout checked). The mirror reverses the sectors (the beams are
    symmetric about x, :func:`beam_angles`), negates the bearing and omega, and keeps the
    distances and v. Unicycle motion, the lidar and the reward are symmetric under it, so a
    mirrored transition is one the robot could have had in the mirrored arena.
    """
    if num_sectors is None:
        if state.shape[-1] < 5:
            raise ValueError(f"mirror_state: a state is >= 1 sector + goal distance, bearing, v, "
                             f"omega (>= 5 entries), got {state.shape[-1]}")
        num_sectors = state.shape[-1] - 4
    if num_sectors < 1 or state.shape[-1] != num_sectors + 4:
        raise ValueError(f"mirror_state: a state of {num_sectors} sectors + goal distance, "
                         f"bearing, v, omega has {num_sectors + 4} entries, got "
                         f"{state.shape[-1]}")
    xp = _xp(state)
    sectors, goal_distance, bearing, speed, turn = (
        state[..., :num_sectors], state[..., num_sectors:num_sectors + 1],
        state[..., num_sectors + 1:num_sectors + 2], state[..., num_sectors + 2:num_sectors + 3],
        state[..., num_sectors + 3:])
    return xp.concatenate((xp.flip(sectors, (-1,) if xp is torch else -1), goal_distance,
                           -bearing, speed, -turn), -1)


def mirror_action(action: Array) -> Array:
    """An actor-space action ``[..., 2]`` in the mirror of :func:`mirror_state`: the speed
    part kept, the turn negated (Eq. 2 maps a2 to omega = w_max a2)."""
    if action.shape[-1] != 2:
        raise ValueError(f"mirror_action: an action is (a_v, a_omega), got {action.shape[-1]} "
                         "entries")
    return _xp(action).stack((action[..., 0], -action[..., 1]), -1)


def box_distance(points: Array, boxes: Array) -> Array:
    """Signed distance (m) from points to oriented rectangles (negative inside).

    ``points`` is ``[..., 2]``; ``boxes`` is ``[..., K, 5]`` rows of
    ``(cx, cy, half_x, half_y, yaw)``. Returns ``[..., K]``.
    """
    xp = _xp(points)
    dx = points[..., None, 0] - boxes[..., 0]
    dy = points[..., None, 1] - boxes[..., 1]
    cos, sin = xp.cos(boxes[..., 4]), xp.sin(boxes[..., 4])
    qx = xp.abs(cos * dx + sin * dy) - boxes[..., 2]
    qy = xp.abs(-sin * dx + cos * dy) - boxes[..., 3]
    outside = xp.hypot(xp.clip(qx, 0.0, None), xp.clip(qy, 0.0, None))
    inside = xp.clip(xp.maximum(qx, qy), None, 0.0)
    return outside + inside


def cylinder_distance(points: Array, cylinders: Array) -> Array:
    """Signed distance (m) from points ``[..., 2]`` to discs ``[..., K, 3]`` = (cx, cy, r)."""
    xp = _xp(points)
    return xp.hypot(points[..., None, 0] - cylinders[..., 0],
                    points[..., None, 1] - cylinders[..., 1]) - cylinders[..., 2]
