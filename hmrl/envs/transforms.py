"""Environment transforms: the paper's 24-dim observation and the local-optimum detector."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from tensordict import NestedKey, TensorDictBase
from torchrl.data import Categorical, Composite
from torchrl.envs import CatTensors, Transform

from hmrl.state import ResizingBuffers

__all__ = ["OBSERVATION_KEYS", "LocalOptimumDetector", "nav_observation"]

#: The parts of the paper's state, in its order: 20 sectors, goal (distance, bearing), last (v, w).
OBSERVATION_KEYS: tuple[NestedKey, ...] = (
    ("nav", "sectors"),
    ("nav", "goal_polar"),
    ("nav", "last_action"),
)


def nav_observation(
    in_keys: Sequence[NestedKey] = OBSERVATION_KEYS, out_key: NestedKey = "observation"
) -> CatTensors:
    """Concatenate the state parts into the policy input (24-dim with the default env).

    The parts are kept (``del_keys=False``) and their order is the paper's (``sort=False``).
    Put goal-substituting transforms (LTP) *before* this one.
    """
    return CatTensors(in_keys=list(in_keys), out_key=out_key, del_keys=False, sort=False)


class LocalOptimumDetector(ResizingBuffers, Transform):
    """The paper's local-optimum rule: flags ``stuck`` when the robot has moved less than
    ``min_displacement`` (m) between the pose ``window`` steps ago and now.

    Reads the world-frame position ``pose_key[..., :2]`` and writes a bool ``[*batch, 1]``
    under ``out_key``. The first ``window`` steps of an episode are never stuck. Applied at
    reset too (partial resets clear only the robots that reset).

    The window lives in two CPU buffers (in ``state_dict``; moved back to the CPU if the
    module is moved) and is updated through numpy views of them: a step is a handful of
    numpy calls instead of some twenty torch calls, whose per-call overhead dominated at
    small batches (docs/performance.md). The displacement is computed in float64 from the
    float32 positions.
    """

    def __init__(self, window: int = 50, min_displacement: float = 0.2,
                 pose_key: NestedKey = "pose", out_key: NestedKey = ("info", "stuck")) -> None:
        if window < 1 or min_displacement <= 0:
            raise ValueError("LocalOptimumDetector needs window >= 1 and min_displacement > 0 m")
        super().__init__(in_keys=[pose_key], out_keys=[out_key])
        self.window = window
        self.min_displacement = min_displacement
        # buffers (in state_dict): positions [*batch, window + 1, 2] (ring), steps since reset
        self.register_buffer("_history", torch.zeros(0, window + 1, 2))
        self.register_buffer("_count", torch.zeros(0, dtype=torch.int64))

    def _views(self) -> tuple[np.ndarray, np.ndarray]:
        """numpy views of the buffers, flattened over the batch: ``[M, window + 1, 2]``
        positions and ``[M]`` counts. Writes through them are writes to the buffers."""
        if self._history.device.type != "cpu":  # moved with its env: the window stays here
            self._history = self._history.cpu()
        if self._count.device.type != "cpu":
            self._count = self._count.cpu()
        if not self._history.is_contiguous():  # a view must not silently be a copy
            self._history = self._history.contiguous()
        return (self._history.numpy().reshape(-1, self.window + 1, 2),
                self._count.numpy().reshape(-1))

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        xy = tensordict_reset.get(self.in_keys[0])[..., :2]
        batch = xy.shape[:-1]
        if self._history.shape[:-2] != batch:
            self._history = xy.detach().cpu().float().unsqueeze(-2).expand(
                *batch, self.window + 1, 2).clone()
            self._count = torch.zeros(batch, dtype=torch.int64)
        mask = tensordict.get("_reset", None) if tensordict is not None else None
        mask = torch.ones(batch, dtype=torch.bool) if mask is None else mask.reshape(batch)
        history, count = self._views()
        rows = mask.reshape(-1).cpu().numpy()
        history[rows] = _positions(xy)[rows, None]
        count[rows] = 0
        tensordict_reset.set(self.out_keys[0], self._stuck(history, count, xy))
        return tensordict_reset

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase
              ) -> TensorDictBase:
        if not self._count.numel():
            raise RuntimeError("LocalOptimumDetector: reset the environment before stepping")
        xy = next_tensordict.get(self.in_keys[0])[..., :2]
        history, count = self._views()
        count += 1
        history[np.arange(len(count)), count % (self.window + 1)] = _positions(xy)
        next_tensordict.set(self.out_keys[0], self._stuck(history, count, xy))
        return next_tensordict

    def _stuck(self, history: np.ndarray, count: np.ndarray, xy: torch.Tensor) -> torch.Tensor:
        """The flag ``[*batch, 1]`` (on ``xy``'s device) from the window (:meth:`_views`)."""
        rows, size = np.arange(len(count)), self.window + 1
        now = history[rows, count % size].astype(np.float64)
        then = history[rows, (count + 1) % size].astype(np.float64)
        moved = np.hypot(now[:, 0] - then[:, 0], now[:, 1] - then[:, 1])
        stuck = (count >= self.window) & (moved < self.min_displacement)
        return torch.from_numpy(stuck).reshape(*xy.shape[:-1], 1).to(xy.device)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        shape = (*observation_spec.shape, 1)
        observation_spec.set(self.out_keys[0], Categorical(2, shape=shape, dtype=torch.bool,
                                                           device=observation_spec.device))
        return observation_spec

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        raise RuntimeError("LocalOptimumDetector is stateful and works only inside an env")


def _positions(xy: torch.Tensor) -> np.ndarray:
    """``xy`` [*batch, 2] as a float32 ``[M, 2]`` numpy array (the buffer's dtype)."""
    return xy.detach().reshape(-1, 2).to("cpu", torch.float32).numpy()


#: ``("info", "family")`` codes: the index of a scenario's family in this tuple (-1: unknown)
FAMILY_CODES = ("procedural", "cul_de_sac", "rooms", "office", "clutter", "maze", "maps")


class FamilyTag(Transform):
    """Writes ``("info", "family")`` [N, 1] (int64, :data:`FAMILY_CODES` index) of the
    episode each robot is in, from the base env's scenarios, so that training on a mix of
    families can report per family. Only on a :class:`~hmrl.envs.LidarNavEnv` stack."""

    def __init__(self, out_key: NestedKey = ("info", "family")) -> None:
        super().__init__(in_keys=[], out_keys=[out_key])

    def _codes(self) -> torch.Tensor:
        scenarios = self.parent.base_env.scenarios
        return torch.tensor([[FAMILY_CODES.index(s.family) if s is not None and s.family in
                              FAMILY_CODES else -1] for s in scenarios], dtype=torch.int64)

    def _reset(self, tensordict, tensordict_reset):
        tensordict_reset.set(self.out_keys[0], self._codes())
        return tensordict_reset

    def _step(self, tensordict, next_tensordict):
        next_tensordict.set(self.out_keys[0], self._codes())  # before any reset: this episode's
        return next_tensordict

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        from torchrl.data import Unbounded

        shape = (*observation_spec.shape, 1)
        observation_spec.set(self.out_keys[0], Unbounded(shape=shape, dtype=torch.int64,
                                                         device=observation_spec.device))
        return observation_spec
