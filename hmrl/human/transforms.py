"""TorchRL transforms of the H-MCDM: ask the human, fuse, and hand the fused action to the
replay buffer.

Put them in this order (TorchRL applies the inverse path of a ``Compose`` last-to-first)::

    Compose(nav_observation(), LocalOptimumDetector(...), alert_detector(),
            HMCDMFusion(weight), HumanInput(operator, weight))

On the inverse path (before the env executes) ``HumanInput`` writes ``("human", "action")``
(actor space) and ``("human", "active")``; ``HMCDMFusion`` moves the policy's action to
``("machine", "action")`` and writes the fused action to ``"action"``, which the env executes.

TorchRL's collector stores the *policy's* ``"action"``, not what an inverse transform wrote, so
``HMCDMFusion`` also copies the executed action, a_m, a_h, the flag and w_m into the step's
``"next"`` under ``"hmcdm"``; :func:`store_executed_action` (the collector's ``postproc``) puts
them back at the root: ``"action"`` = executed (fused) action, ``("machine", "action")`` = a_m,
``("human", ...)`` and ``"w_m"``. That is what the critic trains on.
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import Transform

from hmrl.envs.transforms import LocalOptimumDetector
from hmrl.fusion import adaptive_weight, fuse_actions, linear_weight
from hmrl.geometry import velocity_to_action
from hmrl.human.operators import Operator

__all__ = [
    "HMCDM_KEYS",
    "HMCDMFusion",
    "HumanInput",
    "MachineWeight",
    "alert_detector",
    "store_executed_action",
]

#: Keys the replay buffer keeps besides the plain TD3 ones.
HMCDM_KEYS = (("machine", "action"), ("human", "action"), ("human", "active"), "w_m")


class MachineWeight:
    """w_m per robot: ``constant`` (paper: 0.5), ``linear`` decay over training frames, or
    ``adaptive`` to the surroundings (lower near obstacles, from the nearest lidar sector)."""

    def __init__(self, kind: str = "constant", w_m: float = 0.5, w_end: float = 0.9,
                 decay_frames: int = 200_000, near: float = 0.5, far: float = 2.0) -> None:
        if kind not in ("constant", "linear", "adaptive"):
            raise ValueError(f"w_m schedule must be constant, linear or adaptive, got {kind!r}")
        for name, value in (("w_m", w_m), ("w_end", w_end)):
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"fusion.{name} must be in [0, 1], got {value}")
        if kind == "adaptive" and not 0 <= near < far:
            raise ValueError("fusion: adaptive w_m needs 0 <= near < far (m)")
        self.kind, self.w_m, self.w_end = kind, w_m, w_end
        self.decay_frames, self.near, self.far = decay_frames, near, far
        self.frames = 0

    def step(self, frames: int) -> None:
        self.frames += frames

    def __call__(self, tensordict: TensorDictBase) -> torch.Tensor:
        n = tensordict.batch_size[0]
        if self.kind == "adaptive":
            clearance = tensordict.get(("nav", "sectors")).amin(-1, keepdim=True)
            return adaptive_weight(clearance, self.w_m, self.w_end, self.near, self.far)
        w = self.w_m if self.kind == "constant" else linear_weight(
            self.frames, self.w_m, self.w_end, self.decay_frames)
        return torch.full((n, 1), float(w))


class HumanInput(Transform):
    """Asks the operator every step (never blocking) and writes ``("human", "action")``
    (actor space [-1, 1]^2) and ``("human", "active")`` [N, 1] for the fusion."""

    def __init__(self, operator: Operator, weight: MachineWeight) -> None:
        super().__init__(in_keys=[], out_keys=[])
        self.operator = operator
        self.weight = weight
        self._bound = False
        self.last_ltp_choice: torch.Tensor | None = None

    def _base(self):
        return self.parent.base_env if hasattr(self.parent, "base_env") else self.parent

    def _reset(self, tensordict, tensordict_reset):
        base = self._base()
        if not self._bound:
            self.operator.bind(base)
            self._bound = True
        mask = None if tensordict is None else tensordict.get("_reset", None)
        robots = np.arange(base.num_robots) if mask is None else \
            np.flatnonzero(mask.reshape(-1).numpy())
        self.operator.reset(robots)
        return tensordict_reset

    def _inv_call(self, tensordict: TensorDictBase) -> TensorDictBase:
        base = self._base()
        machine = tensordict.get("action")
        command = self.operator.command(tensordict, machine, self.weight(tensordict))
        robot = base.config.robot
        tensordict.set(("human", "action"),
                       velocity_to_action(command.action, robot.v_max, robot.w_max).clamp(-1, 1))
        tensordict.set(("human", "active"), command.active.reshape(-1, 1))
        tensordict.set(("human", "ltp_choice"), command.ltp_choice.reshape(-1, 1))
        self.last_ltp_choice = command.ltp_choice
        return tensordict


class HMCDMFusion(Transform):
    """``a = w_m a_m + (1 - w_m) a_h`` where the human is active, a_m elsewhere.

    ``mode="human_only"`` executes a_h always (the paper's Human strategy).
    """

    def __init__(self, weight: MachineWeight, mode: str = "fuse") -> None:
        if mode not in ("fuse", "human_only"):
            raise ValueError(f"fusion mode must be 'fuse' or 'human_only', got {mode!r}")
        super().__init__(in_keys=[], out_keys=[])
        self.weight = weight
        self.mode = mode

    def _inv_call(self, tensordict: TensorDictBase) -> TensorDictBase:
        machine = tensordict.get("action")
        human = tensordict.get(("human", "action"))
        active = tensordict.get(("human", "active"))
        if self.mode == "human_only":
            w_m = torch.zeros_like(machine[..., :1])
            active = torch.ones_like(active)
        else:
            w_m = self.weight(tensordict).to(machine.dtype)
        fused = fuse_actions(machine, human, w_m, active)
        tensordict.set(("machine", "action"), machine)
        tensordict.set("w_m", w_m)
        tensordict.set(("human", "active"), active)
        tensordict.set("action", fused)
        return tensordict

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase
              ) -> TensorDictBase:
        record = {
            "action": tensordict.get("action"),
            "machine_action": tensordict.get(("machine", "action")),
            "human_action": tensordict.get(("human", "action")),
            "human_active": tensordict.get(("human", "active")),
            "w_m": tensordict.get("w_m"),
        }
        for key, value in record.items():
            next_tensordict.set(("hmcdm", key), value)
        return next_tensordict

    def _reset(self, tensordict, tensordict_reset):
        n = tensordict_reset.batch_size[0]
        for key, value in _blank_record(n).items():
            tensordict_reset.set(("hmcdm", key), value)
        return tensordict_reset

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        n = observation_spec.shape[0]
        act = Bounded(-1.0, 1.0, shape=(n, 2))
        observation_spec["hmcdm"] = Composite(
            action=act.clone(), machine_action=act.clone(), human_action=act.clone(),
            human_active=Categorical(2, shape=(n, 1), dtype=torch.bool),
            w_m=Unbounded(shape=(n, 1)), shape=(n,))
        return observation_spec


def _blank_record(n: int) -> dict[str, torch.Tensor]:
    return {"action": torch.zeros(n, 2), "machine_action": torch.zeros(n, 2),
            "human_action": torch.zeros(n, 2), "human_active": torch.zeros(n, 1, dtype=torch.bool),
            "w_m": torch.ones(n, 1)}


def store_executed_action(data: TensorDictBase) -> TensorDictBase:
    """Collector ``postproc``: the executed (fused) action becomes the stored ``"action"``;
    a_m, a_h, the flag and w_m are kept beside it (see the module docstring)."""
    rec = data.get(("next", "hmcdm"))
    data.set(("machine", "action"), rec.get("machine_action"))
    data.set("action", rec.get("action"))
    data.set(("human", "action"), rec.get("human_action"))
    data.set(("human", "active"), rec.get("human_active"))
    data.set("w_m", rec.get("w_m"))
    return data


def alert_detector(window: int = 30, min_displacement: float = 0.2) -> LocalOptimumDetector:
    """The stagnation alert: the local-optimum rule on a shorter window, as ``("human",
    "alert")``, for operators to see (the evaluation keeps ``("info", "stuck")``)."""
    return LocalOptimumDetector(window, min_displacement, out_key=("human", "alert"))
