"""The learner shared by :func:`~hmrl.training.train` and the live trainer: TD3 on a replay
buffer, with the update-to-data bookkeeping and the schedules that advance with env frames."""

from __future__ import annotations

from functools import partial

import torch
from tensordict import TensorDictBase
from torch.optim.swa_utils import AveragedModel, get_ema_multi_avg_fn

from hmrl.human.transforms import HMCDM_KEYS
from hmrl.training.config import AlgoConfig, ModelConfig
from hmrl.training.takeover import charge_takeovers
from hmrl.training.td3 import (
    HUMAN_ACTIVE,
    REPLAY_KEYS,
    TD3,
    make_exploration_policy,
    make_replay_buffer,
    make_td3,
    td3_update,
)

__all__ = ["STORED_KEYS", "Learner"]

#: What the buffer keeps: the TD3 transition and, when a human took part, a_m, a_h, the
#: human's flag and w_m ("action" is always what the env executed).
STORED_KEYS = (*REPLAY_KEYS, *HMCDM_KEYS)


def _charged_reward(data: TensorDictBase, cost: float) -> torch.Tensor:
    """The env reward of trajectories ``[N, T]`` less ``cost`` after each takeover
    (:func:`~hmrl.training.takeover.charge_takeovers`), ``[N, T - 1]``."""
    if HUMAN_ACTIVE not in data.keys(True):
        raise KeyError("algo.takeover_cost charges the operator's takeovers, but the collected "
                       "data has no ('human', 'active'): train with an operator (e.g. "
                       "experiment=hmcdm) or set algo.takeover_cost=0")
    return charge_takeovers(data.get(("next", "reward")).squeeze(-1),
                            data.get(HUMAN_ACTIVE).squeeze(-1),
                            data.get(("next", "done")).squeeze(-1), cost)


