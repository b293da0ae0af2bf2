"""Human operators: one interface, a null operator and a simulated stand-in for a person.

Every operator is asked once per control step, never blocks, and answers for all N robots with
``a_h`` in physical units (v in [0, 1] m/s, omega in [-1, 1] rad/s: the paper's joystick
ranges), an ``active`` flag (is the human intervening?) and optionally an LTP choice.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import torch
from tensordict import TensorDictBase

from hmrl.geometry import wrap_angle
from hmrl.planning import collision_slack, cost_to_go, obstacle_distance, rollout

__all__ = [
    "NullOperator",
    "Operator",
    "OperatorCommand",
    "SimulatedOperator",
    "SimulatedOperatorConfig",
    "cost_to_go",
]


@dataclass
class OperatorCommand:
    """``action`` [N, 2] physical (v m/s, omega rad/s); ``active`` [N] bool; ``ltp_choice``
    [N] int64 (-1 = no choice)."""

    action: torch.Tensor
    active: torch.Tensor
    ltp_choice: torch.Tensor


class Operator(Protocol):
    """What the human-input transform talks to."""

    def bind(self, env) -> None:
        """Attach to the base env (a :class:`~hmrl.envs.LidarNavEnv`)."""

    def reset(self, robots: np.ndarray) -> None:
        """Episodes (re)started for these robots."""

    def command(self, tensordict: TensorDictBase, machine_action: torch.Tensor,
                w_m: torch.Tensor) -> OperatorCommand:
        """This step's answer, given the current observation and the machine's action
        (actor space) and weight (both needed only by a compensating operator)."""


class NullOperator:
    """Nobody there: never active."""

    def bind(self, env) -> None:
        pass

    def reset(self, robots: np.ndarray) -> None:
        pass

    def command(self, tensordict, machine_action, w_m) -> OperatorCommand:
        n = machine_action.shape[0]
        return OperatorCommand(torch.zeros(n, 2), torch.zeros(n, dtype=torch.bool),
                               torch.full((n,), -1, dtype=torch.int64))


def _nearest_finite(field: np.ndarray, r: int, c: int, k: int) -> tuple[int, int]:
    """The finite cell of ``field`` closest to (r, c) within ``k`` cells; (r, c) if none."""
    r0, r1 = max(0, r - k), min(field.shape[0], r + k + 1)
    c0, c1 = max(0, c - k), min(field.shape[1], c + k + 1)
    rows, cols = np.mgrid[r0:r1, c0:c1]
    gap = np.where(np.isfinite(field[r0:r1, c0:c1]), np.hypot(rows - r, cols - c), np.inf)
    if not np.isfinite(gap).any():
        return r, c
    j = int(np.argmin(gap))
    return int(rows.flat[j]), int(cols.flat[j])


@dataclass(frozen=True)
class SimulatedOperatorConfig:
    """A stand-in for a person: plans on a map, follows the plan, and is only human.

    ``map``: ``true`` (privileged: the real obstacles) or ``sensor`` (only what the lidar has
    shown so far; unknown space is assumed free). Human factors: ``reaction_steps`` of delay,
    Gaussian ``command_noise`` on (v, omega), voluntary intervention bouts (start with
    ``bout_probability`` per step, last ``bout_steps`` steps), an answer to the stagnation
    alert with ``alert_response`` probability, and ``compensation``: ``none`` (drive as if
    alone) or ``full`` (command ``(a_target - w_m a_m) / (1 - w_m)`` so that the blend is the
    operator's target). ``safety_distance`` > 0 adds what a person watching the scan does
    anyway: slow down when the front cone (+-45 deg) is closer than it (full stop at
    ``stop_distance``) and steer away from the nearest return within it (m, robot frame).
    ``safety_median``: the safety layer reads the scan through a running median over this
    many neighbouring beams (odd; 1: the raw scan). The lidar's range noise (std 0.1 m,
    clipped at 0.2 m) makes the raw minimum over the cone's 90 beams fall up to 0.2 m short of
    the nearest wall, so the raw layer stops a robot whose way is clear, and its steer-away
    can cancel the plan's turn (a stopped robot, which the action noise creeps forward); a
    person watching the scan sees the wall, not its noisiest beam.
    ``stop_turn``: what the safety layer does with the plan's turn once it has stopped the
    robot (nearest return closer than ``stop_distance``): ``add`` (the plan's turn plus a
    full turn away from the return: when the plan turns towards the return the two cancel,
    and the robot stands still while the action noise, clipped at v >= 0, creeps it into the
    obstacle) or ``away`` (a full turn away from the return alone, until the way is clear).
    ``clearance_cost`` > 0 makes paths keep their distance: a cell closer to an obstacle than
    ``comfort_distance`` (m) costs up to ``1 + clearance_cost`` per metre (people do not
    brush walls; shortest paths do). ``ltp_guidance``: every ``ltp_decision_every`` steps the
    operator looks at the numbered LTP list and presses the number of the candidate with the
    lowest cost-to-go to the goal on its ``map`` (``true``: privileged, the real map;
    ``sensor``: only what the lidar has revealed this episode, unseen space free, as a person
    at the console sees it) when it is not the one being driven to; with ``ltp_error_rate``
    it presses a random shown number instead. ``ltp_when``: ``always`` (it looks whenever
    LTPs are shown), ``stalled`` (only while LTPs may drive, ``("ltp", "armed")``: a person
    who steps in when the robot is stuck and leaves a robot that makes progress alone) or
    ``alert`` (only while the console's stagnation alert is raised, ``("human", "alert")``:
    the robot has moved less than 0.2 m in the alert window; a person who watches another
    screen until the console calls, as in the paper's H-MCDM).
    ``ltp_margin`` (m): while an LTP drives, press only when its cost-to-go exceeds the best
    shown one's by more than this (0: whenever they differ): a person who accepts the
    system's target unless it is clearly worse. ``ltp_sight``: rank only the shown points
    whose straight line from the robot passed the LTP stage's line test (``("ltp",
    "in_sight")``, ``ltp.sight_clearance``; all shown ones when none did): a person who does
    not send the robot at a point behind a wall. ``ltp_rank``: ``goal`` (a point's
    cost-to-go to the goal) or ``route`` (the straight-line distance from the robot to the
    point plus its cost-to-go: the length of the way through it; the margin then compares
    routes): a person who weighs the detour to a point, not only where it leads.
    ``takeover_budget``: the largest share of
    robot-steps (counted from ``bind``, over all robots and episodes) in which the operator
    may be in control; past it, the robots that would take over wait (1: no limit).
    ``budget_order``: who gets the budget when it binds: ``rotate`` (the default: the first
    place moves on by one robot each step, so the help is spread over the robots) or
    ``index`` (robot 0 first, always: a few robots get all the help; the hmcdm_100k results
    before 2026-12-17 used it).
    ``lapse_probability``: per engaged step, the chance that attention lapses for
    ``lapse_steps`` (low, high) steps, during which the stick stays where it was (the command
    in force when the lapse began; people glance away, and keep their hand still).
    ``doubt_quantile`` > 0: a bout also starts when the policy is unsure, i.e. when the
    ``("policy", "doubt")`` the behaviour policy writes (:mod:`hmrl.training.doubt`,
    ``doubt_signal``: the twin critics' ``disagreement`` or a ``low_q``) exceeds that
    quantile of the last ``doubt_window`` robot-steps' doubts (a threshold that follows the
    critics as they learn, as Thrifty-DAgger sets its thresholds from recent data), once
    ``doubt_warmup`` doubts have been seen (0: off).
    ``danger_distance`` > 0 (m): a bout also starts when the scan's nearest return is closer
    than this: a person watching the robot head for a wall steps in (the takeover trigger of
    HACO-style human-in-the-loop learning; 0: off).
    ``pursuit``: how the plan is followed. ``chord`` (pure pursuit of the point ``lookahead``
    metres down the plan, at ``cruise_speed``: cuts corners, e.g. a door jamb after a turn
    out of a corridor) or ``sight`` (the farthest point of the plan within ``lookahead``
    whose straight line from the robot keeps the clearance the plan itself keeps up to it,
    capped at ``pursuit_clearance`` m, on the operator's map; the speed capped so that the
    pursuit arc needs at most ``w_max``: a driver who lines up before a door and slows for
    tight turns). ``slow_clearance`` > 0 (m, ``sight`` only): below this clearance of the
    robot's cell on the map the speed falls linearly, to a quarter at ``inflation``: a
    driver who creeps through a doorway, where the reaction delay's drift costs most
    (0: off).
    ``squeeze_inflation`` > 0 (m): when no cell within 1 m of the robot has a way to the
    goal at ``inflation`` (a door that looks too narrow on a noisy map), plan again at this
    smaller inflation instead of heading straight for the goal (0: off).
    ``map_update`` (``map: sensor``): ``hits`` (every return marks its cell an obstacle for
    good: with the lidar's range noise a wall grows by up to the noise clip towards where it
    was seen from, and narrow doors close on the map at larger inflations) or ``occupancy``
    (an occupancy grid: each return counts +1 for its cell, each cell a beam passes
    through within ``carve_range`` m of the robot and more than ``carve_margin`` m short
    of its return -1, the evidence held to +-5, and a cell is
    an obstacle while its evidence is positive: what mapping tools such as gmapping show a
    person in RViz; noisy short returns in front of a wall are carved away by the longer
    ones). ``join_distance`` > 0 (m): neighbouring returns closer than this are one surface,
    and the cells between them are marked too (a wall seen at a grazing angle is a line,
    not a dotted one with holes a plan slips through); keep it below twice the collision
    range, so that only openings the robot cannot pass are closed (0: off).
    """

    map: str = "true"
    resolution: float = 0.1
    inflation: float = 0.5
    lookahead: float = 0.8
    cruise_speed: float = 0.8
    reaction_steps: int = 2
    command_noise: float = 0.05
    bout_probability: float = 0.02
    bout_steps: tuple[int, int] = (20, 80)
    alert_response: float = 0.8
    compensation: str = "none"
    replan_every: int = 10
    safety_distance: float = 0.0
    stop_distance: float = 0.45
    clearance_cost: float = 0.0
    comfort_distance: float = 1.0
    ltp_guidance: bool = False
    ltp_decision_every: int = 10
    ltp_error_rate: float = 0.0
    ltp_when: str = "always"
    ltp_margin: float = 0.0
    ltp_sight: bool = False
    ltp_rank: str = "goal"
    takeover_budget: float = 1.0
    budget_order: str = "rotate"
    lapse_probability: float = 0.0
    lapse_steps: tuple[int, int] = (5, 20)
    doubt_quantile: float = 0.0
    doubt_signal: str = "disagreement"
    doubt_window: int = 5000
    doubt_warmup: int = 1000
    danger_distance: float = 0.0
    pursuit: str = "chord"
    pursuit_clearance: float = 0.4
    map_update: str = "hits"
    carve_range: float = 5.0
    carve_margin: float = 0.0
    join_distance: float = 0.0
    slow_clearance: float = 0.0
    squeeze_inflation: float = 0.0
    guard_steps: int = 0
    guard_margin: float = 0.0
    guard_speeds: int = 6
    guard_turns: int = 11
    guard_creep: float = 0.0
    safety_median: int = 1
    stop_turn: str = "add"

    def __post_init__(self) -> None:
        if not isinstance(self.guard_steps, int) or self.guard_steps < 0:
            raise ValueError(f"guard_steps must be an int >= 0 (0: off), got {self.guard_steps!r}")
        if not isinstance(self.safety_median, int) or self.safety_median < 1 \
                or self.safety_median % 2 == 0:
            raise ValueError(f"safety_median must be an odd int >= 1 (1: raw scan), got "
                             f"{self.safety_median!r}")
        if self.stop_turn not in ("add", "away"):
            raise ValueError(f"stop_turn must be add or away, got {self.stop_turn!r}")
        if self.guard_creep < 0:
            raise ValueError(f"guard_creep must be >= 0 m/s, got {self.guard_creep}")
        if self.guard_speeds < 2 or self.guard_turns < 3:
            raise ValueError("guard_speeds must be >= 2 and guard_turns >= 3, got "
                             f"{self.guard_speeds}, {self.guard_turns}")
        if self.pursuit not in ("chord", "sight"):
            raise ValueError(f"pursuit must be chord or sight, got {self.pursuit!r}")
        if self.map_update not in ("hits", "occupancy"):
            raise ValueError(f"map_update must be hits or occupancy, got {self.map_update!r}")
        if not 0 <= self.squeeze_inflation < self.inflation:
            raise ValueError("squeeze_inflation must be in [0, inflation) (0: off), got "
                             f"{self.squeeze_inflation}")
        if self.slow_clearance < 0:
            raise ValueError(f"slow_clearance must be >= 0 m (0: off), got {self.slow_clearance}")
        if self.join_distance < 0:
            raise ValueError(f"join_distance must be >= 0 m (0: off), got {self.join_distance}")
        if self.carve_margin < 0:
            raise ValueError(f"carve_margin must be >= 0 m, got {self.carve_margin}")
        if self.carve_range <= 0:
            raise ValueError(f"carve_range must be > 0 m, got {self.carve_range}")
        if self.pursuit_clearance <= 0:
            raise ValueError(f"pursuit_clearance must be > 0 m, got {self.pursuit_clearance}")
        if self.budget_order not in ("index", "rotate"):
            raise ValueError(f"budget_order must be index or rotate, got {self.budget_order!r}")
        if not 0.0 <= self.doubt_quantile < 1.0:
            raise ValueError(f"doubt_quantile must be in [0, 1) (0: off), "
                             f"got {self.doubt_quantile}")
        if self.doubt_signal not in ("disagreement", "low_q"):
            raise ValueError(f"doubt_signal must be disagreement or low_q, "
                             f"got {self.doubt_signal!r}")
        if not 1 <= self.doubt_warmup <= self.doubt_window:
            raise ValueError("doubt_warmup and doubt_window must satisfy 1 <= doubt_warmup <= "
                             f"doubt_window, got {self.doubt_warmup}, {self.doubt_window}")
        if self.map not in ("true", "sensor"):
            raise ValueError(f"operator map must be 'true' or 'sensor', got {self.map!r}")
        if self.ltp_when not in ("always", "stalled", "alert"):
            raise ValueError(f"ltp_when must be 'always', 'stalled' or 'alert', got "
                             f"{self.ltp_when!r}")
        if self.ltp_rank not in ("goal", "route"):
            raise ValueError(f"ltp_rank must be 'goal' or 'route', got {self.ltp_rank!r}")
        if self.compensation not in ("none", "full"):
            raise ValueError(f"compensation must be 'none' or 'full', got {self.compensation!r}")
        if self.ltp_decision_every < 1:
            raise ValueError("ltp_decision_every must be >= 1 step")
        if not 0.0 <= self.takeover_budget <= 1.0:
            raise ValueError(f"takeover_budget must be in [0, 1], got {self.takeover_budget}")
        if self.ltp_margin < 0:
            raise ValueError(f"ltp_margin must be >= 0 m, got {self.ltp_margin}")
        if not 1 <= self.lapse_steps[0] <= self.lapse_steps[1]:
            raise ValueError(f"lapse_steps must be (low, high) with 1 <= low <= high, "
                             f"got {self.lapse_steps}")
        for name in ("bout_probability", "alert_response", "ltp_error_rate",
                     "lapse_probability"):
            if not 0 <= getattr(self, name) <= 1:
                raise ValueError(f"{name} must be in [0, 1]")
        if self.reaction_steps < 0 or self.resolution <= 0 or self.lookahead <= 0:
            raise ValueError("reaction_steps >= 0, resolution > 0 and lookahead > 0 required")
        if self.danger_distance < 0:
            raise ValueError(f"danger_distance must be >= 0 m (0: off), got {self.danger_distance}")
        if self.safety_distance < 0 or (self.safety_distance > 0
                                        and not 0 < self.stop_distance < self.safety_distance):
            raise ValueError("safety_distance >= 0, and 0 < stop_distance < safety_distance "
                             f"when it is on; got {self.safety_distance}, {self.stop_distance}")
        lo, hi = self.bout_steps
        if not 1 <= lo <= hi:
            raise ValueError(f"bout_steps must be (low, high) with 1 <= low <= high, "
                             f"got {self.bout_steps}")


class SimulatedOperator:
    """Plan (cost-to-go on a grid), pure pursuit, and the human factors of the config.

    ``full_time``: the operator drives every step (the Human strategy) instead of in bouts.
    A bout starts with ``reaction_steps`` of perception before the first command takes
    effect; plans and commands are computed only for robots in a bout (the sensor map is
    updated every step: the operator watches the screen all the time).
    """

    def __init__(self, config: SimulatedOperatorConfig | None = None, seed: int = 0,
                 full_time: bool = False) -> None:
        self.config = config or SimulatedOperatorConfig()
        self.rng = np.random.default_rng(seed)
        self.full_time = full_time

    # ---------------------------------------------------------------- lifecycle
    def bind(self, env) -> None:
        self.env = env
        self._beam_angles = env.beam_angles
        n = env.num_robots
        self._fields: list[np.ndarray | None] = [None] * n
        self._true_fields: list[np.ndarray | None] = [None] * n  # LTP guidance
        self._true_obstacles: list[np.ndarray | None] = [None] * n  # guard, true map
        self._grids: list[tuple[np.ndarray, tuple[float, float]] | None] = [None] * n
        self._clearances: list[np.ndarray | None] = [None] * n  # m, of the plan's map
        self._hits: list[np.ndarray | None] = [None] * n  # obstacle cells (sensor map)
        self._evidence: list[np.ndarray | None] = [None] * n  # occupancy evidence (sensor map)
        self._bout = np.zeros(n, dtype=np.int64)  # steps left in the current bout
        self._elapsed = np.zeros(n, dtype=np.int64)  # steps since the bout started
        self._queue = np.zeros((n, self.config.reaction_steps + 1, 2))
        self._since_plan = np.zeros(n, dtype=np.int64)
        self._stale = np.zeros(n, dtype=bool)
        self._budget = np.zeros(2, dtype=np.int64)  # robot-steps seen, robot-steps in control
        self._lapse = np.zeros(n, dtype=np.int64)  # steps left in an attention lapse
        self._held = np.zeros((n, 2))  # the command the stick is held at during a lapse
        self._doubts = np.zeros(self.config.doubt_window)  # recent doubts (a ring)
        self._doubts_seen = np.zeros((), dtype=np.int64)

    def reset(self, robots: np.ndarray) -> None:
        """New episodes: forget the plan (made when the operator first engages) and, for the
        sensor map, everything seen."""
        for i in robots:
            self._fields[int(i)] = None
            self._true_fields[int(i)] = None
            self._true_obstacles[int(i)] = None
            if self.config.map == "sensor":
                self._grids[int(i)] = self._grid_of(int(i), fresh=True)
        self._bout[robots] = 0
        self._elapsed[robots] = 0
        self._queue[robots] = 0.0
        self._lapse[robots] = 0

    _STATE = ("_fields", "_true_fields", "_grids", "_clearances", "_hits", "_evidence",
              "_bout", "_elapsed", "_queue",
              "_since_plan", "_stale", "_budget", "_doubts", "_doubts_seen", "_lapse", "_held")

    def state_dict(self) -> dict:
        """RNG and per-robot state (plans, maps seen, bouts, reaction queue), for checkpoints;
        plain numpy data."""
        state = {"rng": self.rng.bit_generator.state}
        if hasattr(self, "env"):
            state.update({k: copy.deepcopy(getattr(self, k)) for k in self._STATE})
        return state

    def load_state_dict(self, state: dict) -> None:
        self.rng.bit_generator.state = state["rng"]
        if hasattr(self, "env"):  # a cache of the true map, rebuilt for the restored episodes
            self._true_obstacles = [None] * self.env.num_robots
        for k in self._STATE:
            if k in state:
                setattr(self, k, copy.deepcopy(state[k]))

    # ---------------------------------------------------------------- planning
    def _grid_of(self, i: int, fresh: bool) -> tuple[np.ndarray, tuple[float, float]]:
        """Boolean free grid (obstacles inflated) and its origin (world frame) for robot i."""
        clearance, origin = self._clearance_of(i, fresh)
        return clearance > self.config.inflation, origin

    def _clearance_of(self, i: int, fresh: bool) -> tuple[np.ndarray, tuple[float, float]]:
        """Distance (m) from each cell to the nearest obstacle on the operator's map,
        saturated at ``comfort_distance``, and the grid's origin (world frame)."""
        cfg = self.config
        up_to = max(cfg.comfort_distance, cfg.inflation + cfg.resolution)
        if cfg.map == "true":
            clearance, origin = self._true_clearance(i)
            return np.minimum(clearance, up_to), origin
        xmin, ymin, xmax, ymax = self.env.scenarios[i].arena.bounds
        if fresh or self._hits[i] is None:  # nothing seen yet: all free
            shape = (int(math.ceil((ymax - ymin) / cfg.resolution)),
                     int(math.ceil((xmax - xmin) / cfg.resolution)))
            self._hits[i] = np.zeros(shape, bool)
            if cfg.map_update == "occupancy":
                self._evidence[i] = np.zeros(shape, np.float32)
        return obstacle_distance(self._hits[i], cfg.resolution, up_to), (xmin, ymin)

    def _true_clearance(self, i: int) -> tuple[np.ndarray, tuple[float, float]]:
        """Exact distance (m) from every grid cell centre to the real obstacles, and the
        grid's origin (world frame)."""
        res = self.config.resolution
        arena = self.env.scenarios[i].arena
        xmin, ymin, xmax, ymax = arena.bounds
        ys = ymin + (np.arange(int(math.ceil((ymax - ymin) / res))) + 0.5) * res
        xs = xmin + (np.arange(int(math.ceil((xmax - xmin) / res))) + 0.5) * res
        return arena.clearance(np.stack(np.meshgrid(xs, ys), axis=-1)), (xmin, ymin)

    def _plan(self, i: int, fresh: bool = False, pose: np.ndarray | None = None) -> None:
        cfg = self.config
        clearance, origin = self._clearance_of(i, fresh)
        self._fields[i] = self._field(i, clearance, origin, cfg.inflation)
        if cfg.squeeze_inflation > 0 and pose is not None:
            field = self._fields[i]
            r, c = self._cell(pose[:2], origin, field.shape)
            k = int(math.ceil(1.0 / cfg.resolution))
            if not np.isfinite(field[_nearest_finite(field, r, c, k)]):  # no way at all
                self._fields[i] = self._field(i, clearance, origin, cfg.squeeze_inflation)
        self._clearances[i] = clearance
        self._since_plan[i] = 0
        self._stale[i] = False

    def _field(self, i: int, clearance: np.ndarray, origin, inflation: float) -> np.ndarray:
        """Cost-to-go (m, clearance-weighted) to robot i's goal through the cells farther
        than ``inflation`` from obstacles; sets the free grid used by the pursuit."""
        cfg = self.config
        free = clearance > inflation
        self._grids[i] = (free, origin)
        cost = None
        if cfg.clearance_cost > 0 and cfg.comfort_distance > inflation:
            closeness = np.clip((cfg.comfort_distance - clearance)
                                / (cfg.comfort_distance - inflation), 0.0, 1.0)
            cost = 1.0 + cfg.clearance_cost * closeness
        goal = self._cell(np.asarray(self.env.scenarios[i].goal), origin, free.shape)
        return cost_to_go(free, goal, cfg.resolution, cost)

    def _cell(self, xy, origin, shape) -> tuple[int, int]:
        r = int((xy[1] - origin[1]) / self.config.resolution)
        c = int((xy[0] - origin[0]) / self.config.resolution)
        return min(max(r, 0), shape[0] - 1), min(max(c, 0), shape[1] - 1)

    def _returns(self, pose: np.ndarray, ranges: np.ndarray, hit: np.ndarray) -> np.ndarray:
        """World points ``[M, 2]`` of this scan's returns, and with ``join_distance`` the
        points every half cell between neighbouring returns closer than it."""
        angles = pose[2] + self._beam_angles[hit]
        points = pose[:2] + ranges[hit, None] * np.stack((np.cos(angles), np.sin(angles)), -1)
        join = self.config.join_distance
        if join <= 0 or len(points) < 2:
            return points
        a, b = points[:-1], points[1:]
        near = (np.flatnonzero(hit)[1:] - np.flatnonzero(hit)[:-1] == 1) \
            & (np.hypot(*(b - a).T) < join)
        if not near.any():
            return points
        t = np.arange(1, int(math.ceil(join / (0.5 * self.config.resolution))))[None, :, None] \
            * (0.5 * self.config.resolution)
        a, b = a[near], b[near]
        length = np.hypot(*(b - a).T)[:, None, None]
        between = a[:, None] + np.minimum(t, length) / np.maximum(length, 1e-9) * (b - a)[:, None]
        return np.concatenate((points, between.reshape(-1, 2)))

    def _reveal(self, i: int, pose: np.ndarray, ranges: np.ndarray) -> bool:
        """Record the scan in the sensor map; True if an obstacle cell appeared (or, for the
        occupancy grid, disappeared)."""
        if self.config.map_update == "occupancy":
            return self._reveal_occupancy(i, pose, ranges)
        hits = self._hits[i]
        _, origin = self._grids[i]
        hit = ranges < self.env.config.lidar.max_range - 1e-3
        if not hit.any():
            return False
        x, y = self._returns(pose, ranges, hit).T
        res = self.config.resolution
        rows = np.clip(((y - origin[1]) / res).astype(int), 0, hits.shape[0] - 1)
        cols = np.clip(((x - origin[0]) / res).astype(int), 0, hits.shape[1] - 1)
        new = not hits[rows, cols].all()
        hits[rows, cols] = True
        return new

    def _reveal_occupancy(self, i: int, pose: np.ndarray, ranges: np.ndarray) -> bool:
        """The occupancy-grid update of ``map_update: occupancy`` (one scan, world frame)."""
        cfg = self.config
        hits, evidence = self._hits[i], self._evidence[i]
        _, origin = self._grids[i]
        res, max_range = cfg.resolution, self.env.config.lidar.max_range
        hit = ranges < max_range - 1e-3
        angles = pose[2] + self._beam_angles
        cos, sin = np.cos(angles), np.sin(angles)
        # cells passed through: one sample per cell length along each beam, short of the return
        along = np.arange(0.5 * res, cfg.carve_range, res)
        reach = np.where(hit, ranges - cfg.carve_margin, max_range)
        beam, k = np.nonzero(along[None, :] < reach[:, None])
        rows = np.floor((pose[1] + along[k] * sin[beam] - origin[1]) / res).astype(np.int64)
        cols = np.floor((pose[0] + along[k] * cos[beam] - origin[0]) / res).astype(np.int64)
        inside = (rows >= 0) & (rows < hits.shape[0]) & (cols >= 0) & (cols < hits.shape[1])
        passed = rows[inside] * hits.shape[1] + cols[inside]
        x, y = self._returns(pose, ranges, hit).T
        rows = np.clip(((y - origin[1]) / res).astype(int), 0, hits.shape[0] - 1)
        cols = np.clip(((x - origin[0]) / res).astype(int), 0, hits.shape[1] - 1)
        returned = rows * hits.shape[1] + cols
        flat = evidence.reshape(-1)
        delta = (np.bincount(returned, minlength=flat.size)
                 - np.bincount(passed, minlength=flat.size))
        touched = np.flatnonzero(delta)
        flat[touched] = np.clip(flat[touched] + delta[touched], -5.0, 5.0)
        occupied = flat[touched] > 0
        cells = hits.reshape(-1)
        changed = bool((cells[touched] != occupied).any())
        cells[touched] = occupied
        return changed

    def target_velocity(self, i: int, pose: np.ndarray,
                        ranges: np.ndarray | None = None) -> np.ndarray:
        """Pure pursuit along the cost-to-go descent, then the safety layer on ``ranges``
        (lidar, m): (v m/s, omega rad/s) for robot i."""
        v, omega = self._pursuit(i, pose)
        if ranges is not None and self.config.safety_distance > 0:
            v, omega = self._keep_clear(v, omega, ranges)
        robot = self.env.config.robot
        command = np.array([min(max(v, 0.0), robot.v_max),
                            float(np.clip(omega, -robot.w_max, robot.w_max))])
        if self.config.guard_steps > 0:
            command = self._guard(i, pose, command)
        return command

    def _guard(self, i: int, pose: np.ndarray, command: np.ndarray) -> np.ndarray:
        """The velocity guard of ``guard_steps`` (see the config): ``command`` (v m/s, omega
        rad/s) if its rollout keeps ``guard_margin`` of slack to the collision rule, else the
        nearest admissible sample, else the sample that keeps it longest."""
        cfg, robot = self.config, self.env.config.robot
        speeds = np.linspace(0.0, robot.v_max, cfg.guard_speeds)
        turns = np.linspace(-robot.w_max, robot.w_max, cfg.guard_turns)
        samples = np.stack(np.meshgrid(speeds, turns, indexing="ij"), -1).reshape(-1, 2)
        candidates = np.concatenate((command[None], samples))
        prefix = self._under_way(i)
        reach = (len(prefix) + cfg.guard_steps) * robot.dt * robot.v_max \
            + self.env.config.termination.collision_range + cfg.guard_margin
        points = self._obstacle_points(i, pose[:2], reach)
        creep = np.array([cfg.guard_creep, -np.inf])  # the speed floor of the rollout
        poses = rollout(pose, np.maximum(prefix, creep), np.maximum(candidates, creep),
                        cfg.guard_steps, robot.dt)
        slack = collision_slack(poses, points, self.env.config.termination.collision_range,
                                robot.radius)  # [A, guard_steps]
        short = slack < cfg.guard_margin
        admissible = ~short.any(-1)
        if admissible[0]:
            return command
        if not admissible.any():  # the longest way before the rule breaks, then the most room
            safe_steps = np.where(short.any(-1), short.argmax(-1), cfg.guard_steps)
            best = np.flatnonzero(safe_steps == safe_steps.max())
            return candidates[int(best[np.argmax(slack[best, -1])])]
        gap = ((candidates[:, 0] - command[0]) / robot.v_max) ** 2 \
            + ((candidates[:, 1] - command[1]) / robot.w_max) ** 2
        return candidates[int(np.argmin(np.where(admissible, gap, np.inf)))]

    def _under_way(self, i: int) -> np.ndarray:
        """Commands robot i will execute before the one decided now, oldest first ``[P, 2]``
        (v m/s, omega rad/s): the env's latency queue, then the operator's own reaction queue
        (its decisions not yet sent; :meth:`command` has moved it on by this step)."""
        pending = getattr(self.env, "pending_commands", None)
        env_queue = np.zeros((0, 2)) if pending is None else pending[i]
        return np.concatenate((env_queue, self._queue[i, :-1]))

    def _obstacle_points(self, i: int, xy: np.ndarray, reach: float) -> np.ndarray:
        """Centres (world frame, m) ``[M, 2]`` of the obstacle cells of robot i's map within
        ``reach`` m of ``xy`` (a square window): the sensor map's occupied cells, or with
        ``map: true`` the cells whose centre lies within half a cell diagonal of an obstacle."""
        cfg, res = self.config, self.config.resolution
        if cfg.map == "sensor":
            grid = self._hits[i]
        else:
            if self._true_obstacles[i] is None:
                clearance, _ = self._true_clearance(i)
                self._true_obstacles[i] = clearance <= 0.5 * math.sqrt(2.0) * res
            grid = self._true_obstacles[i]
        xmin, ymin = self.env.scenarios[i].arena.bounds[:2]
        k = int(math.ceil(reach / res)) + 1
        r, c = int((xy[1] - ymin) / res), int((xy[0] - xmin) / res)
        r0, c0 = max(0, r - k), max(0, c - k)
        rows, cols = np.nonzero(grid[r0:r + k + 1, c0:c + k + 1])
        return np.stack((xmin + (cols + c0 + 0.5) * res, ymin + (rows + r0 + 0.5) * res), -1)

    def _keep_clear(self, v: float, omega: float, ranges: np.ndarray) -> tuple[float, float]:
        """Slow down for, and turn away from, returns in the front cone (robot frame), on the
        scan through the ``safety_median`` filter."""
        cfg = self.config
        if cfg.safety_median > 1:
            from scipy.ndimage import median_filter

            ranges = median_filter(ranges, size=cfg.safety_median, mode="nearest")
        front = np.abs(self._beam_angles) <= math.pi / 4
        k = int(np.argmin(np.where(front, ranges, np.inf)))
        nearest, bearing = float(ranges[k]), float(self._beam_angles[k])
        if nearest >= cfg.safety_distance:
            return v, omega
        closeness = (cfg.safety_distance - nearest) / (cfg.safety_distance - cfg.stop_distance)
        v *= max(0.0, 1.0 - closeness)
        # steer away from the nearest return; dead ahead: keep the plan's turn direction
        away = -math.copysign(1.0, bearing) if abs(bearing) > 0.05 else math.copysign(1.0, omega)
        w_max = self.env.config.robot.w_max
        if cfg.stop_turn == "away" and closeness >= 1.0:  # stopped: turn away, nothing else
            return v, away * w_max
        omega = omega + away * w_max * min(1.0, closeness)
        return v, omega

    def _pursuit(self, i: int, pose: np.ndarray) -> tuple[float, float]:
        cfg = self.config
        field, (free, origin) = self._fields[i], self._grids[i]
        here = self._cell(pose[:2], origin, free.shape)
        r, c = here
        if not np.isfinite(field[r, c]):
            # inside an inflated obstacle: head for the best free cell close by first
            r, c = _nearest_finite(field, r, c, int(math.ceil(1.0 / cfg.resolution)))
        path = [(r, c)]
        for _ in range(max(1, int(cfg.lookahead / cfg.resolution))):  # downhill
            best = (field[r, c], r, c)
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    rr, cc = r + dr, c + dc
                    if 0 <= rr < field.shape[0] and 0 <= cc < field.shape[1] \
                            and field[rr, cc] < best[0]:
                        best = (field[rr, cc], rr, cc)
            if best[1:] == (r, c):
                break
            r, c = best[1:]
            path.append((r, c))
        if cfg.pursuit == "sight" and len(path) > 1:
            r, c = self._in_sight(i, pose, path)
        target = (origin[0] + (c + 0.5) * cfg.resolution, origin[1] + (r + 0.5) * cfg.resolution)
        if not np.isfinite(field[r, c]) or ((r, c) == here and field[r, c] == 0):
            target = tuple(np.asarray(self.env.scenarios[i].goal))  # at the goal, or lost
        dx, dy = target[0] - pose[0], target[1] - pose[1]
        alpha = float(wrap_angle(math.atan2(dy, dx) - pose[2]))
        w_max = self.env.config.robot.w_max
        if abs(alpha) > math.pi / 3:
            return 0.0, math.copysign(w_max, alpha)
        v = cfg.cruise_speed * max(0.3, math.cos(alpha))
        if cfg.pursuit == "chord":
            return v, 2.0 * v * math.sin(alpha) / cfg.lookahead
        # pure pursuit to the chosen point: curvature 2 sin(alpha) / distance, at a speed
        # whose turn rate stays within w_max
        distance = max(math.hypot(dx, dy), cfg.resolution)
        if cfg.slow_clearance > cfg.inflation:
            room = self._clearances[i][here] - cfg.inflation
            v *= min(1.0, max(0.25, room / (cfg.slow_clearance - cfg.inflation)))
        curvature = 2.0 * math.sin(alpha) / distance
        if abs(curvature) > 1e-9:
            v = min(v, w_max / abs(curvature))
        return v, v * curvature

    def _in_sight(self, i: int, pose: np.ndarray, path: list[tuple[int, int]]
                  ) -> tuple[int, int]:
        """The farthest cell of ``path`` (grid cells from the robot's, downhill) whose
        straight line from the robot keeps at least the smaller of ``pursuit_clearance`` and
        the plan's own clearance up to it (the clearance grid of the last plan, m); the
        path's second cell when none does."""
        cfg = self.config
        clearance, (_, origin), res = self._clearances[i], self._grids[i], cfg.resolution
        cells = np.asarray(path)
        floor = np.minimum.accumulate(clearance[cells[:, 0], cells[:, 1]])
        ends = np.stack((origin[0] + (cells[:, 1] + 0.5) * res,
                         origin[1] + (cells[:, 0] + 0.5) * res), axis=-1)
        for k in range(len(path) - 1, 1, -1):
            steps = max(2, int(math.ceil(np.hypot(*(ends[k] - pose[:2])) / (0.5 * res))) + 1)
            t = np.linspace(0.0, 1.0, steps)[:, None]
            xy = pose[:2] + t * (ends[k] - pose[:2])
            rows = np.clip(((xy[:, 1] - origin[1]) / res).astype(int), 0, clearance.shape[0] - 1)
            cols = np.clip(((xy[:, 0] - origin[0]) / res).astype(int), 0, clearance.shape[1] - 1)
            if clearance[rows, cols].min() >= min(cfg.pursuit_clearance, floor[k]):
                return path[k]
        return path[1]

    # ---------------------------------------------------------------- the step
    def command(self, tensordict, machine_action, w_m) -> OperatorCommand:
        cfg, env = self.config, self.env
        n = env.num_robots
        pose = tensordict["pose"].double().numpy()
        ranges = tensordict["lidar", "ranges"].double().numpy()
        alert = tensordict.get(("human", "alert"), None)
        alert = np.zeros(n, dtype=bool) if alert is None else alert.reshape(n).numpy()
        # attention: voluntary bouts, and answers to the stagnation alert
        if self.full_time:
            self._bout[:] = np.maximum(self._bout, 1)
        else:
            start = (self._bout == 0) & ((self.rng.random(n) < cfg.bout_probability)
                                         | (alert & (self.rng.random(n) < cfg.alert_response))
                                         | self._doubted(tensordict, n)
                                         | self._endangered(ranges))
            self._bout[start] = cfg.reaction_steps + self.rng.integers(
                cfg.bout_steps[0], cfg.bout_steps[1] + 1, int(start.sum()))
            self._elapsed[start] = 0
        engaged = self._bout > 0
        for i in range(n):
            if cfg.map == "sensor":
                if self._hits[i] is None:  # never reset (driven without the env's reset)
                    self.reset(np.array([i]))
                # newly seen obstacles make the plan stale; replan at most every few steps
                self._since_plan[i] += 1
                self._stale[i] |= self._reveal(i, pose[i], ranges[i])
            if engaged[i] and (self._fields[i] is None or self._clearances[i] is None or (
                    self._stale[i] and self._since_plan[i] >= cfg.replan_every)):
                self._plan(i, pose=pose[i])
        # reaction delay: what is executed now was decided reaction_steps ago
        self._queue[:, :-1] = self._queue[:, 1:]
        self._queue[:, -1] = 0.0
        for i in np.flatnonzero(engaged):
            self._queue[i, -1] = self.target_velocity(i, pose[i], ranges[i])
        decided = self._queue[:, 0].copy()
        decided += self.rng.normal(0.0, cfg.command_noise, decided.shape)
        if cfg.lapse_probability > 0:  # attention lapses: the stick stays where it was
            start = engaged & (self._lapse == 0) & (self.rng.random(n) < cfg.lapse_probability)
            self._lapse[start] = self.rng.integers(cfg.lapse_steps[0], cfg.lapse_steps[1] + 1,
                                                   int(start.sum()))
            lapsing = self._lapse > 0
            decided[lapsing] = self._held[lapsing]
            self._held[~lapsing] = decided[~lapsing]
            self._lapse[lapsing] -= 1
        # a bout's first reaction_steps are perception only (full time: from the start)
        active = engaged & ((self._elapsed >= cfg.reaction_steps) | self.full_time)
        if cfg.takeover_budget < 1.0:  # the robots first in line take what the budget allows
            steps = int(self._budget[0]) // n
            self._budget[0] += n
            allowed = max(0, int(cfg.takeover_budget * self._budget[0]) - int(self._budget[1]))
            line = (np.arange(n) if cfg.budget_order == "index"  # robot 0 first, always
                    else np.roll(np.arange(n), -(steps % n)))    # first place rotates
            kept = np.zeros(n, dtype=bool)
            kept[line] = active[line] & (np.cumsum(active[line]) <= allowed)
            active = kept
            self._budget[1] += int(active.sum())
        self._elapsed[engaged] += 1
        if not self.full_time:
            self._bout[engaged] -= 1
        action = torch.from_numpy(decided).float()
        if cfg.compensation == "full":
            from hmrl.geometry import action_to_velocity, velocity_to_action

            robot = env.config.robot
            want = velocity_to_action(action, robot.v_max, robot.w_max)
            w = w_m.reshape(n, 1).float()
            comp = ((want - w * machine_action) / (1.0 - w).clamp(min=1e-3)).clamp(-1.0, 1.0)
            action = action_to_velocity(comp, robot.v_max, robot.w_max)
        robot = env.config.robot
        action[:, 0].clamp_(0.0, robot.v_max)
        action[:, 1].clamp_(-robot.w_max, robot.w_max)
        choice = torch.full((n,), -1, dtype=torch.int64)
        if cfg.ltp_guidance and ("ltp", "candidates") in tensordict.keys(True):
            choice = self._choose_ltp(tensordict)
        return OperatorCommand(action, torch.from_numpy(active), choice)

    def _endangered(self, ranges: np.ndarray) -> np.ndarray:
        """Robots whose nearest return ``ranges`` ``[N, B]`` (m) is closer than
        ``danger_distance`` (none when the rule is off)."""
        if self.config.danger_distance <= 0:
            return np.zeros(len(ranges), dtype=bool)
        return ranges.min(axis=1) < self.config.danger_distance

    def _doubted(self, tensordict, n: int) -> np.ndarray:
        """Robots whose policy doubt exceeds the ``doubt_quantile`` of the recent doubts
        (none while fewer than ``doubt_warmup`` were seen, or without the doubt key); this
        step's doubts then join the recent ones."""
        cfg = self.config
        doubt = tensordict.get(("policy", "doubt"), None) if cfg.doubt_quantile > 0 else None
        if doubt is None:
            return np.zeros(n, dtype=bool)
        values = doubt.reshape(n).double().numpy()
        if not np.isfinite(values).all():
            raise ValueError("SimulatedOperator: ('policy', 'doubt') holds NaN or inf")
        seen = int(self._doubts_seen)
        window = self._doubts[:min(seen, cfg.doubt_window)]
        doubted = (values > np.quantile(window, cfg.doubt_quantile) if seen >= cfg.doubt_warmup
                   else np.zeros(n, dtype=bool))
        slots = (seen + np.arange(n)) % cfg.doubt_window
        self._doubts[slots] = values
        self._doubts_seen += n
        return doubted

    # ---------------------------------------------------------------- LTP guidance
    def _choose_ltp(self, tensordict) -> torch.Tensor:
        """The number (0..k-1) of the shown LTP with the lowest true cost-to-go, pressed when
        it differs from the LTP being driven to (-1: no key pressed)."""
        cfg = self.config
        n = self.env.num_robots
        choice = np.full(n, -1, dtype=np.int64)
        steps = np.asarray(self.env.step_count).reshape(n)
        candidates = tensordict["ltp", "candidates"].double().numpy()
        shown = tensordict["ltp", "shown"].numpy()
        selected = tensordict["ltp", "selected"].double().numpy()
        engaged = tensordict["ltp", "engaged"].reshape(n).numpy()
        here = (tensordict["pose"][..., :2].reshape(n, 2).double().numpy()
                if cfg.ltp_rank == "route" else None)  # the robot (world frame, m)
        if cfg.ltp_sight:  # only points the robot can drive to straight, when there are any
            sight = shown & tensordict["ltp", "in_sight"].numpy()
            shown = np.where(sight.any(-1, keepdims=True), sight, shown)
        looks = steps % cfg.ltp_decision_every == 0
        if cfg.ltp_when == "stalled":
            looks &= tensordict["ltp", "armed"].reshape(n).numpy()
        elif cfg.ltp_when == "alert":
            alert = tensordict.get(("human", "alert"), None)
            if alert is None:
                raise KeyError("SimulatedOperator: ltp_when=alert needs the stagnation alert "
                               "('human', 'alert'; hmrl.human.alert_detector) in the env")
            looks &= alert.reshape(n).numpy()
        for i in np.flatnonzero(looks):
            ok = np.flatnonzero(shown[i])
            if ok.size == 0:
                continue
            if self.rng.random() < cfg.ltp_error_rate:
                choice[i] = int(self.rng.choice(ok))
                continue
            field, origin, shape = (self._true_field(int(i)) if cfg.map == "true"
                                    else self._seen_field(int(i)))
            cost = np.array([field[self._cell(candidates[i, k], origin, shape)] for k in ok])
            if cfg.ltp_rank == "route":  # plus the way there
                cost = cost + np.linalg.norm(candidates[i, ok] - here[i], axis=-1)
            best = int(ok[int(np.argmin(cost))])
            if engaged[i] and cfg.ltp_margin > 0:  # the system's target is good enough?
                current = field[self._cell(selected[i], origin, shape)]
                if cfg.ltp_rank == "route":
                    current = current + float(np.linalg.norm(selected[i] - here[i]))
                if current <= cost.min() + cfg.ltp_margin:
                    continue
            if not engaged[i] or not np.allclose(candidates[i, best], selected[i]):
                choice[i] = best
        return torch.from_numpy(choice)

    def _seen_field(self, i: int):
        """Cost-to-go to the goal on the map the lidar has revealed so far (sensor map)."""
        free, origin = self._grid_of(i, fresh=False)
        goal = self._cell(np.asarray(self.env.scenarios[i].goal), origin, free.shape)
        return cost_to_go(free, goal, self.config.resolution), origin, free.shape

    def _true_field(self, i: int):
        """Cost-to-go to the goal on the true map (once per episode)."""
        if self._true_fields[i] is None:
            clearance, origin = self._true_clearance(i)
            free = clearance > self.config.inflation
            goal = self._cell(np.asarray(self.env.scenarios[i].goal), origin, free.shape)
            self._true_fields[i] = (cost_to_go(free, goal, self.config.resolution), origin,
                                    free.shape)
        return self._true_fields[i]
