"""The actor and the TFC/CFC critic of the paper (Fig. 3, Eq. 3), as plain ``nn.Module``s.

Both act on the 24-dim state and the actor-space action in [-1, 1]^2 (the env maps it to
physical velocities with Eq. 2).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import torch
import torch.nn.functional as F
from torch import nn
from torchrl.data import TensorSpec
from torchrl.modules import Actor as TorchRLActor
from torchrl.modules import ValueOperator

__all__ = ["CRITIC_MODES", "Actor", "TFCCritic", "make_actor", "make_critic", "tfc_q_value"]

#: ``trainable``: W_Ts, W_Ta, b_Ta learn. ``reference_frozen``: they never receive gradients, as
#: in the widely used public implementation that reads them through ``.data``.
CRITIC_MODES = ("trainable", "reference_frozen")


class Actor(nn.Module):
    """state -> FC -> ReLU -> FC -> ReLU -> FC -> tanh -> action in [-1, 1]^2."""

    def __init__(self, state_dim: int = 24, action_dim: int = 2,
                 widths: Sequence[int] = (800, 600)) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        last = state_dim
        for w in widths:
            layers += [nn.Linear(last, w), nn.ReLU()]
            last = w
        layers += [nn.Linear(last, action_dim), nn.Tanh()]
        self.net = nn.Sequential(*layers)

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        return self.net(state)

    def preactivation(self, state: torch.Tensor) -> torch.Tensor:
        """The output before the final tanh (``forward`` is its tanh)."""
        return self.net[:-1](state)


class TFCCritic(nn.Module):
    """Q(s, a) with transformation (TFC) and combination (CFC) layers, Eq. (3).

    ``L_s = ReLU(FC(s))``; ``L_c = L_s W_Ts + a W_Ta + b_Ta``; ``Q = FC(ReLU(L_c))``. T_s has
    no bias of its own (Eq. 3 has only ``b_Ta``). In ``reference_frozen`` mode ``W_Ts``,
    ``W_Ta`` and ``b_Ta`` are used detached, so they stay at their initial values.
    ``layer_norm`` (not in the paper; off by default) normalises ``FC(s)`` and ``L_c`` over
    their features before each ReLU, without learnt scale or shift (the parameters, and so
    the state dict, are those of Eq. 3): the critic regularisation of RLPD (Ball et al. 2023)
    that keeps Q from extrapolating far off the data at several updates per env frame.
    """

    def __init__(self, state_dim: int = 24, action_dim: int = 2,
                 widths: Sequence[int] = (800, 600), mode: str = "trainable",
                 layer_norm: bool = False) -> None:
        super().__init__()
        self.layer_norm = bool(layer_norm)
        if mode not in CRITIC_MODES:
            raise ValueError(f"critic mode must be one of {CRITIC_MODES}, got {mode!r}")
        if len(widths) != 2:
            raise ValueError(f"the TFC/CFC critic has exactly two hidden widths, got {widths}")
        self.mode = mode
        self.fc_state = nn.Linear(state_dim, widths[0])
        self.transform_state = nn.Linear(widths[0], widths[1], bias=False)  # T_s: W_Ts
        self.transform_action = nn.Linear(action_dim, widths[1])  # T_a: W_Ta, b_Ta
        self.head = nn.Linear(widths[1], 1)

    def forward(self, state: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        params = {"fc_state.weight": self.fc_state.weight, "fc_state.bias": self.fc_state.bias,
                  "transform_state.weight": self.transform_state.weight,
                  "transform_action.weight": self.transform_action.weight,
                  "transform_action.bias": self.transform_action.bias,
                  "head.weight": self.head.weight, "head.bias": self.head.bias}
        return tfc_q_value(state, action, params, frozen=self.mode == "reference_frozen",
                           layer_norm=self.layer_norm)


def _linear(x: torch.Tensor, weight: torch.Tensor, bias: torch.Tensor | None = None
            ) -> torch.Tensor:
    """``x W^T + b``. With a stack of K weights ``(K, out, in)`` (twin critics), ``x`` of
    shape ``(B, in)`` or ``(K, B, in)`` gives ``(K, B, out)`` in one batched matmul."""
    if weight.dim() == 2:
        return F.linear(x, weight, bias)
    if x.dim() == 2:
        x = x.expand(weight.shape[0], *x.shape)
    # computed as (W x^T)^T: the weight's gradient then comes out in the weight's own
    # (K, out, in) layout, where x W^T would need a transposed copy of it in every backward
    if bias is None:
        return torch.bmm(weight, x.mT).mT
    return torch.baddbmm(bias.unsqueeze(-1), weight, x.mT).mT


def tfc_q_value(state: torch.Tensor, action: torch.Tensor, params: Mapping[str, torch.Tensor],
                frozen: bool = False, layer_norm: bool = False) -> torch.Tensor:
    """Eq. (3) on explicit parameters (names as in :class:`TFCCritic`): ``Q(s, a)``, shape
    ``(..., 1)``.

    Parameters stacked along a leading dim K (TorchRL's twin critics: ``(K, out, in)``)
    evaluate all K critics at once on a ``(B, dim)`` batch and give ``(K, B, 1)``.
    ``frozen`` (``reference_frozen`` mode) detaches ``W_Ts``, ``W_Ta`` and ``b_Ta``;
    ``layer_norm`` normalises both hidden layers before their ReLU (:class:`TFCCritic`).
    """
    w_ts = params["transform_state.weight"]
    w_ta, b_ta = params["transform_action.weight"], params["transform_action.bias"]
    if frozen:
        w_ts, w_ta, b_ta = w_ts.detach(), w_ta.detach(), b_ta.detach()
    norm = _feature_norm if layer_norm else _identity
    l_s = torch.relu(norm(_linear(state, params["fc_state.weight"], params["fc_state.bias"])))
    l_c = norm(_linear(l_s, w_ts) + _linear(action, w_ta, b_ta))
    return _linear(torch.relu(l_c), params["head.weight"], params["head.bias"])


def _feature_norm(x: torch.Tensor) -> torch.Tensor:
    return F.layer_norm(x, x.shape[-1:])


def _identity(x: torch.Tensor) -> torch.Tensor:
    return x


def make_actor(action_spec: TensorSpec, state_dim: int = 24,
               widths: Sequence[int] = (800, 600)) -> TorchRLActor:
    """The deterministic policy as a TorchRL ``Actor``: ``"observation"`` -> ``"action"``."""
    return TorchRLActor(Actor(state_dim, action_spec.shape[-1], widths),
                        in_keys=["observation"], spec=action_spec)


def make_critic(state_dim: int = 24, action_dim: int = 2, widths: Sequence[int] = (800, 600),
                mode: str = "trainable", layer_norm: bool = False) -> ValueOperator:
    """The critic as a TorchRL ``ValueOperator``: (observation, action) -> state_action_value."""
    return ValueOperator(TFCCritic(state_dim, action_dim, widths, mode, layer_norm),
                         in_keys=["observation", "action"])
