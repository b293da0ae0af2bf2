"""Local target points (paper Sec. 3.2): candidates from the scan, the SLTP memory, the
heuristic of Eqs. (6)-(8), the :class:`LTPGoal` transform that substitutes the goal, and
:class:`TurnInPlace`, the optional turn towards a point to the side or behind."""

from hmrl.ltp.candidates import (
    endpoints,
    gap_candidates,
    opening_candidates,
    pull_back,
    sector_candidates,
    sector_windows,
)
from hmrl.ltp.config import LTPConfig
from hmrl.ltp.heuristic import goal_blocked, goal_in_sight, ltp_scores, rank_candidates
from hmrl.ltp.memory import LTPMemory, insert_points, within
from hmrl.ltp.transform import LTPGoal, add_ltp
from hmrl.ltp.turning import TurnInPlace, sweep_is_clear, turn_update

__all__ = [
    "LTPConfig",
    "LTPGoal",
    "LTPMemory",
    "TurnInPlace",
    "add_ltp",
    "endpoints",
    "gap_candidates",
    "opening_candidates",
    "goal_blocked",
    "goal_in_sight",
    "insert_points",
    "ltp_scores",
    "pull_back",
    "rank_candidates",
    "sector_candidates",
    "sector_windows",
    "sweep_is_clear",
    "turn_update",
    "within",
]
