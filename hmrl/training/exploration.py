"""Exploration modules of the behaviour policy: random warm-up and an optional trick of the
public reference implementation (forced turns near obstacles, off by default).

Their run state is in buffers, so ``state_dict()`` of the behaviour policy (and so the
checkpoint) holds it.
"""

from __future__ import annotations

from collections.abc import Callable

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.data import Composite, TensorSpec

from hmrl.state import ResizingBuffers

__all__ = ["ForcedTurnNearObstacles", "RandomWarmup"]


class RandomWarmup(TensorDictModuleBase):
    """Uniform random actions from ``action_spec`` for the first ``frames`` env frames, then
    ``policy``. Inside the behaviour policy (instead of the collector's ``init_random_frames``,
    which bypasses the policy), so that H-MCDM fuses the warm-up actions too. Counts the frames
    it acted for (a buffer); a deterministic exploration type does not bypass it: use it only
    in training policies."""

    def __init__(self, policy: Callable[[TensorDictBase], TensorDictBase],
                 action_spec: TensorSpec, frames: int, action_key="action") -> None:
        super().__init__()
        if frames < 0:
            raise ValueError(f"RandomWarmup: frames must be >= 0, got {frames}")
        self.policy, self.action_spec, self.frames = policy, action_spec, int(frames)
        self.action_key = action_key
        self.in_keys = list(getattr(policy, "in_keys", ["observation"]))
        self.out_keys = list(getattr(policy, "out_keys", [action_key]))
        self.register_buffer("frames_seen", torch.zeros((), dtype=torch.int64))
        # what it writes, so that a collector does not dry-run it to find out
        self.spec = Composite({action_key: action_spec.clone()})

    @property
    def warming_up(self) -> bool:
        return int(self.frames_seen) < self.frames

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self.warming_up:
            tensordict.set(self.action_key, self.action_spec.rand(tensordict.batch_size))
        else:
            tensordict = self.policy(tensordict)
        self.frames_seen += tensordict.numel()
        return tensordict


class ForcedTurnNearObstacles(ResizingBuffers, TensorDictModuleBase):
    """Near an obstacle, sometimes hold a random turn-in-place for 8-14 steps.

    When the closest sector is nearer than ``distance`` (m) and no bout is running, a bout
    starts with ``probability``: the action becomes ``(-1, u)`` (v = 0, random omega) for a
    random 8-14 steps. Per-robot state (buffers); a robot's bout ends when its episode
    restarts (``"is_init"``, from ``torchrl.envs.InitTracker``, which the hmrl stacks add).
    """

    in_keys = [("nav", "sectors"), "action", "is_init"]
    out_keys = ["action"]

    def __init__(self, distance: float = 0.6, probability: float = 0.15) -> None:
        super().__init__()
        self.distance = distance
        self.probability = probability
        self.register_buffer("_left", torch.zeros(0, dtype=torch.int64))
        self.register_buffer("_turn", torch.zeros(0))

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        sectors = tensordict.get(("nav", "sectors"))
        action = tensordict.get("action").clone()
        batch = action.shape[:-1]
        if self._left.shape != batch:
            self._left = torch.zeros(batch, dtype=torch.int64)
            self._turn = torch.zeros(batch)
        is_init = tensordict.get("is_init", None)
        if is_init is None:
            raise KeyError("ForcedTurnNearObstacles reads new episodes from 'is_init': add "
                           "torchrl.envs.InitTracker() to the env")
        self._left[is_init.reshape(batch)] = 0
        start = ((self._left == 0) & (sectors.amin(-1) < self.distance)
                 & (torch.rand(batch) < self.probability))
        self._left[start] = torch.randint(8, 15, (int(start.sum()),))
        self._turn[start] = torch.rand(int(start.sum())) * 2 - 1
        active = self._left > 0
        action[active] = torch.stack((-torch.ones_like(self._turn), self._turn), -1)[active]
        self._left[active] -= 1
        tensordict.set("action", action)
        return tensordict