class Learner:
    """TD3 (:func:`~hmrl.training.td3.make_td3`), its exploration noise, a replay buffer and the
    w_m schedule (``weight``, or None).

    :meth:`observe` stores a batch and advances the schedules; :meth:`owed` says how many
    updates ``utd_ratio`` allows now; :meth:`update` runs one. ``state_dict()`` has everything
    but the buffers' content. With ``algo.objective="pvp"`` the transitions with the human in
    control also go into ``human_buffer``, which supplies ``algo.human_batch_share`` of each
    batch once it holds any (:mod:`hmrl.training.pvp`). With ``algo.actor_average_frames``
    > 0, :attr:`deployed_actor` is a moving average of the actor (torch's ``AveragedModel``),
    updated after each actor update; :attr:`actor` is always the one trained.
    """

    def __init__(self, action_spec, state_dim: int, model: ModelConfig, algo: AlgoConfig,
                 scratch_dir: str | None = None, weight=None,
                 actor_freeze_frames: int = 0) -> None:
        self.algo = algo
        self.actor_freeze_frames = actor_freeze_frames
        self.td3: TD3 = make_td3(action_spec, model, algo, state_dim=state_dim)
        self.exploration, self.noise = make_exploration_policy(self.td3.actor, action_spec,
                                                               algo)
        self.human_buffer = None
        if algo.objective == "pvp":  # two buffers sampled in parts: sizes given per call
            self.buffer = make_replay_buffer(algo, scratch_dir=scratch_dir, sized=False)
            self.human_buffer = make_replay_buffer(
                algo, scratch_dir=None if scratch_dir is None else f"{scratch_dir}_human",
                sized=False)
        else:
            self.buffer = make_replay_buffer(algo, scratch_dir=scratch_dir)
        self.weight = weight
        self.n_step = None
        if algo.n_steps > 1 or algo.takeover_cost > 0:
            # n-step targets and/or the takeover cost: each batch's windows, held steps
            # carried over to the next batch
            from hmrl.training.nstep import NStepWindow

            reward_fn = None
            if algo.takeover_cost > 0:
                reward_fn = partial(_charged_reward, cost=algo.takeover_cost)
            self.n_step = NStepWindow(algo.n_steps, algo.gamma, STORED_KEYS, reward_fn)
        self.actor_average = None
        if algo.actor_average_frames > 0:
            self.actor_average = AveragedModel(
                self.td3.actor, multi_avg_fn=get_ema_multi_avg_fn(algo.actor_average_decay()),
                use_buffers=True)
        self.frames = 0
        self._debt = 0.0

    @property
    def actor(self) -> torch.nn.Module:
        """The actor that TD3 trains (and that explores)."""
        return self.td3.actor

    @property
    def deployed_actor(self) -> torch.nn.Module:
        """What evaluations run and ``actor.pt`` holds: the moving average of the actor once
        it has seen an actor update (``algo.actor_average_frames`` > 0), else the actor."""
        if self.actor_average is None or int(self.actor_average.n_averaged) == 0:
            return self.td3.actor
        return self.actor_average.module

    def observe(self, data: TensorDictBase) -> int:
        """Store the batch (its executed actions; with ``algo.n_steps`` > 1 its n-step
        transitions, from a ``[robots, time]`` batch; with ``algo.takeover_cost`` the reward
        charged, one step later) and advance noise and w_m; returns frames."""
        frames = data.numel()
        if self.n_step is not None:
            rows = self.n_step(data)
        else:
            rows = data.reshape(-1).select(*STORED_KEYS, strict=False)
        if rows.numel():
            self.buffer.extend(rows)
        if self.human_buffer is not None:
            if HUMAN_ACTIVE not in rows.keys(True):
                raise KeyError("algo.objective=pvp learns from the human's takeovers, but the "
                               "collected data has no ('human', 'active'): train with an "
                               "operator (e.g. experiment=pvp)")
            taken_over = rows[rows.get(HUMAN_ACTIVE)[:, 0]]
            if taken_over.numel():
                self.human_buffer.extend(taken_over)
        self.frames += frames
        self.noise.step(frames)
        if self.weight is not None:
            self.weight.step(frames)
        if self.ready():
            self._debt += frames * self.algo.utd_ratio
        return frames

    def ready(self) -> bool:
        """Learning starts after the warm-up and once the buffer holds a batch (after a resume
        without a saved buffer: once it is refilled up to the warm-up size)."""
        algo = self.algo
        warm = max(algo.batch_size, min(algo.init_random_frames, self.frames))
        return self.frames >= algo.init_random_frames and len(self.buffer) >= warm

    def owed(self) -> int:
        """Updates due now (``utd_ratio`` per frame observed since learning started)."""
        return int(self._debt)

    def claim(self) -> None:
        """Count one owed update as done (what :meth:`update` does first; a learner thread
        calls it under the lock that guards :meth:`observe`, then ``update(claimed=True)``)."""
        self._debt = max(0.0, self._debt - 1)

    def update(self, claimed: bool = False) -> dict[str, float]:
        """One TD3 update on a uniform batch (the actor every ``policy_delay``-th, once
        ``actor_freeze_frames`` have passed)."""
        if not claimed:
            self.claim()
        self.td3.loss.imitation_weight = self.algo.imitation_weight_at(self.frames)
        metrics = td3_update(self.td3, self.sample(), self.algo.policy_delay,
                             update_actor=self.frames >= self.actor_freeze_frames)
        if self.actor_average is not None and "loss_actor" in metrics:
            self.actor_average.update_parameters(self.td3.actor)
        return metrics

    def sample(self) -> TensorDictBase:
        """A uniform batch of ``algo.batch_size`` transitions; with a non-empty human buffer,
        ``human_batch_share`` of them drawn from it."""
        size = self.algo.batch_size
        if self.human_buffer is None:
            return self.buffer.sample()
        if not len(self.human_buffer):
            return self.buffer.sample(size)
        human = min(size - 1, max(1, round(size * self.algo.human_batch_share)))
        return torch.cat([self.buffer.sample(size - human), self.human_buffer.sample(human)])

    def state_dict(self) -> dict:
        state = {"td3": self.td3.state_dict(), "noise": self.noise.state_dict(),
                 "frames": self.frames, "debt": self._debt,
                 "weight": None if self.weight is None else self.weight.state_dict()}
        if self.n_step is not None:
            state["n_step"] = self.n_step.state_dict()
        if self.actor_average is not None:
            state["actor_average"] = self.actor_average.state_dict()
        return state

    def load_state_dict(self, state: dict) -> None:
        self.td3.load_state_dict(state["td3"])
        self.noise.load_state_dict(state["noise"])
        self.frames, self._debt = int(state["frames"]), float(state["debt"])
        if self.weight is not None and state.get("weight") is not None:
            self.weight.load_state_dict(state["weight"])
        if self.n_step is not None and state.get("n_step") is not None:
            self.n_step.load_state_dict(state["n_step"])
        if self.actor_average is not None:
            if state.get("actor_average") is None:
                raise KeyError("algo.actor_average_frames > 0 but the checkpoint holds no "
                               "averaged actor: it was written by a run without it")
            self.actor_average.load_state_dict(state["actor_average"])
