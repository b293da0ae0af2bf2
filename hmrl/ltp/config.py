"""Configuration of LTP extraction, memory, scoring and switching (defaults: paper Table 1)."""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["LTPConfig"]


#: rad per step: the least turn towards the goal that ``stall_goal_turn`` counts as turning
#: (twice the yaw noise of one step: action noise 0.1 rad/s x dt 0.1 s = 0.01 rad)
GOAL_TURN_MIN = 0.02


@dataclass(frozen=True)
class LTPConfig:
    """Angles in rad, distances in m, budgets in control steps. ``enabled``: whether runs use
    LTPs at all (``ltp=none`` / ``ltp=paper`` in Hydra).

    Extraction: ``close_angle``/``close_radius`` (alpha, l_c), ``far_angle``/``far_radius``
    (beta, l_r), ``gap_threshold`` (d), ``gap_target`` (``edge_midpoint``: the paper's
    midpoint of the two end points; ``opening``: in the opening beside the near edge, at
    most ``opening_offset`` m from it, :func:`~hmrl.ltp.candidates.opening_candidates`),
    sliding ``sector_stride`` (beams) and ``depth`` (where
    on the bisector, as a fraction of the sector radius). Memory: ``capacity``,
    ``dedup_radius``, ``reach_radius`` (visited), ``obstacle_clearance`` (removed when a
    return is this close; with ``pull_back`` a new candidate that close is first moved back
    along the line from the robot until it keeps that clearance,
    :func:`~hmrl.ltp.candidates.pull_back`, and dropped only when no point of that line
    does), ``step_budget`` (steps a selected point may take before it counts
    as unreachable), ``freeze_steps`` (> 0: a selected point also counts as unreachable once
    the robot, driving to it, has neither moved ``freeze_distance`` m nor turned
    ``freeze_turn`` rad for that many consecutive steps: the policy does not even try;
    0: off, as the paper). Scoring: ``w1``, ``w2``, ``obstacle_penalty`` (P_o; the paper's value is
    -1) within ``obstacle_radius``; ``top_k`` shown to the operator. Switching: the global goal
    drives when it is within ``direct_distance`` and the scan shows a corridor of half-width
    ``corridor`` free up to it, or whenever it is within ``near_distance``; otherwise the best
    LTP (the goal too when none is stored). ``switch_margin`` > 0 keeps the current LTP until
    another one scores at least that much lower (0: argmin every step, as Algorithm 2).
    ``sight_clearance`` > 0: the LTP that drives is the best ranked of the ``top_k`` whose
    straight line from the robot keeps that many m from every return of the scan (and, with
    ``goal_distance: revealed``, that less half a cell from every cell of the revealed map),
    returns within that distance of the robot itself not counted; the best one when none of
    them does (0: argmin H, as the paper). ``sight_keep`` (with ``sight_clearance``): the
    point in force stays in force while its line keeps the clearance, and while no shown
    point's line does (no switching back and forth as lines open and close).
    ``goal_over_human``: when the goal may drive directly, it does, and a human LTP choice in
    force is dropped (False: a human choice overrides even that).

    Engagement: ``engage`` = ``always`` (Algorithm 2: the best LTP drives whenever the goal
    does not) or ``stalled`` (LTPs drive only after the robot has failed to get
    ``stall_progress`` m closer to the global goal than ever before in this episode for
    ``stall_steps`` consecutive steps; with ``stall_release`` until the robot next gets that
    much nearer than ever, else for the rest of the episode). ``still_steps`` > 0 (stalled
    only): the robot also counts as stalled once it has stayed within ``still_distance`` m of
    one place for that many consecutive steps (turning in place counts as staying), and LTPs
    then drive until the same next new progress (0: off). ``stall_goal_turn`` > 0 (rad;
    stalled only): a step in which the robot turned towards the global goal by more than the
    action noise (``GOAL_TURN_MIN`` rad) while the goal lay more than this angle off its
    heading counts neither towards ``stall_steps`` nor towards ``still_steps`` (the counts
    pause; they are not reset, so a robot circling in place still stalls, half as fast): a
    robot turning round towards a goal behind it, as at the start of an episode, is making
    progress in heading, not stalling (0: off, as before). ``block_distance`` > 0 (stalled
    only): the robot also counts as stalled while the goal is in the field of view and a
    return lies within that many m ahead in the corridor of half-width ``corridor`` towards
    it (driving straight at the goal meets an obstacle that soon), LTPs again driving until
    the next new progress (0: off). The memory is built and shown either way; a human
    choice drives in both.

    Turning in place (:mod:`hmrl.ltp.turning`): ``turn_angle`` > 0: once the robot has stayed
    within ``still_distance`` m of one place for ``turn_steps`` steps while an LTP drives
    that lies more than ``turn_angle`` rad off its heading, ``("ltp", "turn")`` commands a
    turn in place towards it until it is within ``turn_stop`` rad ahead (one turn per
    selected point; the behaviour policy executes it, :class:`~hmrl.ltp.TurnInPlace`);
    0: off, as the paper. ``turn_clearance`` > 0 (needs ``goal_distance: revealed``): no turn
    where the revealed map has a cell that the turn brings into the lidar's view and that may
    be nearer than that many m (:func:`~hmrl.ltp.turning.sweep_is_clear`).

    d_g (Eq. 8): ``goal_distance`` = ``euclidean`` (the paper: straight line to the goal) or
    ``revealed`` (the shortest path on the map the lidar has revealed in this episode,
    :mod:`hmrl.ltp.revealed`): a square grid of side ``map_size`` m and cells of
    ``map_resolution`` m, centred at reset on the midpoint of robot and goal, returns grown by
    ``map_inflation`` m, unseen space free; recomputed every ``map_replan_every`` steps while
    LTPs may drive (straight line before the first time and for goals off the grid).
    """

    enabled: bool = False
    close_angle: float = math.pi / 3
    close_radius: float = 1.5
    far_angle: float = math.pi / 6
    far_radius: float = 2.5
    gap_threshold: float = 1.5
    gap_target: str = "edge_midpoint"
    opening_offset: float = 1.0
    sector_stride: int = 10
    depth: float = 1.0
    capacity: int = 400
    dedup_radius: float = 0.5
    reach_radius: float = 0.5
    obstacle_clearance: float = 0.4
    pull_back: bool = False
    step_budget: int = 80
    freeze_steps: int = 0
    freeze_distance: float = 0.1
    freeze_turn: float = 0.5
    w1: float = 1.3
    w2: float = 0.7
    obstacle_penalty: float = 1.0
    obstacle_radius: float = 1.0
    top_k: int = 10
    direct_distance: float = 3.0
    corridor: float = 0.3
    near_distance: float = 0.0
    switch_margin: float = 0.0
    sight_clearance: float = 0.0
    sight_keep: bool = False
    goal_over_human: bool = True
    engage: str = "always"
    stall_steps: int = 50
    stall_progress: float = 0.2
    stall_release: bool = True
    stall_goal_turn: float = 0.0
    still_steps: int = 0
    still_distance: float = 0.1
    block_distance: float = 0.0
    turn_angle: float = 0.0
    turn_stop: float = 0.3
    turn_steps: int = 5
    turn_clearance: float = 0.0
    goal_distance: str = "euclidean"
    map_size: float = 24.0
    map_resolution: float = 0.2
    map_inflation: float = 0.2
    map_replan_every: int = 5

    def __post_init__(self) -> None:
        positive = ("close_angle", "close_radius", "far_angle", "far_radius", "gap_threshold",
                    "sector_stride", "depth", "capacity", "dedup_radius", "reach_radius",
                    "step_budget", "obstacle_radius", "top_k", "opening_offset", "stall_steps",
                    "stall_progress", "map_size", "map_resolution", "map_replan_every",
                    "freeze_distance", "freeze_turn", "still_distance", "turn_stop",
                    "turn_steps")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"ltp.{name} must be > 0, got {getattr(self, name)}")
        for name in ("obstacle_clearance", "direct_distance", "corridor", "w1", "w2",
                     "near_distance", "switch_margin", "sight_clearance", "map_inflation",
                     "freeze_steps", "still_steps", "stall_goal_turn", "turn_angle",
                     "turn_clearance", "block_distance"):
            if getattr(self, name) < 0:
                raise ValueError(f"ltp.{name} must be >= 0, got {getattr(self, name)}")
        if self.gap_target not in ("edge_midpoint", "opening"):
            raise ValueError(f"ltp.gap_target must be edge_midpoint or opening, got "
                             f"{self.gap_target!r}")
        if self.engage not in ("always", "stalled"):
            raise ValueError(f"ltp.engage must be always or stalled, got {self.engage!r}")
        if self.block_distance > 0 and self.engage != "stalled":
            raise ValueError("ltp.block_distance needs ltp.engage=stalled (with engage=always "
                             "LTPs drive anyway)")
        if self.goal_distance not in ("euclidean", "revealed"):
            raise ValueError(f"ltp.goal_distance must be euclidean or revealed, got "
                             f"{self.goal_distance!r}")
        if self.map_size / self.map_resolution > 1000:
            raise ValueError(f"ltp.map_size / ltp.map_resolution = "
                             f"{self.map_size / self.map_resolution:.0f} cells per side is "
                             f"too many (at most 1000)")
        if self.turn_angle > 0 and not self.turn_stop < self.turn_angle <= math.pi:
            raise ValueError(f"ltp.turn_angle must lie in (ltp.turn_stop, pi] = "
                             f"({self.turn_stop}, pi], got {self.turn_angle}")
        if self.turn_clearance > 0 and self.goal_distance != "revealed":
            raise ValueError("ltp.turn_clearance needs ltp.goal_distance=revealed (the map of "
                             "returns that the check reads)")
        if self.top_k > self.capacity:
            raise ValueError(f"ltp.top_k ({self.top_k}) exceeds ltp.capacity ({self.capacity})")
        if self.close_angle > math.pi or self.far_angle > math.pi:
            raise ValueError("ltp sector angles must not exceed the pi field of view")
