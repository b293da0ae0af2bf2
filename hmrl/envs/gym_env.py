"""Gymnasium view of the same world: one robot, the paper's 24-dim observation.

Registered as ``hmrl/LidarNav-v0`` when :mod:`hmrl` is imported::

    import gymnasium, hmrl
    env = gymnasium.make("hmrl/LidarNav-v0")
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
import torch
from tensordict import TensorDict

from hmrl.envs.config import EnvConfig
from hmrl.envs.lidar_nav import LidarNavEnv
from hmrl.envs.transforms import OBSERVATION_KEYS
from hmrl.registration import ENV_ID, register_envs

__all__ = ["ENV_ID", "LidarNavGymEnv", "register_envs"]

_MAX_GOAL_DISTANCE = 1.0e3  # m; a finite bound for the observation space


class LidarNavGymEnv(gymnasium.Env):
    """One robot of :class:`~hmrl.envs.LidarNavEnv` behind the gymnasium API.

    Observation: float32 ``[24]`` = 20 sectors (m), goal distance (m) and bearing (rad), last
    commanded (v, omega). Action: ``[2]`` in [-1, 1] (Eq. 2). ``info`` carries ``success``,
    ``collision``, ``timeout``, ``pose`` and ``goal_xy``. The 500-step limit is the env's own
    (``truncated``), so no ``TimeLimit`` wrapper is added.
    """

    metadata = {"render_modes": []}

    def __init__(self, config: EnvConfig | None = None) -> None:
        self._env = LidarNavEnv(1, config)
        cfg = self._env.config
        k, r = cfg.lidar.num_sectors, cfg.lidar.max_range
        # sectors (m) | goal distance (m), bearing (rad) | last v (m/s), omega (rad/s)
        low = np.array([0.0] * k + [0.0, -np.pi, 0.0, -cfg.robot.w_max], dtype=np.float32)
        high = np.array([r] * k + [_MAX_GOAL_DISTANCE, np.pi, cfg.robot.v_max, cfg.robot.w_max],
                        dtype=np.float32)
        self.observation_space = gymnasium.spaces.Box(low, high, dtype=np.float32)
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)

    @property
    def unwrapped_torchrl(self) -> LidarNavEnv:
        """The underlying batched TorchRL env (N = 1)."""
        return self._env

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self._env.set_seed(seed)
        td = self._env.reset()
        return self._obs(td), self._info(td)

    def step(self, action):
        action = torch.as_tensor(np.asarray(action, dtype=np.float32)).reshape(1, -1)
        td = self._env.step(TensorDict({"action": action}, batch_size=[1]))["next"]
        return (self._obs(td), float(td["reward"]), bool(td["terminated"]),
                bool(td["truncated"]), self._info(td))

    def close(self) -> None:
        self._env.close(raise_if_closed=False)

    @staticmethod
    def _obs(td) -> np.ndarray:
        return torch.cat([td[k] for k in OBSERVATION_KEYS], dim=-1)[0].numpy()

    @staticmethod
    def _info(td) -> dict[str, Any]:
        info = {k: bool(td["info", k]) for k in ("success", "collision", "timeout")}
        info["pose"] = td["pose"][0].numpy()
        info["goal_xy"] = td["goal_xy"][0].numpy()
        return info
