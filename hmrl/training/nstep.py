"""n-step TD targets for the replay buffer (``algo.n_steps``).

A transition stored with ``n_steps`` = n carries, instead of (r_t, s_{t+1}, terminated_t),

* ``("next", "reward")``: R = sum_{j<k} gamma^j r_{t+j}, the discounted env reward of the
  ``k <= n`` steps until the window ends (after n steps, or at the episode's end);
* ``("next", "observation")``: s_{t+k}, the state the window ends in;
* ``("next", "terminated")``: the episode terminated (goal or collision) inside the window —
  then the TD target does not bootstrap; a timeout (``truncated``) ends the window too, but
  bootstraps from s_{t+k} as the 1-step target does;
* ``"steps_to_next_obs"``: k (TorchRL's key name), so the target is
  R + gamma^k (1 - terminated) min Q'(s_{t+k}, a').

Why: the goal and collision rewards (+-100) reach a state n steps before them in one update,
not n updates; with a human in the loop the window follows the executed (fused) actions, so
the operator's good driving propagates faster (DQfD's reason for n-step returns with
demonstrations, Hester et al. 2018). The price is the off-policy bias of uncorrected n-step
returns (the window follows the behaviour policy, not the current one); n = 1 is TD3.

TorchRL's ``MultiStep`` / ``MultiStepTransform`` compute the same sums but leave the done
keys of step t in place: a transition whose window reaches a collision stores the
terminal state as its next state with ``terminated = False`` and bootstraps through it
(checked with torchrl 0.14). :func:`n_step_returns` carries the termination.

Pure function: :func:`n_step_returns` on ``[N, T]`` trajectories; :class:`NStepWindow` holds
the last ``n - 1`` steps of each robot between collector batches (its state is in the
learner's checkpoint), so every transition gets its full window.
"""

from __future__ import annotations

from collections.abc import Callable

import torch
from tensordict import TensorDict, TensorDictBase

__all__ = ["STEPS_KEY", "NStepWindow", "n_step_returns"]

#: the number of env steps k between a stored state and its ("next", "observation")
STEPS_KEY = "steps_to_next_obs"
_NEXT_KEYS = (("next", "reward"), ("next", "terminated"), ("next", "truncated"),
              ("next", "done"), ("next", "observation"))


def n_step_returns(reward: torch.Tensor, terminated: torch.Tensor, done: torch.Tensor,
                   next_observation: torch.Tensor, gamma: float, n_steps: int
                   ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor,
                              torch.Tensor]:
    """The n-step windows of the first ``T - n + 1`` steps of trajectories ``[N, T]``.

    ``reward`` ``[N, T]`` (r_t, the reward of the step from s_t), ``terminated`` and ``done``
    ``[N, T]`` bool (of that step; done = terminated or truncated), ``next_observation``
    ``[N, T, D]`` (s_{t+1}); a done ends the window (the next step belongs to a new episode).
    Returns, for t = 0 .. T - n: the discounted sum R ``[N, M]``, the window's length k
    ``[N, M]`` (int64, 1..n), whether it ended in a termination ``[N, M]``, whether it ended
    in any done ``[N, M]``, and s_{t+k} ``[N, M, D]`` (M = T - n + 1).
    """
    if n_steps < 1:
        raise ValueError(f"n_steps must be >= 1, got {n_steps}")
    n, t = reward.shape
    m = t - n_steps + 1
    if m < 1:
        raise ValueError(f"n-step windows of {n_steps} steps need at least that many steps, "
                         f"got trajectories of {t}")
    total = torch.zeros(n, m, dtype=reward.dtype)
    steps = torch.zeros(n, m, dtype=torch.int64)
    ended_terminal = torch.zeros(n, m, dtype=torch.bool)
    ended = torch.zeros(n, m, dtype=torch.bool)
    last = next_observation[:, :m].clone()
    open_ = torch.ones(n, m, dtype=torch.bool)  # still inside the episode of step t
    discount = 1.0
    for j in range(n_steps):
        window = slice(j, j + m)
        total += torch.where(open_, discount * reward[:, window], 0.0)
        steps += open_.long()
        last = torch.where(open_[..., None], next_observation[:, window], last)
        ended_terminal = torch.where(open_, terminated[:, window], ended_terminal)
        ended = torch.where(open_, done[:, window], ended)
        open_ = open_ & ~done[:, window]
        discount *= gamma
    return total, steps, ended_terminal, ended, last


