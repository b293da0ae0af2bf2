"""Run state as module buffers, so that ``state_dict()`` (and so every checkpoint) holds it.

Per-robot state is shaped by the batch, which a transform learns only at its first reset;
:class:`ResizingBuffers` lets such buffers start empty and take the shape of what is loaded.
"""

from __future__ import annotations

import torch

__all__ = ["ResizingBuffers"]


class ResizingBuffers(torch.nn.Module):
    """Mixin for modules whose buffers are (re)shaped at run time: ``load_state_dict`` adopts
    the saved shape instead of failing on a size mismatch (dtype and device stay the
    module's)."""

    def _load_from_state_dict(self, state_dict, prefix, local_metadata, strict, missing_keys,
                              unexpected_keys, error_msgs) -> None:
        for name, buffer in self._buffers.items():
            saved = state_dict.get(prefix + name)
            if buffer is not None and saved is not None and saved.shape != buffer.shape:
                self._buffers[name] = torch.empty(saved.shape, dtype=buffer.dtype,
                                                  device=buffer.device)
        super()._load_from_state_dict(state_dict, prefix, local_metadata, strict,
                                      missing_keys, unexpected_keys, error_msgs)
