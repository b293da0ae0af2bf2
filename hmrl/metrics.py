"""Episode metrics of the benchmark suite, as small pure functions (positions in metres,
world frame)."""

from __future__ import annotations

import numpy as np

__all__ = ["circling", "spl", "stick_deflection", "stuck_flags", "times_trapped"]


def stuck_flags(xy: np.ndarray, window: int = 50, min_displacement: float = 0.2) -> np.ndarray:
    """The local-optimum rule per step of a trajectory ``xy`` ``[T + 1, 2]`` (the start, then
    the pose after each step): step t (1-based) is stuck when t >= ``window`` and the robot
    moved less than ``min_displacement`` m between steps t - window and t. Returns ``[T]``
    bools, the flag :class:`~hmrl.envs.LocalOptimumDetector` writes after each step."""
    xy = np.asarray(xy, dtype=np.float64)
    steps = len(xy) - 1
    out = np.zeros(steps, dtype=bool)
    if steps >= window:
        moved = np.linalg.norm(xy[window:] - xy[:-window], axis=-1)
        out[window - 1:] = moved < min_displacement
    return out


def stick_deflection(human_action, active):
    """The human's effort per robot-step: the stick's deflection ``(v_h + |omega_h|) / 2``
    with a_h in actor space ``[..., 2]`` (v_h = 0 at -1, full speed at +1), 0 where the human
    is not ``active`` ``[...]``; works on numpy arrays and tensors alike."""
    v = (human_action[..., 0] + 1.0) / 2.0
    return (v + abs(human_action[..., 1])) / 2.0 * active


def times_trapped(stuck) -> int:
    """How many times an episode got trapped: the number of runs of consecutive stuck steps
    (the paper counts occurrences, not steps)."""
    stuck = np.asarray(stuck, dtype=bool)
    if not stuck.size:
        return 0
    return int(stuck[0]) + int((stuck[1:] & ~stuck[:-1]).sum())


def spl(success: bool, shortest: float, driven: float) -> float:
    """Success weighted by path length (Anderson et al. 2018): ``S l / max(p, l)`` with ``l``
    the shortest collision-free path length and ``p`` the length driven (m)."""
    if not success:
        return 0.0
    return float(shortest / max(driven, shortest)) if shortest > 0 else 1.0


def circling(outcome: str, min_goal_distance: float, near: float = 1.0) -> bool:
    """A timeout that came within ``near`` m of the goal and never reached it (a policy that
    circles the goal until the step limit)."""
    return outcome == "timeout" and min_goal_distance < near
