"""Turning in place towards a local target point that lies to the side or behind.

The policies that hmrl trains on open arenas drive well towards targets ahead, but a robot
standing at a dead end's wall with its LTP 1.5 rad or more to the side *dithers*: it turns
left and right and stays (docs/ltp.md, "Standing still counts as a stall"). A navigation stack
would run a rotate recovery there (ROS ``move_base``'s ``rotate_recovery``); ``ltp.turn_angle``
does the same for LTPs: once the robot has stood within ``still_distance`` of one place for
``turn_steps`` steps while an LTP drives and that point lies more than ``turn_angle`` rad off
its heading, it turns in place towards the point (the shorter way) until the point is within
``turn_stop`` rad ahead, then the policy drives again. One turn per selected point.

A turn sweeps the lidar's 180-degree view over what was behind the robot; the paper's rule
ends the episode as a collision once any return is nearer than 0.35 m, so with
``turn_clearance`` > 0 a turn does not start where the revealed map (the returns seen in the
episode, ``goal_distance: revealed``) has a cell that the sweep brings into view and that may
lie nearer than that (:func:`sweep_is_clear`).

Two parts: :func:`turn_update`, the pure rule (tensors in, tensors out), used by
:class:`~hmrl.ltp.LTPGoal`, which writes the command to ``("ltp", "turn")`` (-1 right, +1
left, 0 none); and :class:`TurnInPlace`, the behaviour-policy wrapper that turns that command
into the action (v = 0, omega = +-w_max, actor space ``(-1, +-1)``). The override is in the
behaviour policy, not in an env transform, so a collector stores the action the env executed.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from tensordict.utils import NestedKey

__all__ = ["TurnInPlace", "sweep_is_clear", "turn_update"]


def turn_update(turning: torch.Tensor, turned: torch.Tensor, bearing: torch.Tensor,
                resting: torch.Tensor, engaged: torch.Tensor, new_target: torch.Tensor, *,
                start_angle: float, stop_angle: float, start_steps: int
                ) -> tuple[torch.Tensor, torch.Tensor]:
    """One step of the turn-in-place rule for ``[N]`` robots.

    ``turning`` (float, -1 / 0 / +1: the turn in progress, +1 = counter-clockwise),
    ``turned`` (bool: this target has had its turn), ``bearing`` (rad, robot frame, of the
    target in force), ``resting`` (steps the robot has stayed in one place), ``engaged``
    (bool: an LTP, not the goal, drives), ``new_target`` (bool: the target changed this step).
    A new target or the goal taking over ends a turn and allows another; a turn ends once
    ``|bearing| < stop_angle``; a turn starts where an LTP drives, its target has had no turn,
    the robot has rested ``start_steps`` steps and ``|bearing| > start_angle``, in the
    direction of the bearing (kept until the end, so a target near +-pi cannot flip it).
    Returns the new ``(turning, turned)``.
    """
    turned = turned & ~new_target & engaged
    turning = torch.where(new_target | ~engaged | (bearing.abs() < stop_angle),
                          torch.zeros_like(turning), turning)
    start = engaged & ~turned & (turning == 0) & (resting >= start_steps) \
        & (bearing.abs() > start_angle)
    turning = torch.where(start, torch.sign(bearing).to(turning.dtype), turning)
    return turning, turned | start


def sweep_is_clear(seen: torch.Tensor, origin: torch.Tensor, resolution: float,
                   pose: torch.Tensor, direction: float, sweep: float, clearance: float) -> bool:
    """Whether turning in place by ``sweep`` rad (``direction`` +1 counter-clockwise, -1
    clockwise) from ``pose`` ``[3]`` (world frame: x, y m, heading rad) brings no seen cell
    into a 180-degree view that may hold a return nearer than ``clearance`` m.

    ``seen`` ``[S, S]`` (bool) is one robot's revealed map with world corner ``origin`` ``[2]``
    and cells of ``resolution`` m (:mod:`hmrl.ltp.revealed`). A cell enters the view when its
    bearing from the robot lies beyond the view's edge (pi/2) by at most ``sweep`` on the side
    turned to; it may hold a return nearer than its centre by up to half a cell diagonal.
    """
    from hmrl.ltp.revealed import grid_cells

    side = seen.shape[-1]
    reach = int(math.ceil(clearance / resolution)) + 1
    rows, cols, _ = grid_cells(pose[None, None, :2], origin[None], resolution, side)
    row, col = int(rows), int(cols)
    r0, c0 = max(0, row - reach), max(0, col - reach)
    window = seen[r0:min(side, row + reach + 1), c0:min(side, col + reach + 1)]
    cells = window.nonzero()
    if not len(cells):
        return True
    centres = origin + (cells.flip(-1) + torch.tensor([c0, r0]) + 0.5).to(origin.dtype) \
        * resolution
    offset = centres - pose[:2]
    near = torch.linalg.vector_norm(offset, dim=-1) - resolution / math.sqrt(2) < clearance
    bearing = torch.atan2(offset[:, 1], offset[:, 0]) - pose[2]
    beyond = torch.remainder(direction * bearing - math.pi / 2, 2 * math.pi)
    entering = (beyond > 0) & (beyond <= sweep)
    return not bool((near & entering).any())


class TurnInPlace(TensorDictModuleBase):
    """Wraps a behaviour policy: where ``turn_key`` (``[N, 1]``, -1 / 0 / +1, written by
    :class:`~hmrl.ltp.LTPGoal` with ``turn_angle > 0``) is non-zero, the action becomes
    ``(-1, turn)`` in actor space (v = 0 m/s, omega = turn * w_max); elsewhere the wrapped
    policy's action is left as it is."""

    def __init__(self, policy: Callable[[TensorDictBase], TensorDictBase],
                 turn_key: NestedKey = ("ltp", "turn"), action_key: NestedKey = "action"
                 ) -> None:
        super().__init__()
        self.policy, self.turn_key, self.action_key = policy, turn_key, action_key
        self.in_keys = [*getattr(policy, "in_keys", ["observation"]), turn_key]
        self.out_keys = list(getattr(policy, "out_keys", [action_key]))
        if hasattr(policy, "spec"):
            self.spec = policy.spec

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        tensordict = self.policy(tensordict)
        turn = tensordict.get(self.turn_key, None)
        if turn is None:
            raise KeyError(f"TurnInPlace: no {self.turn_key!r} in the input; put an LTPGoal "
                           f"with turn_angle > 0 on the env")
        action = tensordict.get(self.action_key)
        if turn.shape != (*action.shape[:-1], 1):
            raise ValueError(f"TurnInPlace: {self.turn_key!r} must have shape "
                             f"{(*action.shape[:-1], 1)}, got {tuple(turn.shape)}")
        if bool((turn != 0).any()):
            spin = torch.cat((-torch.ones_like(turn), turn), -1).to(action.dtype)
            tensordict.set(self.action_key, torch.where(turn != 0, spin, action))
        return tensordict
