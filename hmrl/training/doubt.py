"""The policy's own doubt about the action it proposes, from its twin critics, for operators
that intervene when the machine is unsure (HG-DAgger / Thrifty-DAgger style).

:func:`critic_doubt` is the pure function; :class:`CriticDoubt` is the behaviour-policy module
that writes it next to a_m. Q is in the env reward's units (a goal is worth +100).
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.data import Composite, Unbounded

from hmrl.models.networks import tfc_q_value

__all__ = ["DOUBT_KEY", "DOUBT_SIGNALS", "CriticDoubt", "critic_doubt"]

DOUBT_KEY = ("policy", "doubt")
DOUBT_SIGNALS = ("disagreement", "low_q")


def critic_doubt(q: torch.Tensor, signal: str = "disagreement") -> torch.Tensor:
    """Doubt from the twin critics' values ``q`` ``[2, ...]`` of one action:
    ``disagreement`` = |Q1 - Q2| (an ensemble's spread: the critics have not learned this
    state-action yet), ``low_q`` = -min(Q1, Q2) (the critics expect a bad outcome). Larger is
    more doubtful; shape ``q.shape[1:]``."""
    if q.shape[0] != 2:
        raise ValueError(f"critic_doubt wants the twin critics' values [2, ...], "
                         f"got {tuple(q.shape)}")
    if signal == "disagreement":
        return (q[0] - q[1]).abs()
    if signal == "low_q":
        return -q.min(0).values
    raise ValueError(f"doubt signal must be one of {DOUBT_SIGNALS}, got {signal!r}")


class CriticDoubt(TensorDictModuleBase):
    """After the machine's policy in the behaviour policy: writes ``("policy", "doubt")``
    ``[N, 1]`` (:func:`critic_doubt` of the learner's current twin critics at the state and
    the proposed ``"action"``), which a :class:`~hmrl.human.SimulatedOperator` with
    ``doubt_quantile`` > 0 reads. ``loss``: the learner's
    :class:`~hmrl.training.td3.TwinCriticTD3Loss` (its parameters as they are trained)."""

    def __init__(self, loss, signal: str = "disagreement", state_key: str = "observation",
                 action_key: str = "action") -> None:
        super().__init__()
        critic_doubt(torch.zeros(2, 1), signal)  # validates the signal
        self.signal, self.state_key, self.action_key = signal, state_key, action_key
        self.__dict__["_loss"] = loss  # not a submodule: its parameters belong to the learner
        self.in_keys, self.out_keys = [state_key, action_key], [DOUBT_KEY]
        self.spec = Composite({DOUBT_KEY: Unbounded(shape=(1,))})

    @torch.no_grad()
    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        loss = self._loss
        q = tfc_q_value(tensordict.get(self.state_key), tensordict.get(self.action_key),
                        loss._flat("qvalue_network_params"), **loss._critic_options)
        tensordict.set(DOUBT_KEY, critic_doubt(q.squeeze(-1), self.signal).unsqueeze(-1))
        return tensordict
