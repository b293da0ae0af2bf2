"""``LTPGoal``: the TorchRL transform that drives the policy to local target points.

Each step (and at reset) it extracts candidates from the scan, updates the per-robot SLTP,
scores it and rewrites the goal the policy sees (``("nav", "goal_polar")``, robot frame:
distance m, bearing rad) with the selected LTP, so an unchanged navigation policy drives to
it. Put it *before* the observation concatenation::

    env = make_env(...)                      # Compose(nav_observation(), ...)
    env.insert_transform(0, LTPGoal(LTPConfig()))

Outputs (``[N, ...]``): ``("ltp", "candidates")`` ``[N, k, 2]`` world-frame xy of the ``k``
best points (best first, as shown to an operator as 0..k-1), ``("ltp", "scores")`` ``[N, k]``
(H; ``inf`` where fewer are stored), ``("ltp", "shown")`` ``[N, k]`` bool, ``("ltp",
"in_sight")`` ``[N, k]`` False where that point's straight line from the robot failed the
``sight_clearance`` test (tested only while LTPs may drive, True elsewhere), ``("ltp",
"selected")`` ``[N, 2]`` the point driven to (the global goal when none), ``("ltp",
"engaged")`` ``[N, 1]`` an LTP (not the goal) drives, ``("ltp", "armed")`` ``[N, 1]`` LTPs
may drive (always with ``engage=always``; after a stall with ``stalled``), ``("ltp",
"count")`` ``[N, 1]`` points stored, ``("ltp", "human")`` ``[N, 1]`` lambda_h (a human
choice is in force), ``("ltp",
"override")`` ``[N, 1]`` that choice differs from argmin H, ``("ltp", "pressed")`` ``[N, 1]``
a key press took effect this step, ``("ltp", "turn")`` ``[N, 1]`` the turn in place
commanded towards the target (-1 / 0 / +1; always 0 unless ``turn_angle > 0``,
:mod:`hmrl.ltp.turning`), and ``("ltp", "global_goal_polar")`` ``[N, 2]`` the untouched goal.

Human choice: an integer ``choice_key`` (default ``("human", "ltp_choice")``, -1 = none) in
the action TensorDict selects the candidate shown as that number at the previous step; it
takes effect in this step's decision and stays in force until that point is visited or
removed, or until the goal itself may drive (``goal_over_human``).
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.utils import NestedKey
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import Transform

from hmrl.geometry import goal_polar, wrap_angle
from hmrl.ltp.candidates import (
    endpoints,
    gap_candidates,
    opening_candidates,
    pull_back,
    sector_candidates,
)
from hmrl.ltp.config import GOAL_TURN_MIN, LTPConfig
from hmrl.ltp.heuristic import (
    first_in_sight,
    goal_blocked,
    goal_in_sight,
    line_clearance,
    ltp_scores,
    rank_candidates,
)
from hmrl.ltp.memory import LTPMemory, insert_points, nearest_distance, within
from hmrl.ltp.revealed import (
    grid_cells,
    mark_returns,
    path_field,
    path_goal_distance,
    seen_points,
)
from hmrl.ltp.turning import sweep_is_clear, turn_update

__all__ = ["LTPGoal", "add_ltp"]

_OUT = ("candidates", "scores", "shown", "in_sight", "selected", "engaged", "armed", "count",
        "human", "override", "pressed", "turn", "global_goal_polar")
#: per-robot decision state besides the two memories (attributes ``_<name>``)
_DECISION_STATE = ("selected", "steps_on", "human", "shown", "shown_ok", "best", "since",
                   "armed", "seen", "origin", "field", "has_field", "field_age", "map_changed",
                   "anchor", "still", "rest_anchor", "rest", "turning", "turned",
                   "still_stall", "goal_bearing")


class LTPGoal(Transform):
    """Local-target-point goal substitution (see the module docstring).

    ``beam_angles`` ``[B]`` (robot frame, rad) and ``max_range`` (m) default to the base
    env's (a :class:`~hmrl.envs.LidarNavEnv`); key names are arguments, so any env with a
    pose, a world-frame goal, a planar scan and a polar goal works.
    """

    #: per-step state assigned several times an update: stored as plain attributes, past
    #: ``nn.Module.__setattr__`` (its parameter / buffer / module checks cost ~5 us a call;
    #: none of these is one of those, and the extra state carries them into state_dict)
    _PLAIN = frozenset({"memory", "spent", "_out", *("_" + name for name in _DECISION_STATE)})

    def __setattr__(self, name: str, value) -> None:
        if name in LTPGoal._PLAIN:
            object.__setattr__(self, name, value)
        else:
            super().__setattr__(name, value)

    def __init__(self, config: LTPConfig | None = None, beam_angles=None,
                 max_range: float | None = None, pose_key: NestedKey = "pose",
                 goal_key: NestedKey = "goal_xy", ranges_key: NestedKey = ("lidar", "ranges"),
                 goal_polar_key: NestedKey = ("nav", "goal_polar"),
                 choice_key: NestedKey = ("human", "ltp_choice"), prefix: str = "ltp") -> None:
        super().__init__(in_keys=[pose_key, goal_key, ranges_key],
                         out_keys=[goal_polar_key, *((prefix, k) for k in _OUT)])
        self.config = config or LTPConfig()
        self.pose_key, self.goal_key, self.ranges_key = pose_key, goal_key, ranges_key
        self.goal_polar_key, self.choice_key, self.prefix = goal_polar_key, choice_key, prefix
        self._beam_angles = None if beam_angles is None else torch.as_tensor(
            beam_angles, dtype=torch.float32)
        self._max_range = max_range
        self.memory: LTPMemory | None = None
        self._out: dict[str, torch.Tensor] | None = None

    # ---------------------------------------------------------------- plumbing
    def _sensor(self) -> tuple[torch.Tensor, float]:
        if self._beam_angles is None or self._max_range is None:
            base = getattr(self.parent, "base_env", None) if self.parent is not None else None
            if base is None or not hasattr(base, "beam_angles"):
                raise RuntimeError("LTPGoal needs beam_angles and max_range, or a parent env "
                                   "with beam_angles and config.lidar.max_range")
            if self._beam_angles is None:
                self._beam_angles = torch.as_tensor(base.beam_angles, dtype=torch.float32)
            if self._max_range is None:
                self._max_range = float(base.config.lidar.max_range)
        return self._beam_angles, self._max_range

    def _inputs(self, td: TensorDictBase):
        pose = td.get(self.pose_key).float()
        goal = td.get(self.goal_key).float()
        ranges = td.get(self.ranges_key).float()
        n = pose.shape[0]
        if pose.shape != (n, 3) or goal.shape != (n, 2) or ranges.ndim != 2 \
                or ranges.shape[0] != n:
            raise ValueError(f"LTPGoal expects pose [N, 3], goal [N, 2] and ranges [N, B]; got "
                             f"{tuple(pose.shape)}, {tuple(goal.shape)}, {tuple(ranges.shape)}")
        return pose, goal, ranges

    def _blank_state(self, n: int) -> None:
        self.memory = LTPMemory.empty(n, self.config.capacity)
        self.spent = LTPMemory.empty(n, self.config.capacity)  # visited or unreachable
        self._selected = torch.full((n,), -1, dtype=torch.int64)
        self._steps_on = torch.zeros(n, dtype=torch.int64)
        # freeze_steps: the pose (x, y, heading) where the robot last moved or turned while
        # driving to the selected point, and the steps since
        self._anchor = torch.zeros(n, 3)
        self._still = torch.zeros(n, dtype=torch.int64)
        self._human = torch.full((n,), -1, dtype=torch.int64)
        self._shown = torch.zeros(n, self.config.top_k, dtype=torch.int64)
        self._shown_ok = torch.zeros(n, self.config.top_k, dtype=torch.bool)
        # engagement: the nearest the robot has been to the goal (m), steps since it got
        # stall_progress nearer than that, and whether LTPs may drive
        self._best = torch.full((n,), torch.inf)
        self._since = torch.zeros(n, dtype=torch.int64)
        self._armed = torch.zeros(n, dtype=torch.bool)
        # still_steps: where the robot has stayed (x, y; NaN until the first update) and for
        # how many steps
        self._rest_anchor = torch.full((n, 2), torch.nan)
        self._rest = torch.zeros(n, dtype=torch.int64)
        # stall_goal_turn: the steps in place that count as a stall (those not spent turning
        # towards the goal), and the goal's last |bearing| (rad; NaN until the first update)
        self._still_stall = torch.zeros(n, dtype=torch.int64)
        self._goal_bearing = torch.full((n,), torch.nan)
        # turn_angle: the turn in place in progress (-1 / 0 / +1) and whether the target in
        # force has had its turn
        self._turning = torch.zeros(n)
        self._turned = torch.zeros(n, dtype=torch.bool)
        # the revealed map (goal_distance=revealed; empty grids otherwise): returns seen, the
        # grid's world corner (NaN until the first update), the path field to the goal
        side = self._map_side()
        self._seen = torch.zeros(n, side, side, dtype=torch.bool)
        self._origin = torch.full((n, 2), torch.nan)
        self._field = torch.full((n, side, side), torch.inf)
        self._has_field = torch.zeros(n, dtype=torch.bool)
        self._field_age = torch.zeros(n, dtype=torch.int64)
        self._map_changed = torch.zeros(n, dtype=torch.bool)  # since the field was computed

    def _map_side(self) -> int:
        cfg = self.config
        if cfg.goal_distance != "revealed":
            return 0
        return int(round(cfg.map_size / cfg.map_resolution))

    # ---------------------------------------------------------------- the update
    def _update(self, td: TensorDictBase, choice: torch.Tensor | None) -> dict:
        cfg = self.config
        beams, max_range = self._sensor()
        pose, goal, ranges = self._inputs(td)
        n = pose.shape[0]
        mem = self.memory
        hits = endpoints(ranges, beams, pose)
        hit_ok = ranges < max_range - 1e-3
        here = pose[:, None, :2]
        # 1. removals: visited, next to an obstacle, unreachable (step budget spent, or the
        #    robot frozen while driving to it)
        used = mem.used()
        stored = mem.xy[:, :used]
        to_hit = nearest_distance(stored, hits, hit_ok)  # [N, used]
        remove = torch.zeros_like(mem.valid)
        remove[:, :used] = ((torch.linalg.vector_norm(stored - here, dim=-1) < cfg.reach_radius)
                            | (to_hit < cfg.obstacle_clearance))
        expired = (self._selected >= 0) & (self._steps_on >= cfg.step_budget)
        if cfg.freeze_steps > 0:
            expired |= (self._selected >= 0) & (self._still >= cfg.freeze_steps)
        rows = torch.arange(n)
        remove[rows[expired], self._selected[expired]] = True
        remove &= mem.valid
        # visited and unreachable places are remembered, so the scan cannot add them again
        gone = remove.clone()
        gone[:, :used] &= to_hit >= cfg.obstacle_clearance
        insert_points(self.spent, *_compact(mem.xy, gone), cfg.dedup_radius)
        mem.valid &= ~remove
        mem.near_obstacle[:, :used] |= to_hit < cfg.obstacle_radius
        # 2. new candidates (not already visited or blocked), de-duplicated into free slots
        parts = [sector_candidates(ranges, beams, pose, cfg.close_angle, cfg.close_radius,
                                   cfg.sector_stride, cfg.depth),
                 sector_candidates(ranges, beams, pose, cfg.far_angle, cfg.far_radius,
                                   cfg.sector_stride, cfg.depth),
                 opening_candidates(ranges, beams, pose, cfg.gap_threshold, max_range,
                                    cfg.opening_offset) if cfg.gap_target == "opening"
                 else gap_candidates(ranges, beams, pose, cfg.gap_threshold, max_range)]
        new_xy = torch.cat([p[0] for p in parts], 1)
        new_ok = torch.cat([p[1] for p in parts], 1)
        new_xy, new_ok = _compact(new_xy, new_ok)
        if cfg.pull_back:  # moved back towards the robot to keep the clearance, not dropped
            new_xy, _ = pull_back(new_xy, here, hits, hit_ok, cfg.obstacle_clearance)
        new_to_hit = nearest_distance(new_xy, hits, hit_ok)
        new_ok &= (torch.linalg.vector_norm(new_xy - here, dim=-1) >= cfg.reach_radius) \
            & (new_to_hit >= cfg.obstacle_clearance)
        spent_used = self.spent.used()
        new_ok &= ~within(new_xy, self.spent.xy[:, :spent_used],
                          self.spent.valid[:, :spent_used], cfg.dedup_radius)
        insert_points(mem, new_xy, new_ok, cfg.dedup_radius,
                      near_obstacle=new_to_hit < cfg.obstacle_radius)
        # 3. the human's choice among what was shown last step
        pressed = torch.zeros(n, dtype=torch.bool)
        if choice is not None:
            k = choice.reshape(n).long()
            pressed = (k >= 0) & (k < cfg.top_k)
            kk = k.clamp(0, cfg.top_k - 1)
            pressed &= self._shown_ok[rows, kk]
            self._human = torch.where(pressed, self._shown[rows, kk], self._human)
        alive = self._human >= 0
        alive[alive.clone()] = mem.valid[rows[alive], self._human[alive]]
        # 4. scores, the top k, and the decision
        to_goal = torch.linalg.vector_norm(goal - pose[:, :2], dim=-1)
        pausing = self._turning_to_goal(pose, goal)
        if cfg.still_steps > 0 or cfg.turn_angle > 0:
            self._track_rest(pose, pausing)
        blocked = goal_blocked(ranges, beams, pose, goal, cfg.block_distance, cfg.corridor) \
            if cfg.block_distance > 0 else None
        self._armed = self._stalled(to_goal, blocked, pausing)
        d_g = self._map_goal_distance(pose, goal, hits, hit_ok) \
            if cfg.goal_distance == "revealed" else None
        scores = ltp_scores(mem.xy, pose, goal, mem.near_obstacle, cfg.w1, cfg.w2,
                            cfg.obstacle_penalty, d_g)
        index, ok = rank_candidates(scores, mem.valid, cfg.top_k)
        best = torch.where(ok[:, 0], index[:, 0], -1)
        in_sight = torch.ones_like(ok)
        if cfg.sight_clearance > 0:  # the best one the robot can drive to in a straight line
            best = self._in_sight(best, index, ok, pose, hits, hit_ok, in_sight)
        if cfg.switch_margin > 0:  # hysteresis: keep the current LTP unless clearly beaten
            current = self._selected.clamp(min=0)
            kept = (self._selected >= 0) & mem.valid[rows, current] & (
                scores[rows, current] <= scores[rows, best.clamp(min=0)] + cfg.switch_margin)
            best = torch.where(kept, self._selected, best)
        direct = goal_in_sight(ranges, beams, pose, goal, cfg.direct_distance, cfg.corridor)
        direct |= to_goal <= cfg.near_distance
        if cfg.goal_over_human:
            alive &= ~direct  # the goal in reach ends a human choice
        self._human = torch.where(alive, self._human, -1)
        chosen = torch.where(direct | (best < 0) | ~self._armed, -1, best)
        chosen = torch.where(alive, self._human, chosen)
        target = torch.where((chosen >= 0)[:, None], mem.xy[rows, chosen.clamp(min=0)], goal)
        same = (chosen >= 0) & (chosen == self._selected) & ~remove[rows, chosen.clamp(min=0)]
        self._steps_on = torch.where(same, self._steps_on + 1, 0)
        if cfg.freeze_steps > 0:
            self._track_freeze(pose, same)
        self._selected = chosen
        self._shown, self._shown_ok = index, ok
        shown_scores = torch.where(ok, torch.gather(scores, 1, index), torch.inf)
        polar = goal_polar(pose, target)
        if cfg.turn_angle > 0:
            before = self._turning
            self._turning, self._turned = turn_update(
                before, self._turned, polar[:, 1], self._rest, chosen >= 0, ~same,
                start_angle=cfg.turn_angle, stop_angle=cfg.turn_stop,
                start_steps=cfg.turn_steps)
            if cfg.turn_clearance > 0:
                self._clear_turns(pose, polar[:, 1], (before == 0) & (self._turning != 0))
        return {
            "candidates": torch.gather(mem.xy, 1, index[..., None].expand(n, cfg.top_k, 2)),
            "scores": shown_scores,
            "shown": ok,
            "in_sight": in_sight,
            "selected": target,
            "engaged": (chosen >= 0)[:, None],
            "armed": self._armed[:, None].clone(),
            "count": mem.count()[:, None],
            "human": alive[:, None],
            "override": (alive & (self._human != best))[:, None],
            "pressed": pressed[:, None],
            "turn": self._turning[:, None].clone(),
            "goal_polar": polar,
        }

    def _in_sight(self, best: torch.Tensor, index: torch.Tensor, ok: torch.Tensor,
                  pose: torch.Tensor, hits: torch.Tensor, hit_ok: torch.Tensor,
                  in_sight: torch.Tensor) -> torch.Tensor:
        """``best`` [N] replaced, for the robots whose LTPs may drive, by the best ranked of
        the shown points whose straight line from the robot keeps ``sight_clearance``; with
        ``sight_keep`` the point in force stays while its line does (see
        :class:`~hmrl.ltp.LTPConfig`). Writes the test of the shown points, in rank order,
        into those rows of ``in_sight`` [N, k]."""
        cfg = self.config
        rows = (self._armed & (best >= 0)).nonzero().flatten()
        if not len(rows):
            return best
        mem, k = self.memory, index.shape[1]
        here = pose[rows, :2]
        current = self._selected[rows]
        slots = index[rows]
        if cfg.sight_keep:  # the point in force is tested too, as column k
            slots = torch.cat((slots, current.clamp(min=0)[:, None]), 1)
        ends = torch.gather(mem.xy[rows], 1, slots[..., None].expand(*slots.shape, 2))
        reach = cfg.sight_clearance
        near = torch.linalg.vector_norm(hits[rows] - here[:, None], dim=-1) < reach
        clear = line_clearance(here, ends, hits[rows], hit_ok[rows] & ~near) >= reach
        if self._seen.shape[-1]:  # the revealed map: what the scan no longer shows
            cells, cells_ok = seen_points(self._seen, self._origin, cfg.map_resolution, rows)
            reach = reach - 0.5 * cfg.map_resolution
            near = torch.linalg.vector_norm(cells - here[:, None], dim=-1) < reach
            clear &= line_clearance(here, ends, cells, cells_ok & ~near) >= reach
        chosen = first_in_sight(index[rows], ok[rows], clear[:, :k])
        in_sight[rows] = clear[:, :k]
        if cfg.sight_keep:  # the point in force stays while its line is clear, and when no
            # shown point's is
            current_ok = (current >= 0) & mem.valid[rows, current.clamp(min=0)]
            none_clear = ~(ok[rows] & clear[:, :k]).any(-1)
            keep = current_ok & (clear[:, k] | none_clear)
            chosen = torch.where(keep, current, chosen)
        best = best.clone()
        best[rows] = chosen
        return best

    def _map_goal_distance(self, pose: torch.Tensor, goal: torch.Tensor, hits: torch.Tensor,
                           hit_ok: torch.Tensor) -> torch.Tensor:
        """Adds this scan's returns to the revealed map, recomputes the path field of robots
        whose LTPs may drive (every ``map_replan_every`` steps, when the map has changed
        since: an unchanged map gives the same field) and returns d_g [N, C] of the stored
        points along it."""
        cfg = self.config
        new = torch.isnan(self._origin).any(-1)
        self._origin[new] = 0.5 * (pose[new, :2] + goal[new]) - 0.5 * cfg.map_size
        self._map_changed |= mark_returns(self._seen, self._origin, cfg.map_resolution, hits,
                                          hit_ok)
        side = self._seen.shape[-1]
        goal_rows, goal_cols, goal_inside = grid_cells(goal[:, None], self._origin,
                                                       cfg.map_resolution, side)
        due = self._armed & goal_inside[:, 0] & (
            ~self._has_field | (self._field_age >= cfg.map_replan_every))
        # an unchanged map gives the same field: skip the computation, keep the cadence
        compute = due & (~self._has_field | self._map_changed)
        for i in compute.nonzero().flatten().tolist():
            field = path_field(self._seen[i].numpy(), (int(goal_rows[i, 0]),
                                                       int(goal_cols[i, 0])),
                               cfg.map_resolution, cfg.map_inflation)
            self._field[i] = torch.from_numpy(field)
        self._has_field |= due
        self._map_changed &= ~compute
        self._field_age = torch.where(due, 0, self._field_age + 1)
        return path_goal_distance(self._field, self._origin, cfg.map_resolution, self.memory.xy,
                                  goal, self._has_field, cfg.map_size)

    def _track_freeze(self, pose: torch.Tensor, same: torch.Tensor) -> None:
        """Counts the steps the robot has stayed within ``freeze_distance`` m and
        ``freeze_turn`` rad of its anchor pose while driving to the same point (``same``
        [N]); a new point, a move or a turn re-anchors at ``pose`` [N, 3]."""
        cfg = self.config
        moved = torch.linalg.vector_norm(pose[:, :2] - self._anchor[:, :2], dim=-1)
        turned = wrap_angle(pose[:, 2] - self._anchor[:, 2])
        still = same & (moved < cfg.freeze_distance) & (turned.abs() < cfg.freeze_turn)
        self._still = torch.where(still, self._still + 1, 0)
        self._anchor = torch.where(still[:, None], self._anchor, pose)

    def _clear_turns(self, pose: torch.Tensor, bearing: torch.Tensor, started: torch.Tensor
                     ) -> None:
        """A turn that starts (``started`` [N]) and would bring a near seen cell into view
        (:func:`~hmrl.ltp.turning.sweep_is_clear`) does not start, and its target counts as
        unreachable at the next update (like a spent step budget), so another is chosen.
        Turning the long way round would not help: every cell the short turn shows lies in
        the view the robot has once it faces the target."""
        cfg = self.config
        for i in started.nonzero().flatten().tolist():
            if not sweep_is_clear(self._seen[i], self._origin[i], cfg.map_resolution, pose[i],
                                  float(self._turning[i]), abs(float(bearing[i])),
                                  cfg.turn_clearance):
                self._turning[i] = 0.0
                self._steps_on[i] = cfg.step_budget

    def _turning_to_goal(self, pose: torch.Tensor, goal: torch.Tensor) -> torch.Tensor | None:
        """``stall_goal_turn``: True [N] where, since the last step, the robot turned towards
        the global goal ``goal`` [N, 2] (world, m) by more than ``GOAL_TURN_MIN`` rad while it
        lay more than ``stall_goal_turn`` rad off the heading; None when the option is off."""
        cfg = self.config
        if cfg.stall_goal_turn <= 0 or cfg.engage == "always":
            return None
        bearing = goal_polar(pose, goal)[:, 1].abs()
        towards = (self._goal_bearing > cfg.stall_goal_turn) & (
            bearing < self._goal_bearing - GOAL_TURN_MIN)
        self._goal_bearing = bearing
        return towards

    def _track_rest(self, pose: torch.Tensor, pausing: torch.Tensor | None = None) -> None:
        """Counts the steps the robot has stayed within ``still_distance`` m of one place
        (turning in place included) from the pose [N, 3]; moving farther re-anchors there.
        With ``pausing`` [N] (:meth:`_turning_to_goal`), also the steps in place that count
        as a stall: those steps in place not spent turning towards the goal."""
        cfg = self.config
        moved = torch.linalg.vector_norm(pose[:, :2] - self._rest_anchor, dim=-1)
        rest = moved < cfg.still_distance
        self._rest = torch.where(rest, self._rest + 1, 0)
        self._rest_anchor = torch.where(rest[:, None], self._rest_anchor, pose[:, :2])
        if pausing is not None:
            self._still_stall = torch.where(rest, self._still_stall + (~pausing).long(), 0)

    def _stalled(self, to_goal: torch.Tensor, blocked: torch.Tensor | None = None,
                 pausing: torch.Tensor | None = None) -> torch.Tensor:
        """Updates the progress record with this step's goal distance ``to_goal`` [N] (m);
        True where LTPs may drive this step (every robot with ``engage=always``); with
        ``still_steps``, also where the rest record (:meth:`_track_rest`) is that long; with
        ``block_distance``, also where ``blocked`` [N] (:func:`goal_blocked`). Where
        ``pausing`` [N] (``stall_goal_turn``: turning towards the goal), the steps without
        progress do not count up."""
        cfg = self.config
        if cfg.engage == "always":  # no bookkeeping on the hot path when it decides nothing
            return torch.ones_like(self._armed)
        improved = to_goal < self._best - cfg.stall_progress
        self._best = torch.where(improved, to_goal, self._best)
        step = 1 if pausing is None else (~pausing).long()
        self._since = torch.where(improved, 0, self._since + step)
        stalled = self._since >= cfg.stall_steps
        if cfg.still_steps > 0:  # standing (or turning) in one place stalls as well
            in_place = self._rest if pausing is None else self._still_stall
            stalled = stalled | (in_place >= cfg.still_steps)
        if blocked is not None:  # so does heading for an obstacle on the way to the goal
            stalled = stalled | blocked
        if cfg.still_steps > 0 or blocked is not None:
            # once armed it stays armed until new progress (the robot that starts moving
            # after standing still is no longer still, and must not fall back to the goal)
            stalled = stalled | (self._armed & ~improved)
        return stalled if cfg.stall_release else self._armed | stalled

    def _write(self, td: TensorDictBase, out: dict) -> TensorDictBase:
        # where the goal drives, the policy sees the env's own goal_polar, bit for bit: a
        # recomputed one differs in the last digits and the episode would drift from the
        # same policy's without LTPs
        original = td.get(self.goal_polar_key)
        out["global_goal_polar"] = original.clone()
        out["goal_polar"] = torch.where(out["engaged"], out["goal_polar"].to(original.dtype),
                                        original)
        td.set(self.goal_polar_key, out["goal_polar"])
        for key in _OUT:
            td.set((self.prefix, key), out[key])
        return td

    # ---------------------------------------------------------------- TorchRL hooks
    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        n = tensordict_reset.batch_size[0]
        mask = tensordict.get("_reset", None) if tensordict is not None else None
        mask = torch.ones(n, dtype=torch.bool) if mask is None else mask.reshape(n).bool()
        if self.memory is None or self.memory.valid.shape[0] != n or self._out is None:
            self._blank_state(n)
            mask = torch.ones(n, dtype=torch.bool)
        if mask.all():
            self._blank_state(n)
            out = self._update(tensordict_reset, None)
        else:  # update only the robots that reset, from a blank state; the others keep theirs
            rows = mask.nonzero().squeeze(-1)
            kept = self._state()
            self._blank_state(len(rows))
            fresh_out = self._update(tensordict_reset[rows], None)
            fresh = self._state()
            self._blank_state(n)
            self._merge_state(kept, torch.ones(n, dtype=torch.bool))
            self._put_rows(fresh, rows)
            out = {k: v.clone() for k, v in self._out.items()}
            for k, v in fresh_out.items():
                out[k][rows] = v.to(out[k].dtype)
        self._out = out
        return self._write(tensordict_reset, out)

    def _put_rows(self, sub: dict, rows: torch.Tensor) -> None:
        """Write a state of ``len(rows)`` robots (:meth:`_state`) into those rows."""
        m = self.memory
        m.xy[rows], m.valid[rows], m.near_obstacle[rows] = sub["xy"], sub["valid"], sub["near"]
        self.spent.xy[rows], self.spent.valid[rows] = sub["spent_xy"], sub["spent_valid"]
        for name in _DECISION_STATE:
            getattr(self, "_" + name)[rows] = sub[name]

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase
              ) -> TensorDictBase:
        if self.memory is None:
            raise RuntimeError("LTPGoal: reset the environment before stepping")
        choice = tensordict.get(self.choice_key, None)
        self._out = self._update(next_tensordict, choice)
        return self._write(next_tensordict, self._out)

    def _state(self) -> dict:
        m = self.memory
        return {"xy": m.xy.clone(), "valid": m.valid.clone(), "near": m.near_obstacle.clone(),
                "spent_xy": self.spent.xy.clone(), "spent_valid": self.spent.valid.clone(),
                **{name: getattr(self, "_" + name).clone() for name in _DECISION_STATE}}

    def _merge_state(self, saved: dict, keep: torch.Tensor) -> None:
        m = self.memory
        m.xy[keep], m.valid[keep], m.near_obstacle[keep] = (saved["xy"][keep],
                                                            saved["valid"][keep],
                                                            saved["near"][keep])
        self.spent.xy[keep], self.spent.valid[keep] = (saved["spent_xy"][keep],
                                                      saved["spent_valid"][keep])
        for name in _DECISION_STATE:
            if name in saved:  # states saved before engagement existed lack the last three
                getattr(self, "_" + name)[keep] = saved[name][keep]

    def get_extra_state(self) -> dict:
        """The memories, the target in force and the last outputs (in ``state_dict()``)."""
        if self.memory is None:
            return {}
        return {"state": self._state(), "out": {k: v.clone() for k, v in self._out.items()}}

    def set_extra_state(self, state: dict) -> None:
        if not state:
            self.memory = self._out = None
            return
        saved = state["state"]
        n = saved["xy"].shape[0]
        self._blank_state(n)
        self._merge_state(saved, torch.ones(n, dtype=torch.bool))
        self._out = {k: v.clone() for k, v in state["out"].items()}
        self._out.setdefault("armed", self._armed[:, None].clone())  # saved before it existed
        self._out.setdefault("turn", self._turning[:, None].clone())
        self._out.setdefault("in_sight", torch.ones_like(self._shown_ok))

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        n, k = observation_spec.shape[0], self.config.top_k
        boolean = {"shape": (n, 1), "dtype": torch.bool}
        observation_spec[self.prefix] = Composite(
            candidates=Unbounded(shape=(n, k, 2)), scores=Unbounded(shape=(n, k)),
            shown=Categorical(2, shape=(n, k), dtype=torch.bool),
            in_sight=Categorical(2, shape=(n, k), dtype=torch.bool),
            selected=Unbounded(shape=(n, 2)), engaged=Categorical(2, **boolean),
            armed=Categorical(2, **boolean),
            count=Bounded(0, self.config.capacity, shape=(n, 1), dtype=torch.int64),
            human=Categorical(2, **boolean), override=Categorical(2, **boolean),
            pressed=Categorical(2, **boolean), turn=Bounded(-1.0, 1.0, shape=(n, 1)),
            global_goal_polar=Unbounded(shape=(n, 2)), shape=(n,))
        return observation_spec

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        raise RuntimeError("LTPGoal keeps a memory per robot and works only inside an env")


def add_ltp(env, config: LTPConfig) -> LTPGoal | None:
    """Insert an :class:`LTPGoal` first in a ``TransformedEnv`` (before the observation is
    concatenated) when ``config.enabled``; returns it (None when disabled)."""
    if not config.enabled:
        return None
    transform = LTPGoal(config)
    env.insert_transform(0, transform)
    return transform


def _compact(xy: torch.Tensor, valid: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Valid points first (order kept), cut to the largest count over robots."""
    order = torch.argsort((~valid).to(torch.int8), dim=-1, stable=True)
    m = int(valid.sum(-1).max()) if valid.numel() else 0
    order = order[:, :m]
    return torch.gather(xy, 1, order[..., None].expand(*order.shape, 2)), \
        torch.gather(valid, 1, order)
