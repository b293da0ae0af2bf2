"""TorchRL transforms of the H-MCDM: ask the human, fuse, and hand the fused action to the
replay buffer.

**In the behaviour policy** (the default, :class:`HMCDMPolicy`): the machine policy writes a_m,
:class:`HumanInput` writes ``("human", "action")`` (actor space) and ``("human", "active")``,
:class:`HMCDMFusion` moves a_m to ``("machine", "action")`` and writes the fused action to
``"action"``. A TorchRL collector stores what the policy wrote, so the executed (fused) action
reaches the replay buffer with nothing else to remember (TorchRL's exploration modules work
the same way). The operator learns of new episodes from ``"is_init"``
(``torchrl.envs.InitTracker``).

**On the env** (the same two transforms on the inverse path, last-to-first in a ``Compose``)::

    Compose(nav_observation(), LocalOptimumDetector(...), alert_detector(),
            HMCDMFusion(weight), HumanInput(operator, weight))

There TorchRL's collector still stores the *policy's* ``"action"``, not what an inverse
transform wrote, so ``HMCDMFusion`` also copies the executed action, a_m, a_h, the flag and w_m
into the step's ``("next", "hmcdm")`` and the collector needs ``postproc=``
:data:`store_executed_action` to put them back at the root.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from tensordict.utils import NestedKey
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import Transform

from hmrl.envs.transforms import LocalOptimumDetector
from hmrl.fusion import adaptive_weight, fuse_actions, linear_weight
from hmrl.geometry import velocity_to_action
from hmrl.human.operators import Operator

__all__ = [
    "HMCDM_KEYS",
    "HMCDMFusion",
    "HMCDMPolicy",
    "HumanInput",
    "MachineWeight",
    "alert_detector",
    "executed_action_postproc",
    "store_executed_action",
]

#: Keys the replay buffer keeps besides the plain TD3 ones.
HMCDM_KEYS = (("machine", "action"), ("human", "action"), ("human", "active"), "w_m")


class MachineWeight(torch.nn.Module):
    """w_m per robot: ``constant`` (paper: 0.5), ``linear`` decay over training frames, or
    ``adaptive`` to the surroundings (lower near obstacles, from the smallest value under
    ``clearance_key``, m). The frames seen (:meth:`step`) are a buffer, so the schedule is in
    ``state_dict()`` and resumes where it stopped."""

    def __init__(self, kind: str = "constant", w_m: float = 0.5, w_end: float = 0.9,
                 decay_frames: int = 200_000, near: float = 0.5, far: float = 2.0,
                 clearance_key: NestedKey = ("nav", "sectors")) -> None:
        if kind not in ("constant", "linear", "adaptive"):
            raise ValueError(f"w_m schedule must be constant, linear or adaptive, got {kind!r}")
        for name, value in (("w_m", w_m), ("w_end", w_end)):
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"fusion.{name} must be in [0, 1], got {value}")
        if kind == "adaptive" and not 0 <= near < far:
            raise ValueError("fusion: adaptive w_m needs 0 <= near < far (m)")
        super().__init__()
        self.kind, self.w_m, self.w_end = kind, w_m, w_end
        self.decay_frames, self.near, self.far = decay_frames, near, far
        self.clearance_key = clearance_key
        self.register_buffer("frames", torch.zeros((), dtype=torch.int64))

    def step(self, frames: int) -> None:
        """``frames`` more env frames of training (advances the linear schedule)."""
        self.frames += frames

    def forward(self, tensordict: TensorDictBase) -> torch.Tensor:
        n = tensordict.batch_size[0]
        if self.kind == "adaptive":
            clearance = tensordict.get(self.clearance_key).amin(-1, keepdim=True)
            return adaptive_weight(clearance, self.w_m, self.w_end, self.near, self.far)
        w = self.w_m if self.kind == "constant" else linear_weight(
            int(self.frames), self.w_m, self.w_end, self.decay_frames)
        return torch.full((n, 1), float(w))


class HumanInput(Transform):
    """Asks the operator every step (never blocking) and writes ``human_action_key`` (actor
    space [-1, 1]^d), ``human_active_key`` [N, 1] and ``choice_key`` [N, 1] (an LTP number,
    -1 = none) for the fusion and the LTP transform.

    Two placements: in a behaviour policy (called as a module; pass ``env`` or call
    :meth:`bind`; new episodes are read from ``init_key``, written by
    ``torchrl.envs.InitTracker``), or on an env's inverse path (binds to its parent and hears
    of resets from the env). The operator answers in physical units; ``to_actor`` maps them to
    actor space (default: the inverse of Eq. (2) with the base env's ``config.robot`` v_max
    and w_max; pass ``lambda a: a`` for an env whose operator already speaks actor space).
    The operator's own state (``Operator.state_dict``, when it has one) is part of this
    module's ``state_dict()``.
    """

    def __init__(self, operator: Operator, weight: MachineWeight,
                 to_actor: Callable[[torch.Tensor], torch.Tensor] | None = None,
                 action_key: NestedKey = "action",
                 human_action_key: NestedKey = ("human", "action"),
                 human_active_key: NestedKey = ("human", "active"),
                 choice_key: NestedKey = ("human", "ltp_choice"),
                 env=None, init_key: NestedKey = "is_init") -> None:
        super().__init__(in_keys=[], out_keys=[])
        self.operator = operator
        self.weight = weight
        self.to_actor = to_actor
        self.action_key, self.human_action_key = action_key, human_action_key
        self.human_active_key, self.choice_key = human_active_key, choice_key
        self.init_key = init_key
        self._env = None
        if env is not None:
            self.bind(env)

    def bind(self, env) -> None:
        """Attach the operator to ``env`` (a base env or a ``TransformedEnv`` over one)."""
        self._env = getattr(env, "base_env", env)
        self.operator.bind(self._env)

    def _base(self):
        if self._env is None:
            if self.parent is None:
                raise RuntimeError("HumanInput is not bound to an env: pass env=... or call "
                                   ".bind(env) before using it in a policy")
            self.bind(self.parent)
        return self._env

    def reset_robots(self, robots: np.ndarray) -> None:
        """New episodes for ``robots`` (indices): the operator forgets their plans."""
        self._base()
        self.operator.reset(np.asarray(robots, dtype=np.int64))

    def _reset(self, tensordict, tensordict_reset):
        n = tensordict_reset.batch_size[0]
        self._base()
        mask = None if tensordict is None else tensordict.get("_reset", None)
        robots = np.arange(n) if mask is None else np.flatnonzero(mask.reshape(-1).numpy())
        self.reset_robots(robots)
        return tensordict_reset

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Policy placement: reset the operator where ``init_key`` is set, then ask it."""
        self._base()
        is_init = tensordict.get(self.init_key, None)
        if is_init is None:
            raise KeyError(f"HumanInput in a policy reads new episodes from {self.init_key!r}:"
                           " add torchrl.envs.InitTracker() to the env")
        robots = np.flatnonzero(is_init.reshape(-1).numpy())
        if robots.size:
            self.reset_robots(robots)
        return self._inv_call(tensordict)

    def _actor_space(self, command: torch.Tensor) -> torch.Tensor:
        if self.to_actor is not None:
            return self.to_actor(command)
        robot = self._base().config.robot
        return velocity_to_action(command, robot.v_max, robot.w_max).clamp(-1, 1)

    def _inv_call(self, tensordict: TensorDictBase) -> TensorDictBase:
        machine = tensordict.get(self.action_key, None)
        if machine is None:
            raise KeyError(f"HumanInput: no machine action under {self.action_key!r}")
        command = self.operator.command(tensordict, machine, self.weight(tensordict))
        human = self._actor_space(command.action).to(machine.dtype)
        if human.shape != machine.shape:
            raise ValueError(f"HumanInput: the operator's action has shape {tuple(human.shape)}"
                             f", the machine's {tuple(machine.shape)}")
        if not torch.isfinite(human).all():
            raise ValueError("HumanInput: the operator's action contains NaN or inf")
        tensordict.set(self.human_action_key, human)
        tensordict.set(self.human_active_key, command.active.reshape(-1, 1))
        tensordict.set(self.choice_key, command.ltp_choice.reshape(-1, 1))
        return tensordict

    def get_extra_state(self) -> dict:
        state = getattr(self.operator, "state_dict", None)
        return {"operator": state() if state is not None else {}}

    def set_extra_state(self, state: dict) -> None:
        load = getattr(self.operator, "load_state_dict", None)
        if load is not None and state.get("operator"):
            self._base()  # the operator's per-robot state is sized at bind
            load(state["operator"])


