"""TD3 on TorchRL: the ``make_*`` factories and one explicit update step.

The critic is the paper's TFC/CFC critic wrapped in a ``ValueOperator``; the loss is
``torchrl.objectives.TD3Loss`` (twin critics, target policy smoothing, the smaller target Q),
with TD(0) targets that bootstrap through timeouts (only ``terminated`` stops them).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictSequential
from torchrl.data import LazyMemmapStorage, LazyTensorStorage, TensorDictReplayBuffer, TensorSpec
from torchrl.data.replay_buffers import RandomSampler
from torchrl.modules import AdditiveGaussianModule
from torchrl.objectives import SoftUpdate, TD3Loss, ValueEstimators

from hmrl.models import make_actor, make_critic
from hmrl.training.config import AlgoConfig, ModelConfig

__all__ = [
    "REPLAY_KEYS",
    "TD3",
    "make_exploration_policy",
    "make_replay_buffer",
    "make_td3",
    "td3_update",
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


@dataclass
class TD3:
    """The learner's parts, as TorchRL's TD3 example keeps them."""

    actor: torch.nn.Module
    critic: torch.nn.Module
    loss: TD3Loss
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
    """Actor, twin TFC/CFC critics (with targets), TD3Loss, SoftUpdate and two Adams."""
    actor = make_actor(action_spec, state_dim, model.actor_widths)
    critic = make_critic(state_dim, action_spec.shape[-1], model.critic_widths,
                         model.critic_mode)
    loss = TD3Loss(
        actor, critic, action_spec=action_spec, num_qvalue_nets=2,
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


def td3_update(td3: TD3, batch: TensorDictBase, policy_delay: int = 2) -> dict[str, float]:
    """One critic step; every ``policy_delay``-th call also an actor step and a target update.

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
    if td3.updates % policy_delay == 0:
        actor_loss, _ = td3.loss.actor_loss(batch)
        td3.actor_optimizer.zero_grad(set_to_none=True)
        actor_loss.backward()
        td3.actor_optimizer.step()
        td3.target_updater.step()
        metrics["loss_actor"] = float(actor_loss.detach())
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


def make_replay_buffer(algo: AlgoConfig, scratch_dir: str | None = None
                       ) -> TensorDictReplayBuffer:
    """Uniform replay; memmap storage (on disk) or in-RAM tensors. Extend it with
    ``data.select(*REPLAY_KEYS)`` so that only what TD3 trains on is kept."""
    if algo.buffer_storage == "memmap":
        # existsok: a resumed run reuses its scratch files (they are refilled, or loaded)
        storage = LazyMemmapStorage(algo.buffer_size, scratch_dir=scratch_dir, existsok=True)
    else:
        storage = LazyTensorStorage(algo.buffer_size)
    return TensorDictReplayBuffer(storage=storage, sampler=RandomSampler(),
                                  batch_size=algo.batch_size)
