"""The paper's reward, Eqs. (4)-(5), as pure functions (numpy arrays or torch tensors), and an
optional progress term that is not in the paper (:func:`progress_reward`)."""

from __future__ import annotations

from dataclasses import dataclass

from hmrl.geometry import Array, _xp

__all__ = ["RewardConfig", "navigation_reward", "progress_reward", "proximity_penalty"]

PROGRESS_DISTANCES = ("euclidean", "path")


@dataclass(frozen=True)
class RewardConfig:
    """Constants of Eq. (4): goal reward r_g, collision reward r_c and the r_f range (m).

    Not in the paper (off by default): ``progress_weight`` k (per metre) adds
    ``k (d_t - d_{t+1})`` to the non-terminal reward, the change of the distance to the goal
    over the step (:func:`progress_reward`); ``progress_distance`` measures it in a straight
    line (``euclidean``) or along the arena's free space (``path``: the shortest path through
    cells at least ``progress_clearance`` m from every obstacle, 0.1 m cells, one field per
    episode from the true map: the simulator's training signal, never the policy's input).
    """

    goal_reward: float = 100.0
    collision_reward: float = -100.0
    proximity_range: float = 1.0
    progress_weight: float = 0.0
    progress_distance: str = "euclidean"
    progress_clearance: float = 0.2

    def __post_init__(self) -> None:
        if not self.proximity_range > 0:
            raise ValueError(f"reward.proximity_range must be > 0 m, got {self.proximity_range}")
        if not self.progress_weight >= 0:  # also refuses NaN
            raise ValueError(f"reward.progress_weight must be >= 0 (per m), got "
                             f"{self.progress_weight}")
        if self.progress_distance not in PROGRESS_DISTANCES:
            raise ValueError(f"reward.progress_distance must be one of {PROGRESS_DISTANCES}, "
                             f"got {self.progress_distance!r}")
        if not self.progress_clearance > 0:
            raise ValueError(f"reward.progress_clearance must be > 0 m, got "
                             f"{self.progress_clearance}")


def proximity_penalty(l_min: Array, proximity_range: float = 1.0) -> Array:
    """Eq. (5): ``r_f(x) = 1 - x`` for ``x < 1`` and 0 otherwise (x in metres).

    ``proximity_range`` generalises the paper's 1 m: ``r_f(x) = max(range - x, 0)``.
    """
    return _xp(l_min).clip(proximity_range - l_min, 0.0, None)


def progress_reward(distance_before: Array, distance_after: Array, weight: float) -> Array:
    """``weight (d_before - d_after)``: positive for a step towards the goal (distances in
    m, ``weight`` per m). The difference of the potential ``-weight d`` between two states
    (potential-based shaping, Ng et al. 1999, with discount 1 as in Habitat's PointNav
    reward), so a detour that comes back earns nothing and standing still earns 0. Where
    either distance is not finite (no path from there) it is 0."""
    xp = _xp(distance_before)
    ok = xp.isfinite(distance_before) & xp.isfinite(distance_after)
    return xp.where(ok, weight * (xp.where(ok, distance_before, 0.0)
                                  - xp.where(ok, distance_after, 0.0)), 0.0)


def navigation_reward(
    velocity: Array,
    l_min: Array,
    success: Array,
    collision: Array,
    config: RewardConfig = RewardConfig(),
    progress: Array | None = None,
) -> Array:
    """Eq. (4): r_g on success, r_c on collision, else ``(v - |omega| - r_f(l_min)) / 2``.

    ``velocity`` is ``[..., 2]`` = executed (v m/s, omega rad/s); ``l_min`` (m), ``success`` and
    ``collision`` are ``[...]``. Success wins over collision when both hold in the same step,
    following the order of Eq. (4). ``progress`` ``[...]`` (:func:`progress_reward`, not in the
    paper) is added to the non-terminal case.
    """
    xp = _xp(velocity)
    shaped = 0.5 * (velocity[..., 0] - xp.abs(velocity[..., 1])
                    - proximity_penalty(l_min, config.proximity_range))
    if progress is not None:
        shaped = shaped + progress
    reward = xp.where(collision, config.collision_reward, shaped)
    return xp.where(success, config.goal_reward, reward)