class HMCDMFusion(Transform):
    """``a = w_m a_m + (1 - w_m) a_h`` where the human is active, a_m elsewhere.

    ``mode="human_only"`` executes a_h always (the paper's Human strategy). Reads the policy's
    ``action_key`` and the human's ``human_action_key`` / ``human_active_key``; writes the
    fused action to ``action_key`` (what the env executes), a_m to ``machine_action_key`` and
    w_m to ``w_m_key``. In a policy (:class:`HMCDMPolicy`) that is all; on an env it also
    copies all of it under ``("next", record_key)`` for :func:`executed_action_postproc`.
    """

    def __init__(self, weight: MachineWeight, mode: str = "fuse",
                 action_key: NestedKey = "action",
                 machine_action_key: NestedKey = ("machine", "action"),
                 human_action_key: NestedKey = ("human", "action"),
                 human_active_key: NestedKey = ("human", "active"),
                 w_m_key: NestedKey = "w_m", record_key: str = "hmcdm") -> None:
        if mode not in ("fuse", "human_only"):
            raise ValueError(f"fusion mode must be 'fuse' or 'human_only', got {mode!r}")
        super().__init__(in_keys=[], out_keys=[])
        self.weight = weight
        self.mode = mode
        self.action_key, self.machine_action_key = action_key, machine_action_key
        self.human_action_key, self.human_active_key = human_action_key, human_active_key
        self.w_m_key, self.record_key = w_m_key, record_key

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Policy placement: the same fusion, called as a module."""
        return self._inv_call(tensordict)

    def _inv_call(self, tensordict: TensorDictBase) -> TensorDictBase:
        machine = tensordict.get(self.action_key)
        human = tensordict.get(self.human_action_key)
        active = tensordict.get(self.human_active_key)
        if self.mode == "human_only":
            w_m = torch.zeros_like(machine[..., :1])
            active = torch.ones_like(active)
        else:
            w_m = self.weight(tensordict).to(machine.dtype)
        fused = fuse_actions(machine, human, w_m, active)
        tensordict.set(self.machine_action_key, machine)
        tensordict.set(self.w_m_key, w_m)
        tensordict.set(self.human_active_key, active)
        tensordict.set(self.action_key, fused)
        return tensordict

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase
              ) -> TensorDictBase:
        record = {
            "action": tensordict.get(self.action_key),
            "machine_action": tensordict.get(self.machine_action_key),
            "human_action": tensordict.get(self.human_action_key),
            "human_active": tensordict.get(self.human_active_key),
            "w_m": tensordict.get(self.w_m_key),
        }
        for key, value in record.items():
            next_tensordict.set((self.record_key, key), value)
        return next_tensordict

    def _action_spec(self, n: int):
        """The env's action spec (actor-space bounds) or, without a parent, [-1, 1]^2."""
        spec = getattr(self.parent, "full_action_spec", None) if self.parent else None
        if spec is not None and self.action_key in spec.keys(True):
            return spec[self.action_key].clone()
        return Bounded(-1.0, 1.0, shape=(n, 2))

    def _action_dim(self) -> int:
        return self._action_spec(1).shape[-1]

    def _reset(self, tensordict, tensordict_reset):
        n = tensordict_reset.batch_size[0]
        for key, value in _blank_record(n, self._action_dim()).items():
            tensordict_reset.set((self.record_key, key), value)
        return tensordict_reset

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        n = observation_spec.shape[0]
        act = self._action_spec(n)
        observation_spec[self.record_key] = Composite(
            action=act.clone(), machine_action=act.clone(), human_action=act.clone(),
            human_active=Categorical(2, shape=(n, 1), dtype=torch.bool),
            w_m=Unbounded(shape=(n, 1)), shape=(n,))
        return observation_spec


