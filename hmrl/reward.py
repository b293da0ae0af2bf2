"""The paper's reward, Eqs. (4)-(5), as pure functions (numpy arrays or torch tensors)."""

from __future__ import annotations

from dataclasses import dataclass

from hmrl.geometry import Array, _xp

__all__ = ["RewardConfig", "navigation_reward", "proximity_penalty"]


@dataclass(frozen=True)
class RewardConfig:
    """Constants of Eq. (4): goal reward r_g, collision reward r_c and the r_f range (m)."""

    goal_reward: float = 100.0
    collision_reward: float = -100.0
    proximity_range: float = 1.0

    def __post_init__(self) -> None:
        if not self.proximity_range > 0:
            raise ValueError(f"reward.proximity_range must be > 0 m, got {self.proximity_range}")


def proximity_penalty(l_min: Array, proximity_range: float = 1.0) -> Array:
    """Eq. (5): ``r_f(x) = 1 - x`` for ``x < 1`` and 0 otherwise (x in metres).

    ``proximity_range`` generalises the paper's 1 m: ``r_f(x) = max(range - x, 0)``.
    """
    return _xp(l_min).clip(proximity_range - l_min, 0.0, None)


def navigation_reward(
    velocity: Array,
    l_min: Array,
    success: Array,
    collision: Array,
    config: RewardConfig = RewardConfig(),
) -> Array:
    """Eq. (4): r_g on success, r_c on collision, else ``(v - |omega| - r_f(l_min)) / 2``.

    ``velocity`` is ``[..., 2]`` = executed (v m/s, omega rad/s); ``l_min`` (m), ``success`` and
    ``collision`` are ``[...]``. Success wins over collision when both hold in the same step,
    following the order of Eq. (4).
    """
    xp = _xp(velocity)
    shaped = 0.5 * (velocity[..., 0] - xp.abs(velocity[..., 1])
                    - proximity_penalty(l_min, config.proximity_range))
    reward = xp.where(collision, config.collision_reward, shaped)
    return xp.where(success, config.goal_reward, reward)

