"""A PVP-style baseline (Proxy Value Propagation, Peng et al., NeurIPS 2023), written from the
paper's description on hmrl's TD3: the human's takeovers label the critic, not the env reward.

While the human is in control, the transition ``(s, a_m, a_h)`` goes into a separate human
buffer; the critic learns

* a *proxy value*: ``Q(s, a_h) -> +c`` and ``Q(s, a_m) -> -c`` on human transitions (the
  action the human chose is good, the machine action it overrode is bad), ``c =
  algo.proxy_value``;
* TD(0) on every transition with the reward scaled by ``algo.reward_scale`` (PVP: 0, learning
  without the env reward), which propagates the proxy values to the states the human never
  visited;

and the actor maximises Q1 as in TD3. Each batch draws ``algo.human_batch_share`` of its rows
from the human buffer (PVP samples both buffers equally). Where hmrl differs from the paper:
its "novice" buffer keeps every transition (the human ones too, as for hmrl's other systems),
and the actor is TD3's deterministic one (PVP's continuous-action version also builds on TD3).
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase

from hmrl.models.networks import tfc_q_value
from hmrl.training.td3 import HUMAN_ACTION, HUMAN_ACTIVE, TwinCriticTD3Loss

__all__ = ["ProxyValueTD3Loss", "proxy_labels", "proxy_value_loss"]

MACHINE_ACTION = ("machine", "action")


def proxy_labels(batch: TensorDictBase, proxy_value: float = 1.0, state_key: str = "observation"
                 ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """The proxy-value pairs of a batch: for every row with the human in control (``("human",
    "active")``) the state with a_h labelled ``+proxy_value`` and the state with a_m labelled
    ``-proxy_value``. Returns ``(states [2k, d], actions [2k, 2], labels [2k])``, the k human
    rows first with a_h, then with a_m; empty when no row has the human in control."""
    for key in (HUMAN_ACTIVE, HUMAN_ACTION, MACHINE_ACTION):
        if key not in batch.keys(True):
            raise KeyError(f"proxy_labels: the batch has no {key!r} (PVP learns from the "
                           "human's takeovers: train with an operator, e.g. experiment=pvp)")
    active = batch.get(HUMAN_ACTIVE).reshape(-1)
    state = batch.get(state_key).reshape(active.numel(), -1)[active]
    human = batch.get(HUMAN_ACTION).reshape(active.numel(), -1)[active]
    machine = batch.get(MACHINE_ACTION).reshape(active.numel(), -1)[active]
    k = int(active.sum())
    labels = torch.cat([torch.full((k,), float(proxy_value)),
                        torch.full((k,), -float(proxy_value))])
    return torch.cat([state, state]), torch.cat([human, machine]), labels


def proxy_value_loss(q: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
    """PVP's proxy-value objective ``E[(Q - label)^2]`` with ``q`` ``[critics, n]`` (or
    ``[n]``): summed over the critics, mean over the pairs; 0 with no pairs."""
    if labels.numel() == 0:
        return q.sum() * 0.0
    return (q - labels).pow(2).mean(-1).sum()


class ProxyValueTD3Loss(TwinCriticTD3Loss):
    """:class:`~hmrl.training.td3.TwinCriticTD3Loss` whose critic loss adds
    :func:`proxy_value_loss` on the batch's human rows (its TD targets scale the env reward
    by ``reward_scale``; PVP: 0, reward-free). Same parameters and state dict."""

    def __init__(self, actor_network, qvalue_network, proxy_value: float = 1.0,
                 reward_scale: float = 0.0, **kwargs) -> None:
        super().__init__(actor_network, qvalue_network, reward_scale=reward_scale, **kwargs)
        self.proxy_value = float(proxy_value)

    def value_loss(self, tensordict: TensorDictBase) -> tuple[torch.Tensor, dict]:
        td_loss, metadata = super().value_loss(tensordict)
        states, actions, labels = proxy_labels(tensordict, self.proxy_value,
                                               self.actor_network.in_keys[0])
        q = tfc_q_value(states, actions, self._flat("qvalue_network_params"),
                        **self._critic_options).squeeze(-1)
        pv_loss = proxy_value_loss(q, labels)
        metadata.update(loss_td=td_loss.detach(), loss_proxy=pv_loss.detach(),
                        human_rows=labels.numel() // 2)
        return td_loss + pv_loss, metadata