class HMCDMPolicy(TensorDictModuleBase):
    """The H-MCDM behaviour policy: ``machine`` writes a_m to ``"action"``, ``human``
    (:class:`HumanInput`, bound to the env) adds a_h, ``fusion`` (:class:`HMCDMFusion`) writes
    the fused action to ``"action"`` and keeps a_m under ``("machine", "action")``.

    A collector over this policy stores the executed action with no postproc. ``machine=None``
    (the Human strategy, ``fusion.mode="human_only"``): a_m is zero and ignored.
    """

    def __init__(self, machine: Callable[[TensorDictBase], TensorDictBase] | None,
                 human: HumanInput, fusion: HMCDMFusion) -> None:
        super().__init__()
        if machine is None and fusion.mode != "human_only":
            raise ValueError("HMCDMPolicy: machine=None is only for fusion mode 'human_only'")
        self.machine, self.human, self.fusion = machine, human, fusion
        self.in_keys = list(getattr(machine, "in_keys", ["observation"]))
        self.out_keys = [fusion.action_key, fusion.machine_action_key, human.human_action_key,
                         human.human_active_key, human.choice_key, fusion.w_m_key]
        # what it writes (unbatched), so that a collector need not dry-run it to find out
        act = fusion._action_spec(1)[0]
        self.spec = Composite({
            fusion.action_key: act.clone(), fusion.machine_action_key: act.clone(),
            human.human_action_key: act.clone(),
            human.human_active_key: Categorical(2, shape=(1,), dtype=torch.bool),
            human.choice_key: Unbounded(shape=(1,), dtype=torch.int64),
            fusion.w_m_key: Unbounded(shape=(1,))})

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self.machine is not None:
            tensordict = self.machine(tensordict)
        else:
            dim = self.fusion._action_dim()
            tensordict.set(self.fusion.action_key, torch.zeros(*tensordict.batch_size, dim))
        return self.fusion(self.human(tensordict))