class NStepWindow:
    """Turns collector batches ``[N, T]`` (time last, one row per robot) into n-step
    transitions (:func:`n_step_returns`), flat ``[rows]``.

    The last ``n - 1`` steps of each robot are held back until the next batch shows their
    future (a batch of T steps gives ``N * T`` transitions once the first has been seen; the
    first gives ``N * (T - n + 1)``). The collector's trajectories continue across batches,
    so a held step's window is the same as if the batch had been longer. ``keys``: what to
    keep of each step besides the ``("next", ...)`` entries rewritten here.

    ``reward_fn`` (optional) replaces the env reward before the sums: given the trajectories
    ``[N, T]`` it returns the rewards of their first ``T - 1`` steps (it may read step t + 1,
    e.g. :func:`~hmrl.training.takeover.charge_takeovers`); one step more is then held back,
    and ``n_steps`` = 1 is allowed (plain transitions with the rewritten reward).
    """

    def __init__(self, n_steps: int, gamma: float, keys: tuple,
                 reward_fn: Callable[[TensorDictBase], torch.Tensor] | None = None) -> None:
        if n_steps < (1 if reward_fn is not None else 2):
            raise ValueError(f"NStepWindow is for n_steps >= 2 (1 is plain TD), got {n_steps}")
        self.n_steps, self.gamma = n_steps, gamma
        self.keys = tuple(dict.fromkeys((*keys, *_NEXT_KEYS)))
        self.reward_fn = reward_fn
        # a reward that looks one step ahead holds one step more (its successor is unknown)
        self._hold = n_steps - 1 + (reward_fn is not None)
        self._held: TensorDictBase | None = None

    def __call__(self, data: TensorDictBase) -> TensorDictBase:
        if data.ndim != 2:
            raise ValueError(f"NStepWindow expects collector batches [robots, time], got "
                             f"batch size {tuple(data.batch_size)}")
        data = data.select(*self.keys, strict=False)
        if self._held is not None:
            if self._held.batch_size[0] != data.batch_size[0]:
                raise ValueError(f"NStepWindow: {data.batch_size[0]} robots in this batch, "
                                 f"{self._held.batch_size[0]} in the held steps")
            data = torch.cat((self._held, data), 1)
        self._held = data[:, -self._hold:].clone()
        if data.batch_size[1] < self._hold + 1:
            return data[:, :0].reshape(-1)
        reward = data.get(("next", "reward")).squeeze(-1)
        if self.reward_fn is not None:
            reward = self.reward_fn(data)
            data = data[:, :-1]
        total, steps, terminal, ended, last = n_step_returns(
            reward, *(data.get(("next", k)).squeeze(-1) for k in ("terminated", "done")),
            data.get(("next", "observation")), self.gamma, self.n_steps)
        m = total.shape[1]
        out = data[:, :m].clone()
        out.set(("next", "reward"), total[..., None].to(out.get(("next", "reward")).dtype))
        out.set(("next", "terminated"), terminal[..., None])
        out.set(("next", "done"), ended[..., None])
        out.set(("next", "truncated"), (ended & ~terminal)[..., None])
        out.set(("next", "observation"), last)
        out.set(STEPS_KEY, steps[..., None])
        return out.reshape(-1)

    def state_dict(self) -> dict:
        """The held steps as plain tensors (checkpoints load with ``weights_only=True``)."""
        if self._held is None:
            return {"held": None}
        return {"held": {k: v.clone() for k, v in self._held.flatten_keys(".").items()},
                "batch_size": list(self._held.batch_size)}

    def load_state_dict(self, state: dict) -> None:
        held = state.get("held")
        self._held = None if held is None else TensorDict(
            dict(held), batch_size=state["batch_size"]).unflatten_keys(".")
