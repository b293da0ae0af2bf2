"""``LidarNavEnv``: N differential-drive robots with 180-degree lidars, natively batched in TorchRL.

Per step (all robots at once): the actor-space action is mapped by Eq. (2), delayed by the
command latency, perturbed by Gaussian noise, integrated with unicycle kinematics; then one
lidar cast for every robot, the termination checks and the reward of Eqs. (4)-(5) (with the
optional progress term of :class:`~hmrl.reward.RewardConfig`, off by default).

Keys (``N`` = number of robots; world frame = the arena's frame):

================================  =========  ===============================================
key                               shape      meaning
================================  =========  ===============================================
``"action"``                      [N, 2]     actor space, [-1, 1]^2 (Eq. 2 maps it)
``("nav", "sectors")``            [N, 20]    noisy sector minima (m), right to left
``("nav", "goal_polar")``         [N, 2]     goal distance (m), bearing (rad, robot frame)
``("nav", "last_action")``        [N, 2]     last commanded (v m/s, omega rad/s)
``("lidar", "ranges")``           [N, B]     noisy ranges of all beams (m), right to left
``"pose"``                        [N, 3]     x, y (m), yaw (rad), world frame
``"goal_xy"``                     [N, 2]     global goal, world frame (m)
``("info", "success")`` etc.      [N, 1]     success / collision / timeout flags of the step
``"reward"``, ``"done"``, ...     [N, 1]
================================  =========  ===============================================

The 24-dim ``"observation"`` of the paper is built by :func:`hmrl.envs.nav_observation`, a
transform, so that goal substitution (LTP) can act on ``("nav", "goal_polar")`` before it.
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from hmrl.envs.config import EnvConfig
from hmrl.envs.scenarios import Arena, Scenario, ScenarioSource, make_scenario_source
from hmrl.envs.world import ArenaWorld
from hmrl.geometry import (
    action_to_velocity,
    beam_angles,
    box_distance,
    cylinder_distance,
    goal_polar,
    sector_minima,
    unicycle_step,
)
from hmrl.planning import field_distance, goal_distance_field
from hmrl.reward import navigation_reward, progress_reward

__all__ = ["LidarNavEnv"]

# padding rows: degenerate obstacles far outside every arena
_BOX_PAD = np.array([1.0e6, 1.0e6, 0.0, 0.0, 0.0])
_CYLINDER_PAD = np.array([1.0e6, 1.0e6, 0.0])
#: spawn-key namespace of the per-episode noise generators (``noise.stream=episode``)
_NOISE_NAMESPACE = 0x4E_4F_49_53  # "NOIS"
#: cell size (m) of the path-distance field of the progress term (as the planner's SPL grid)
_FIELD_RESOLUTION = 0.1


def _put_rows(table: np.ndarray, i: int, rows: np.ndarray, pad: np.ndarray) -> np.ndarray:
    """Write ``rows`` as robot ``i``'s obstacles in the padded ``[N, K, D]`` table."""
    if len(rows) > table.shape[1]:
        extra = np.broadcast_to(pad, (table.shape[0], len(rows) - table.shape[1], len(pad)))
        table = np.concatenate((table, extra), axis=1)
    table[i] = pad
    table[i, : len(rows)] = rows
    return table


