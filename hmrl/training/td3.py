"""TD3 on TorchRL: the ``make_*`` factories and one explicit update step.

The critic is the paper's TFC/CFC critic wrapped in a ``ValueOperator``; the loss is
``torchrl.objectives.TD3Loss`` (twin critics, target policy smoothing, the smaller target Q),
with TD(0) targets that bootstrap through timeouts (only ``terminated`` stops them).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictSequential
from torchrl.data import LazyMemmapStorage, LazyTensorStorage, TensorDictReplayBuffer, TensorSpec
from torchrl.data.replay_buffers import RandomSampler
from torchrl.modules import AdditiveGaussianModule
from torchrl.objectives import SoftUpdate, TD3Loss, ValueEstimators
from torchrl.objectives.utils import distance_loss

from hmrl.models import make_actor, make_critic
from hmrl.models.networks import TFCCritic, tfc_q_value
from hmrl.training.config import AlgoConfig, ModelConfig
from hmrl.training.nstep import STEPS_KEY

__all__ = [
    "REPLAY_KEYS",
    "TD3",
    "TwinCriticTD3Loss",
    "dump_buffer",
    "human_imitation_loss",
    "load_buffer",
    "make_exploration_policy",
    "make_replay_buffer",
    "make_td3",
    "td3_update",
    "warm_start",
]

#: What one transition in the replay buffer holds ("action" is what the env executed).
REPLAY_KEYS = (
    "observation",
    "action",
    ("next", "observation"),
    ("next", "reward"),
    ("next", "done"),
    ("next", "terminated"),
    ("next", "truncated"),
)
#: Written by the H-MCDM behaviour policy (hmrl.human.transforms) and kept in the buffer:
#: the human's command a_h and whether the human was in control.
HUMAN_ACTION = ("human", "action")
HUMAN_ACTIVE = ("human", "active")


class TwinCriticTD3Loss(TD3Loss):
    """TorchRL's ``TD3Loss`` (same parameters, targets, ``SoftUpdate`` and state dict) with
    its two losses computed on tensors, for the paper's TFC/CFC critic.

    The same quantities as the parent: target policy smoothing, the smaller of the twin target
    Q's, TD(0) targets through ``gamma`` of the value estimator (``terminated`` stops the
    bootstrap; n-step transitions, :mod:`hmrl.training.nstep`, discount by ``gamma`` to the
    power of their ``steps_to_next_obs``), the distance loss summed over the critics; the
    actor maximises Q1. What differs is how: both critics in one batched matmul per layer on
    their stacked parameters (no ``vmap``), no per-call parameter swapping for the online
    actor (its parameters are the module's own), no TensorDict round trips, and the actor
    loss evaluates Q1 only (the parent evaluates both and uses the first).
    ``scripts/bench_learner.py`` measures it.
    ``reward_scale`` multiplies the env reward in the TD targets (1: TD3 as in the paper).
    ``preactivation_penalty`` > 0 adds that times the mean squared pre-tanh actor output to
    the actor loss (0: TD3 as in the paper). ``imitation_weight`` > 0 adds
    :func:`human_imitation_loss` on the batch's rows with the human in control (0: off).
    """

    def __init__(self, actor_network, qvalue_network, reward_scale: float = 1.0,
                 preactivation_penalty: float = 0.0, imitation_weight: float = 0.0,
                 **kwargs) -> None:
        if not isinstance(getattr(qvalue_network, "module", None), TFCCritic):
            raise TypeError("TwinCriticTD3Loss needs the TFC/CFC critic (hmrl.models."
                            "make_critic); use torchrl's TD3Loss for other critics")
        super().__init__(actor_network, qvalue_network, **kwargs)
        if self.reduction != "mean":
            raise ValueError(f"TwinCriticTD3Loss reduces by the mean, got {self.reduction!r}")
        # how the critic evaluates Eq. 3 (its mode and normalisation), for tfc_q_value
        self._critic_options = {"frozen": qvalue_network.module.mode == "reference_frozen",
                                "layer_norm": qvalue_network.module.layer_norm}
        self.reward_scale = float(reward_scale)
        self.preactivation_penalty = float(preactivation_penalty)
        self.imitation_weight = float(imitation_weight)

    def _flat(self, name: str) -> dict[str, torch.Tensor]:
        """``{"fc_state.weight": tensor, ...}`` of one parameter set, built once: the tensors
        are updated in place (optimisers, ``SoftUpdate``); :meth:`load_state_dict` rebuilds."""
        cache = self.__dict__.setdefault("_flat_params", {})
        if name not in cache:
            cache[name] = {".".join(k[1:]): v
                           for k, v in getattr(self, name).items(True, True)}
        return cache[name]

    def load_state_dict(self, *args, **kwargs):
        self.__dict__.pop("_flat_params", None)
        return super().load_state_dict(*args, **kwargs)

    def _state(self, tensordict: TensorDictBase, next_: bool = False) -> torch.Tensor:
        key = self.actor_network.in_keys[0]
        return tensordict.get(("next", key) if next_ else key)

    def value_loss(self, tensordict: TensorDictBase) -> tuple[torch.Tensor, dict]:
        keys = self.tensor_keys
        state, action = self._state(tensordict), tensordict.get(keys.action)
        noise = (torch.randn_like(action) * self.policy_noise).clamp(-self.noise_clip,
                                                                     self.noise_clip)
        with torch.no_grad():
            next_state = self._state(tensordict, next_=True)
            next_action = torch.func.functional_call(
                self.actor_network.module, self._flat("target_actor_network_params"),
                (next_state,))
            next_action = (next_action + noise).clamp(self.min_action, self.max_action)
            next_q = tfc_q_value(next_state, next_action,
                                 self._flat("target_qvalue_network_params"),
                                 **self._critic_options).squeeze(-1).min(0).values
            reward = self.reward_scale * tensordict.get(("next", keys.reward)).squeeze(-1)
            alive = ~tensordict.get(("next", keys.terminated)).squeeze(-1)
            discount = self.value_estimator.gamma
            steps = tensordict.get(STEPS_KEY, None)  # n-step transitions (algo.n_steps)
            if steps is not None:
                discount = discount ** steps.squeeze(-1).to(reward.dtype)
            target = reward + discount * alive * next_q
        current = tfc_q_value(state, action, self._flat("qvalue_network_params"),
                              **self._critic_options).squeeze(-1)
        loss = distance_loss(current, target.expand_as(current),
                             loss_function=self.loss_function).sum(0).mean()
        metadata = {"td_error": (current.detach() - target).pow(2), "next_state_value": next_q,
                    "pred_value": current.detach(), "target_value": target}
        return loss, metadata

    def actor_loss(self, tensordict: TensorDictBase) -> tuple[torch.Tensor, dict]:
        state = self._state(tensordict)
        # online parameters: the module's own; tanh(preactivation) is its forward
        pre = self.actor_network.module.preactivation(state)
        action = torch.tanh(pre)
        q1 = {k: v[0].detach() for k, v in
              self._flat("qvalue_network_params").items()}
        value = tfc_q_value(state, action, q1, **self._critic_options).squeeze(-1)
        loss = -value.mean()
        metadata = {"state_action_value_actor": value.detach()}
        if self.preactivation_penalty > 0:
            loss = loss + self.preactivation_penalty * pre.pow(2).mean()
        if self.imitation_weight > 0:
            for key in (HUMAN_ACTIVE, HUMAN_ACTION):
                if key not in tensordict.keys(True):
                    raise KeyError(f"algo.imitation_weight > 0 imitates the human, but the "
                                   f"batch has no {key!r}: train with an operator (e.g. "
                                   "experiment=hmcdm)")
            imitation, rows = human_imitation_loss(
                action, tensordict.get(HUMAN_ACTION), tensordict.get(HUMAN_ACTIVE),
                value.detach())
            loss = loss + self.imitation_weight * imitation
            metadata.update(loss_imitation=imitation.detach(), imitation_rows=rows)
        return loss, metadata


def human_imitation_loss(action: torch.Tensor, human_action: torch.Tensor,
                         human_active: torch.Tensor, q_value: torch.Tensor
                         ) -> tuple[torch.Tensor, int]:
    """Behaviour cloning of the human's command on the rows where the human was in control,
    scaled to the critic's values as in TD3+BC (Fujimoto & Gu, 2021).

    ``mean|Q| * mean((a - a_h)^2)`` over the human rows (actor space, both action dims), with
    ``mean|Q|`` over the whole batch and without gradient: TD3+BC's actor loss ``-alpha Q /
    mean|Q| + BC`` times ``mean|Q| / alpha``, so a weight of ``1 / alpha`` in the actor loss
    (``alpha = 2.5``: 0.4) balances the two terms however large Q has grown. ``action``
    ``[n, 2]`` is the actor's, ``human_action`` ``[n, 2]`` a_h, ``human_active`` ``[n]`` or
    ``[n, 1]`` bool, ``q_value`` ``[n]`` Q1(s, actor(s)). Returns ``(loss, human rows)``; the
    loss is 0 (with a graph) when no row has the human in control."""
    active = human_active.reshape(-1)
    if active.dtype != torch.bool or active.numel() != action.shape[0]:
        raise ValueError(f"human_imitation_loss: ('human', 'active') must be one bool per "
                         f"row, got {tuple(human_active.shape)} {human_active.dtype} for "
                         f"{action.shape[0]} rows")
    if human_action.shape != action.shape:
        raise ValueError(f"human_imitation_loss: a_h has shape {tuple(human_action.shape)}, "
                         f"the actor's action {tuple(action.shape)}")
    rows = int(active.sum())
    if rows == 0:
        return action.sum() * 0.0, 0
    error = (action[active] - human_action[active]).pow(2).mean()
    return q_value.abs().mean() * error, rows


@dataclass
class TD3:
    """The learner's parts, as TorchRL's TD3 example keeps them."""

    actor: torch.nn.Module
    critic: torch.nn.Module
    loss: TwinCriticTD3Loss
    target_updater: SoftUpdate
    actor_optimizer: torch.optim.Optimizer
    critic_optimizer: torch.optim.Optimizer
    updates: int = 0

    def state_dict(self) -> dict:
        return {
            "loss": self.loss.state_dict(),
            "actor_optimizer": self.actor_optimizer.state_dict(),
            "critic_optimizer": self.critic_optimizer.state_dict(),
            "updates": self.updates,
        }

    def load_state_dict(self, state: dict) -> None:
        self.loss.load_state_dict(state["loss"])
        self.actor_optimizer.load_state_dict(state["actor_optimizer"])
        self.critic_optimizer.load_state_dict(state["critic_optimizer"])
        self.updates = int(state["updates"])


def make_td3(action_spec: TensorSpec, model: ModelConfig, algo: AlgoConfig,
             state_dim: int = 24) -> TD3:
    """Actor, twin TFC/CFC critics (with targets), TD3Loss, SoftUpdate and two Adams;
    ``algo.objective="pvp"``: the critic loss of :mod:`hmrl.training.pvp`."""
    actor = make_actor(action_spec, state_dim, model.actor_widths)
    critic = make_critic(state_dim, action_spec.shape[-1], model.critic_widths,
                         model.critic_mode, model.critic_layer_norm)
    if algo.objective == "pvp":
        from hmrl.training.pvp import ProxyValueTD3Loss

        loss_class, extra = ProxyValueTD3Loss, {"proxy_value": algo.proxy_value}
    else:
        loss_class, extra = TwinCriticTD3Loss, {}
    loss = loss_class(
        actor, critic, action_spec=action_spec, num_qvalue_nets=2,
        reward_scale=algo.reward_scale, preactivation_penalty=algo.preactivation_penalty,
        imitation_weight=algo.imitation_weight, **extra,
        policy_noise=algo.policy_noise, noise_clip=algo.noise_clip,
        loss_function=algo.loss_function, delay_actor=True, delay_qvalue=True,
    )
    loss.make_value_estimator(ValueEstimators.TD0, gamma=algo.gamma)
    updater = SoftUpdate(loss, tau=algo.tau)
    fused = {"fused": True} if algo.fused_adam else {}
    actor_params = list(loss.actor_network_params.flatten_keys().values())
    critic_params = list(loss.qvalue_network_params.flatten_keys().values())
    return TD3(
        actor=actor, critic=critic, loss=loss, target_updater=updater,
        actor_optimizer=torch.optim.Adam(actor_params, lr=algo.lr_actor, **fused),
        critic_optimizer=torch.optim.Adam(critic_params, lr=algo.lr_critic, **fused),
    )


def td3_update(td3: TD3, batch: TensorDictBase, policy_delay: int = 2,
               update_actor: bool = True) -> dict[str, float]:
    """One critic step; every ``policy_delay``-th call also an actor step (unless
    ``update_actor`` is False: a frozen actor) and a target update.

    Returns the critic loss and the mean / max Q of the batch (the paper's Fig. 8 quantities),
    plus the actor loss when the actor was updated.
    """
    q_loss, meta = td3.loss.value_loss(batch)
    td3.critic_optimizer.zero_grad(set_to_none=True)
    q_loss.backward()
    td3.critic_optimizer.step()
    td3.updates += 1
    pred = meta["pred_value"].detach()
    metrics = {"loss_qvalue": float(q_loss.detach()), "q_mean": float(pred.mean()),
               "q_max": float(pred.max())}
    if "loss_proxy" in meta:  # the PVP objective: its two parts
        metrics["loss_proxy"] = float(meta["loss_proxy"])
    if td3.updates % policy_delay == 0:
        if update_actor:
            actor_loss, meta_actor = td3.loss.actor_loss(batch)
            td3.actor_optimizer.zero_grad(set_to_none=True)
            actor_loss.backward()
            td3.actor_optimizer.step()
            metrics["loss_actor"] = float(actor_loss.detach())
            if "loss_imitation" in meta_actor:
                metrics["loss_imitation"] = float(meta_actor["loss_imitation"])
        td3.target_updater.step()
    return metrics


def make_exploration_policy(actor: torch.nn.Module, action_spec: TensorSpec,
                            algo: AlgoConfig) -> tuple[TensorDictSequential,
                                                       AdditiveGaussianModule]:
    """Actor + TorchRL's additive Gaussian noise, std annealed linearly, clipped to the spec."""
    noise = AdditiveGaussianModule(
        spec=action_spec, sigma_init=algo.sigma_init, sigma_end=algo.sigma_end,
        annealing_num_steps=algo.sigma_anneal_frames, safe=True,
    )
    modules = [actor, noise]
    if algo.forced_turn_near_obstacles:
        from hmrl.training.exploration import ForcedTurnNearObstacles

        modules.append(ForcedTurnNearObstacles(algo.forced_turn_distance,
                                               algo.forced_turn_probability))
    return TensorDictSequential(*modules), noise


def make_replay_buffer(algo: AlgoConfig, scratch_dir: str | None = None,
                       sized: bool = True) -> TensorDictReplayBuffer:
    """Uniform replay; memmap storage (on disk) or in-RAM tensors. Extend it with
    ``data.select(*REPLAY_KEYS)`` so that only what TD3 trains on is kept. ``sized``:
    ``sample()`` draws ``algo.batch_size`` rows (False: each ``sample(n)`` gives its size).
    ``algo.mirror_probability`` > 0: samples pass :class:`~hmrl.training.mirror.
    MirrorAugmentation`."""
    if algo.buffer_storage == "memmap":
        # existsok: a resumed run reuses its scratch files (they are refilled, or loaded)
        storage = LazyMemmapStorage(algo.buffer_size, scratch_dir=scratch_dir, existsok=True)
    else:
        storage = LazyTensorStorage(algo.buffer_size)
    transform = None
    if algo.mirror_probability > 0:
        from hmrl.training.mirror import MirrorAugmentation

        transform = MirrorAugmentation(algo.mirror_probability)
    return TensorDictReplayBuffer(storage=storage, sampler=RandomSampler(), transform=transform,
                                  batch_size=algo.batch_size if sized else None)


def dump_buffer(buffer: TensorDictReplayBuffer, path: str | Path) -> None:
    """Write the buffer's filled rows (not its whole capacity, as ``buffer.dumps`` does: 1M
    preallocated rows are ~200 MB however few were written) and its writer's cursor to the new
    folder ``path``; :func:`load_buffer` reads it back."""
    path = Path(path)
    path.mkdir(parents=True)
    rows = len(buffer)
    if rows:
        buffer.storage[:rows].exclude("index").memmap(path / "rows")
    writer = {k: int(v) for k, v in buffer._writer.state_dict().items()}
    (path / "buffer.json").write_text(json.dumps({"rows": rows, "writer": writer}) + "\n")


def load_buffer(buffer: TensorDictReplayBuffer, path: str | Path) -> None:
    """Replace the buffer's content with a :func:`dump_buffer` folder (same row order, so
    the next write overwrites the same transition as it would have without the pause)."""
    path = Path(path)
    meta = json.loads((path / "buffer.json").read_text())
    rows = int(meta["rows"])
    capacity = buffer.storage.max_size
    if rows > capacity:
        raise ValueError(f"{path}: {rows} rows do not fit a buffer of {capacity}")
    buffer.empty()
    if rows:
        data = TensorDict.load_memmap(path / "rows")
        if data.batch_size[0] != rows:
            raise ValueError(f"{path}: {data.batch_size[0]} rows stored, {rows} recorded")
        buffer.extend(data.clone())
    buffer._writer.load_state_dict(meta["writer"])


def warm_start(td3: TD3, state: dict, model: ModelConfig, source: str) -> str:
    """Load a trained policy into a fresh learner (``train.init_from``): from a training
    checkpoint's ``learner`` the whole TD3 state (actor, critics, targets, optimisers, update
    count); from an ``actor.pt`` the actor, copied into its target too. The networks must have
    the widths of ``model``. Returns what was loaded."""
    saved = state.get("config", {}).get("model", {})
    for key in ("actor_widths", "critic_widths"):
        if key in saved and tuple(saved[key]) != tuple(getattr(model, key)):
            raise ValueError(f"train.init_from={source}: its model.{key} is {saved[key]}, "
                             f"this run's is {list(getattr(model, key))}; set model to match")
    if "learner" in state:
        td3.load_state_dict(state["learner"]["td3"])
        return "actor, critics, targets and optimisers"
    if "actor" not in state:
        raise ValueError(f"train.init_from={source}: neither a training checkpoint nor an "
                         "actor.pt")
    td3.actor.load_state_dict(state["actor"])
    loss = td3.loss
    with torch.no_grad():
        for target, online in zip(loss.target_actor_network_params.values(True, True),
                                  loss.actor_network_params.values(True, True), strict=True):
            target.copy_(online)
    return "actor (critics fresh)"
