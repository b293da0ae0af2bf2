"""Left-right mirror augmentation of sampled transitions (``algo.mirror_probability``).

The robot, its lidar and the reward are symmetric about the robot's x axis: a transition seen
in a mirror (:func:`~hmrl.geometry.mirror_state`, :func:`~hmrl.geometry.mirror_action`) is a
transition of the mirrored arena, with the same reward and flags. Replacing each sampled
transition by its mirror image with probability p shows the learner both sides of every
experience at no cost in env frames; p = 0.5 makes every batch symmetric in law. Not in the
paper (off by default).
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.utils import NestedKey
from torchrl.envs import Transform

from hmrl.geometry import mirror_action, mirror_state

__all__ = ["MIRRORED_ACTIONS", "MIRRORED_STATES", "MirrorAugmentation"]

#: States and actor-space actions of a stored transition that the mirror changes (those
#: present; rewards, flags, w_m and n-step counts are mirror-invariant).
MIRRORED_STATES: tuple[NestedKey, ...] = ("observation", ("next", "observation"))
MIRRORED_ACTIONS: tuple[NestedKey, ...] = ("action", ("machine", "action"), ("human", "action"))


class MirrorAugmentation(Transform):
    """Replay-buffer transform: each row of a sampled batch ``[B]`` is replaced by its mirror
    image with probability ``probability`` (states and every action key present, together).

    Use it as ``TensorDictReplayBuffer(..., transform=MirrorAugmentation(p))``:
    it acts on :meth:`forward` (sampling) only; writes into the buffer are stored unchanged.
    The draws use torch's global generator (seeded by the run's seed).
    """

    def __init__(self, probability: float) -> None:
        if not 0 < probability <= 1:
            raise ValueError(f"MirrorAugmentation: the probability must be in (0, 1], got "
                             f"{probability}")
        super().__init__(in_keys=[], out_keys=[])
        self.probability = float(probability)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        if tensordict.batch_dims != 1:
            raise ValueError(f"MirrorAugmentation mirrors rows of a flat batch, got batch "
                             f"size {tuple(tensordict.batch_size)}")
        state = tensordict.get("observation", None)
        if state is None:
            raise KeyError("MirrorAugmentation: the batch has no 'observation' to mirror")
        flip = torch.rand(tensordict.batch_size[0], device=state.device) < self.probability
        column = flip.unsqueeze(-1)
        keys = tensordict.keys(True)
        for key in MIRRORED_STATES:
            if key in keys:
                value = tensordict.get(key)
                tensordict.set(key, torch.where(column, mirror_state(value), value))
        for key in MIRRORED_ACTIONS:
            if key in keys:
                value = tensordict.get(key)
                tensordict.set(key, torch.where(column, mirror_action(value), value))
        return tensordict

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        raise RuntimeError("MirrorAugmentation augments replay-buffer samples; it is not an "
                           "env transform")

    def extra_repr(self) -> str:
        return f"probability={self.probability}"
