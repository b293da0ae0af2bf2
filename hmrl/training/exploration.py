"""Optional exploration trick of the public reference implementation (off by default)."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase


class ForcedTurnNearObstacles(TensorDictModuleBase):
    """Near an obstacle, sometimes hold a random turn-in-place for 8-14 steps.

    When the closest sector is nearer than ``distance`` (m) and no bout is running, a bout
    starts with ``probability``: the action becomes ``(-1, u)`` (v = 0, random omega) for a
    random 8-14 steps. Per-robot state; it resets when the robot's episode does.
    """

    in_keys = [("nav", "sectors"), "action"]
    out_keys = ["action"]

    def __init__(self, distance: float = 0.6, probability: float = 0.15) -> None:
        super().__init__()
        self.distance = distance
        self.probability = probability
        self._left: torch.Tensor | None = None
        self._turn: torch.Tensor | None = None

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        sectors = tensordict.get(("nav", "sectors"))
        action = tensordict.get("action").clone()
        batch = action.shape[:-1]
        if self._left is None or self._left.shape != batch:
            self._left = torch.zeros(batch, dtype=torch.int64)
            self._turn = torch.zeros(batch)
        is_init = tensordict.get("is_init", None)
        if is_init is not None:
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