def _blank_record(n: int, d: int = 2) -> dict[str, torch.Tensor]:
    return {"action": torch.zeros(n, d), "machine_action": torch.zeros(n, d),
            "human_action": torch.zeros(n, d),
            "human_active": torch.zeros(n, 1, dtype=torch.bool), "w_m": torch.ones(n, 1)}


def executed_action_postproc(record_key: str = "hmcdm", action_key: NestedKey = "action",
                             machine_action_key: NestedKey = ("machine", "action"),
                             human_action_key: NestedKey = ("human", "action"),
                             human_active_key: NestedKey = ("human", "active"),
                             w_m_key: NestedKey = "w_m") -> Callable:
    """A collector ``postproc`` that makes the executed (fused) action the stored
    ``action_key`` and keeps a_m, a_h, the flag and w_m beside it (keys as in
    :class:`HMCDMFusion`)."""

    def postproc(data: TensorDictBase) -> TensorDictBase:
        rec = data.get(("next", record_key))
        data.set(machine_action_key, rec.get("machine_action"))
        data.set(action_key, rec.get("action"))
        data.set(human_action_key, rec.get("human_action"))
        data.set(human_active_key, rec.get("human_active"))
        data.set(w_m_key, rec.get("w_m"))
        return data

    return postproc


#: The default-keys postproc: ``Collector(..., postproc=store_executed_action)``.
store_executed_action = executed_action_postproc()


def alert_detector(window: int = 30, min_displacement: float = 0.2) -> LocalOptimumDetector:
    """The stagnation alert: the local-optimum rule on a shorter window, as ``("human",
    "alert")``, for operators to see (the evaluation keeps ``("info", "stuck")``)."""
    return LocalOptimumDetector(window, min_displacement, out_key=("human", "alert"))
