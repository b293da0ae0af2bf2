"""H-MCDM action fusion and the schedules of the machine weight w_m, as pure functions.

All actions here are in actor space [-1, 1]^2. Eq. (2) is affine, so fusing in actor space
equals fusing the physical (v, omega): ``f(w a + (1 - w) b) = w f(a) + (1 - w) f(b)``. Human
commands arrive in physical units and are converted with
:func:`hmrl.geometry.velocity_to_action` first.
"""

from __future__ import annotations

import torch

__all__ = ["adaptive_weight", "fuse_actions", "linear_weight"]


def fuse_actions(machine: torch.Tensor, human: torch.Tensor, w_m: torch.Tensor,
                 active: torch.Tensor) -> torch.Tensor:
    """The paper's fusion ``a = w_m a_m + (1 - w_m) a_h`` where the human is active, else a_m.

    ``machine``, ``human``: ``[..., 2]``; ``w_m``: ``[..., 1]`` or scalar in [0, 1];
    ``active``: ``[..., 1]`` bool.
    """
    fused = w_m * machine + (1.0 - w_m) * human
    return torch.where(active, fused, machine)


def linear_weight(frames: int, w_start: float, w_end: float, decay_frames: int) -> float:
    """w_m moving linearly from ``w_start`` to ``w_end`` over ``decay_frames`` env frames."""
    if decay_frames <= 0:
        return w_end
    t = min(max(frames / decay_frames, 0.0), 1.0)
    return w_start + t * (w_end - w_start)


def adaptive_weight(clearance: torch.Tensor, w_low: float, w_high: float,
                    near: float, far: float) -> torch.Tensor:
    """w_m from the surroundings: ``w_low`` (human-leaning) when the nearest obstacle is within
    ``near`` m, ``w_high`` beyond ``far`` m, linear in between (the paper lowers w_m in complex
    surroundings). ``clearance`` ``[..., 1]`` in metres."""
    t = ((clearance - near) / (far - near)).clamp(0.0, 1.0)
    return w_low + t * (w_high - w_low)