class LidarNavEnv(EnvBase):
    """Batched lidar navigation in pybullet (one DIRECT client, one ray batch per step).

    Args:
        num_robots: N, the batch size; every robot has its own arena.
        config: :class:`~hmrl.envs.config.EnvConfig`.
        scenario_source: where scenarios come from; default from ``config.scenario``.
        seed: seeds scenario sampling (one stream per robot) and the noise.
        device: must be the CPU (pybullet simulates there; cast with TorchRL's
            ``DeviceCastTransform`` or the collector's device arguments).

    The simulation state is kept in float64 numpy arrays (cheap small-array maths); outputs are
    float32 tensors.
    """

    batch_locked = True

    def __init__(
        self,
        num_robots: int = 1,
        config: EnvConfig | None = None,
        scenario_source: ScenarioSource | None = None,
        seed: int | None = None,
        device: str | torch.device = "cpu",
    ) -> None:
        if not isinstance(num_robots, int) or isinstance(num_robots, bool) or num_robots < 1:
            raise ValueError(f"num_robots must be an int >= 1, got {num_robots!r}")
        self._closed = False
        if torch.device(device).type != "cpu":
            raise ValueError(f"LidarNavEnv simulates on the CPU (pybullet); got device={device!r}"
                             ". Move data to another device in the policy or with TorchRL's "
                             "DeviceCastTransform / the collector's device arguments")
        super().__init__(batch_size=torch.Size([num_robots]), device=device)
        self.config = config = config or EnvConfig()
        self.num_robots = n = num_robots
        self.scenario_source = scenario_source or make_scenario_source(config.scenario)
        lidar = config.lidar
        self.world = ArenaWorld(n, lidar.max_range, lidar.height, lidar.num_threads,
                                lidar.cylinder_segments)
        self._beam_angles = beam_angles(lidar.num_beams, lidar.fov)
        self._all = np.arange(n)
        self._pose = np.zeros((n, 3))
        self._goal = np.zeros((n, 2))
        self._last_cmd = np.zeros((n, 2))
        self._queue = np.zeros((n, config.robot.latency_steps, 2))  # commands not yet executed
        self._steps = np.zeros(n, dtype=np.int64)
        self._ranges = np.zeros((n, lidar.num_beams))  # observed (noisy) ranges
        self._flags = np.zeros((n, 3), dtype=bool)  # success, collision, timeout
        # reward.progress_weight > 0: the distance to the goal (m) after the last step, and
        # with progress_distance=path each robot's path-distance field of its episode
        self._goal_distance = np.zeros(n)
        self._fields: list[np.ndarray | None] = [None] * n
        # obstacles of all arenas, padded to equal counts, for the exact contact check
        self._boxes = np.tile(_BOX_PAD, (n, 1, 1))
        self._cylinders = np.tile(_CYLINDER_PAD, (n, 1, 1))
        self.scenarios: list[Scenario | None] = [None] * n
        self._make_specs()
        self._set_seed(seed)

    # ------------------------------------------------------------------ specs
    def _make_specs(self) -> None:
        n, cfg = self.num_robots, self.config
        bs = self.batch_size
        r = cfg.lidar.max_range
        flt = torch.float32

        def flag():
            return Categorical(2, shape=(n, 1), dtype=torch.bool)

        self.observation_spec = Composite(
            nav=Composite(
                sectors=Bounded(0.0, r, shape=(n, cfg.lidar.num_sectors), dtype=flt),
                goal_polar=Unbounded(shape=(n, 2), dtype=flt),
                last_action=Unbounded(shape=(n, 2), dtype=flt),
                shape=bs,
            ),
            lidar=Composite(ranges=Bounded(0.0, r, shape=(n, cfg.lidar.num_beams), dtype=flt),
                            shape=bs),
            pose=Unbounded(shape=(n, 3), dtype=flt),
            goal_xy=Unbounded(shape=(n, 2), dtype=flt),
            info=Composite(success=flag(), collision=flag(), timeout=flag(), shape=bs),
            shape=bs,
        )
        self.action_spec = Bounded(-1.0, 1.0, shape=(n, 2), dtype=flt)
        self.reward_spec = Unbounded(shape=(n, 1), dtype=flt)
        self.done_spec = Composite(done=flag(), terminated=flag(), truncated=flag(), shape=bs)

    # ------------------------------------------------------------------ seeding
    def _set_seed(self, seed: int | None) -> None:
        root = np.random.SeedSequence(seed)
        children = root.spawn(self.num_robots + 1)
        self._scenario_rngs = [np.random.default_rng(c) for c in children[:-1]]
        self._noise_rng = np.random.default_rng(children[-1])
        # noise.stream=episode: one generator per running episode (see _episode_noise)
        self._noise_entropy = root.entropy
        self._episode_rngs: list[np.random.Generator | None] = [None] * self.num_robots
        self._episodes_begun = np.zeros(self.num_robots, dtype=np.int64)

    def _episode_noise(self, i: int, scenario: Scenario) -> np.random.Generator:
        """Robot i's noise generator for the episode of ``scenario`` (``noise.stream=episode``):
        keyed by the scenario's index when it has one (evaluation: the same noise for every
        system on scenario j), else by the robot and its episode count."""
        key = ((_NOISE_NAMESPACE, 0, scenario.index) if scenario.index is not None
               else (_NOISE_NAMESPACE, 1, i, int(self._episodes_begun[i])))
        return np.random.default_rng(np.random.SeedSequence(self._noise_entropy, spawn_key=key))

    def rng_state(self) -> dict:
        """The scenario and noise generators' states (for checkpoints)."""
        state = {"scenario": [g.bit_generator.state for g in self._scenario_rngs],
                 "noise": self._noise_rng.bit_generator.state}
        if self.config.noise.stream == "episode":
            state["episode_noise"] = [None if g is None else g.bit_generator.state
                                      for g in self._episode_rngs]
            state["episodes_begun"] = self._episodes_begun.copy()
        return state

    def set_rng_state(self, state: dict) -> None:
        if len(state["scenario"]) != self.num_robots:
            raise ValueError(f"RNG state is for {len(state['scenario'])} robots, this env has "
                             f"{self.num_robots}")
        for g, s in zip(self._scenario_rngs, state["scenario"], strict=True):
            g.bit_generator.state = s
        self._noise_rng.bit_generator.state = state["noise"]
        if self.config.noise.stream == "episode":
            if "episode_noise" not in state:
                raise ValueError("RNG state has no per-episode noise generators: it was saved "
                                 "with noise.stream=shared, this env has noise.stream=episode")
            for i, s in enumerate(state["episode_noise"]):
                self._episode_rngs[i] = None
                if s is not None:
                    self._episode_rngs[i] = np.random.default_rng()
                    self._episode_rngs[i].bit_generator.state = s
            self._episodes_begun = np.asarray(state["episodes_begun"], dtype=np.int64).copy()

    # ------------------------------------------------------------------ run state
    _STATE = ("_pose", "_goal", "_last_cmd", "_queue", "_steps", "_ranges", "_flags")

    def get_extra_state(self) -> dict:
        """Everything a resumed run needs to continue the current episodes exactly: poses,
        goals, command queue, step counts, last scan, flags, the scenarios and the RNGs (part
        of ``state_dict()``)."""
        return {**{k: getattr(self, k).copy() for k in self._STATE},
                "goal_distance": self._goal_distance.copy(),
                "scenarios": list(self.scenarios), "rng": self.rng_state()}

    def set_extra_state(self, state: dict) -> None:
        if len(state["scenarios"]) != self.num_robots:
            raise ValueError(f"env state is for {len(state['scenarios'])} robots, this env has "
                             f"{self.num_robots}")
        for k in self._STATE:
            if getattr(self, k).shape != state[k].shape:
                raise ValueError(f"env state {k} has shape {state[k].shape}, this env "
                                 f"{getattr(self, k).shape} (another env config?)")
            setattr(self, k, state[k].copy())
        for i, scenario in enumerate(state["scenarios"]):
            self.scenarios[i] = scenario
            if scenario is not None:
                self._install_arena(i, scenario.arena)
                self._plan_progress(i)
        # checkpoints from before the progress term have no goal_distance: recompute it
        if "goal_distance" in state:
            self._goal_distance = state["goal_distance"].copy()
        elif self.config.reward.progress_weight > 0 and all(
                sc is not None for sc in self.scenarios):
            self._goal_distance = self._distance_to_goal(self._all)
        self.set_rng_state(state["rng"])

    # ------------------------------------------------------------------ geometry helpers
    def _install_arena(self, i: int, arena: Arena) -> None:
        if self.world.arenas[i] is not arena:
            self.world.set_arena(i, arena)
        self._boxes = _put_rows(self._boxes, i, arena.boxes, _BOX_PAD)
        self._cylinders = _put_rows(self._cylinders, i, arena.cylinders, _CYLINDER_PAD)

    def _clearance(self) -> np.ndarray:
        """Distance (m) from each robot centre to the nearest obstacle surface, ``[N]``."""
        xy = self._pose[:, :2]
        return np.minimum(box_distance(xy, self._boxes).min(-1),
                          cylinder_distance(xy, self._cylinders).min(-1))

    def _plan_progress(self, i: int) -> None:
        """Robot i's path-distance field for the progress term (``progress_distance=path``)."""
        reward = self.config.reward
        if reward.progress_weight > 0 and reward.progress_distance == "path":
            scenario = self.scenarios[i]
            self._fields[i] = goal_distance_field(scenario.arena, scenario.goal,
                                                  reward.progress_clearance, _FIELD_RESOLUTION)

    def _distance_to_goal(self, idx: np.ndarray) -> np.ndarray:
        """Distance (m) from the robots ``idx`` to their goals: straight or along the free
        space, as ``reward.progress_distance`` says (``inf`` where no path is left)."""
        if self.config.reward.progress_distance == "euclidean":
            to_goal = self._goal[idx] - self._pose[idx, :2]
            return np.hypot(to_goal[:, 0], to_goal[:, 1])
        return np.array([field_distance(self._fields[i], self.scenarios[i].arena.bounds[:2],
                                        _FIELD_RESOLUTION, self._pose[i, :2]) for i in idx],
                        dtype=float)

    def _scan(self, idx: np.ndarray) -> np.ndarray:
        """True (noise-free) ranges ``[len(idx), B]`` (m) for the robots ``idx``."""
        pose = self._pose[idx]
        return self.world.cast(idx, pose[:, :2], pose[:, 2:3] + self._beam_angles)

    def _noisy(self, value: np.ndarray, std: float, clip: float, idx: np.ndarray) -> np.ndarray:
        """``value`` ``[len(idx), ...]`` (rows: the robots ``idx``) plus clipped Gaussian noise."""
        if std == 0:
            return value
        if self.config.noise.stream == "episode":
            noise = np.stack([self._episode_rngs[i].standard_normal(value.shape[1:])
                              for i in idx]) * std
        else:
            noise = self._noise_rng.standard_normal(value.shape) * std
        return value + np.clip(noise, -clip, clip)

    def _observe(self, idx: np.ndarray, true_ranges: np.ndarray) -> None:
        noise = self.config.noise
        self._ranges[idx] = np.clip(
            self._noisy(true_ranges, noise.range_std, noise.range_clip, idx),
            0.0, self.config.lidar.max_range)

    # ------------------------------------------------------------------ TorchRL API
    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        self._open()
        mask = None if tensordict is None else tensordict.get("_reset", None)
        if mask is None:
            idx = self._all
        else:
            idx = np.flatnonzero(mask.reshape(self.num_robots).cpu().numpy())
        for i in idx:
            scenario = self.scenario_source.sample(self._scenario_rngs[i])
            self.scenarios[i] = scenario
            if self.config.noise.stream == "episode":
                self._episode_rngs[i] = self._episode_noise(int(i), scenario)
                self._episodes_begun[i] += 1
            self._install_arena(int(i), scenario.arena)
            self._pose[i] = scenario.start
            self._goal[i] = scenario.goal
            self._plan_progress(int(i))
        if len(idx):
            if self.config.reward.progress_weight > 0:
                self._goal_distance[idx] = self._distance_to_goal(idx)
            self._last_cmd[idx] = 0.0
            self._queue[idx] = 0.0
            self._steps[idx] = 0
            self._flags[idx] = False
            self._observe(idx, self._scan(idx))
        return self._output(np.zeros(self.num_robots, dtype=bool))

    def _open(self) -> None:
        if self._closed:
            raise RuntimeError("LidarNavEnv is closed: make a new env to go on")

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        self._open()
        cfg = self.config
        command = action_to_velocity(self._checked_action(tensordict), cfg.robot.v_max,
                                     cfg.robot.w_max)
        if cfg.robot.latency_steps:
            executed = self._queue[:, 0].copy()
            self._queue[:, :-1] = self._queue[:, 1:]
            self._queue[:, -1] = command
        else:
            executed = command
        executed = self._noisy(executed, cfg.noise.action_std, cfg.noise.action_clip, self._all)
        executed[:, 0] = np.clip(executed[:, 0], 0.0, cfg.robot.v_max)
        executed[:, 1] = np.clip(executed[:, 1], -cfg.robot.w_max, cfg.robot.w_max)
        self._pose = unicycle_step(self._pose, executed, cfg.robot.dt)
        self._last_cmd = command
        self._steps += 1

        true_ranges = self._scan(self._all)
        l_min = true_ranges.min(-1)
        term = cfg.termination
        to_goal = self._goal - self._pose[:, :2]
        success = np.hypot(to_goal[:, 0], to_goal[:, 1]) < term.goal_radius
        collision = (l_min < term.collision_range) | (self._clearance() < cfg.robot.radius)
        collision &= ~success
        terminated = success | collision
        timeout = (self._steps >= term.max_steps) & ~terminated
        progress = None
        if cfg.reward.progress_weight > 0:
            distance = self._distance_to_goal(self._all)
            progress = progress_reward(self._goal_distance, distance, cfg.reward.progress_weight)
            # where no path is left (inside an obstacle's clearance) keep the last distance
            self._goal_distance = np.where(np.isfinite(distance), distance, self._goal_distance)
        reward = navigation_reward(executed, l_min, success, collision, cfg.reward, progress)
        self._observe(self._all, true_ranges)
        self._flags = np.stack((success, collision, timeout), axis=-1)
        out = self._output(terminated | timeout)
        out.set("reward", torch.from_numpy(reward.astype(np.float32)).unsqueeze(-1))
        out.set("terminated", torch.from_numpy(terminated).unsqueeze(-1))
        out.set("truncated", torch.from_numpy(timeout).unsqueeze(-1))
        return out

    def _checked_action(self, tensordict: TensorDictBase) -> np.ndarray:
        action = tensordict.get("action", None)
        if action is None:
            raise KeyError("LidarNavEnv.step: the input TensorDict has no 'action' entry")
        expected = (self.num_robots, 2)
        if tuple(action.shape) != expected:
            raise ValueError(f"LidarNavEnv.step: 'action' must have shape {expected} "
                             f"(robots, [v, omega] in actor space), got {tuple(action.shape)}")
        action = action.detach().cpu().numpy().astype(np.float64)
        finite = np.isfinite(action).all(-1)
        if not finite.all():
            raise ValueError("LidarNavEnv.step: non-finite (NaN/inf) action for robot(s) "
                             f"{np.flatnonzero(~finite).tolist()}")
        if self.config.out_of_bounds_action == "clip":
            return np.clip(action, -1.0, 1.0)
        worst = float(np.abs(action).max())
        if worst > 1.0 + 1e-6:
            raise ValueError(
                f"LidarNavEnv.step: action outside [-1, 1] (|a| up to {worst:.4g}); clip it "
                "in the policy (e.g. an exploration module with safe=True) or set "
                "out_of_bounds_action='clip'"
            )
        return action

    def _output(self, done: np.ndarray) -> TensorDictBase:
        # The layout is fixed by the specs, so the TensorDicts are built without validation
        # (``_new_unsafe``): 15x cheaper than the checked constructor, which matters at N = 1.
        bs, dev = self.batch_size, self.device

        def f32(x: np.ndarray) -> torch.Tensor:
            return torch.from_numpy(x.astype(np.float32))

        ranges = self._ranges.astype(np.float32)
        flags = torch.from_numpy(self._flags.copy())
        nav = TensorDict._new_unsafe({
            "sectors": torch.from_numpy(sector_minima(ranges, self.config.lidar.num_sectors)),
            "goal_polar": f32(goal_polar(self._pose, self._goal)),
            "last_action": f32(self._last_cmd),
        }, batch_size=bs, device=dev)
        info = TensorDict._new_unsafe({
            "success": flags[:, 0:1], "collision": flags[:, 1:2], "timeout": flags[:, 2:3],
        }, batch_size=bs, device=dev)
        return TensorDict._new_unsafe({
            "nav": nav,
            "lidar": TensorDict._new_unsafe({"ranges": torch.from_numpy(ranges)}, batch_size=bs,
                                            device=dev),
            "pose": f32(self._pose),
            "goal_xy": f32(self._goal),
            "info": info,
            "done": torch.from_numpy(done).unsqueeze(-1),
        }, batch_size=bs, device=dev)

    # ------------------------------------------------------------------ extras
    @property
    def beam_angles(self) -> np.ndarray:
        """Beam directions (rad, robot frame), right to left, ``[B]``."""
        return self._beam_angles.copy()

    @property
    def pending_commands(self) -> np.ndarray:
        """Commands sent but not yet executed (the latency queue), oldest first: ``[N,
        latency_steps, 2]`` (v m/s, omega rad/s)."""
        return self._queue.copy()

    @property
    def step_count(self) -> np.ndarray:
        """Steps taken in the current episode, per robot ``[N]``."""
        return self._steps.copy()

    def close(self, *, raise_if_closed: bool = True) -> None:
        self._closed = True
        self.world.close()
        super().close(raise_if_closed=raise_if_closed)

    def __repr__(self) -> str:
        c = self.config
        return (f"LidarNavEnv(num_robots={self.num_robots}, beams={c.lidar.num_beams}, "
                f"sectors={c.lidar.num_sectors}, dt={c.robot.dt}, "
                f"scenario={type(self.scenario_source).__name__})")
