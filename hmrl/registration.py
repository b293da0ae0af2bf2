"""Gymnasium registration of ``hmrl/LidarNav-v0`` by a string entry point.

Kept apart from :mod:`hmrl.envs` so that ``import hmrl`` (and so ``import hmrl.reporting``)
does not import torch, TorchRL or pybullet; they load when the env is first made.
"""

from __future__ import annotations

__all__ = ["ENV_ID", "register_envs"]

ENV_ID = "hmrl/LidarNav-v0"


def register_envs() -> None:
    """Register ``hmrl/LidarNav-v0`` with gymnasium (idempotent)."""
    import gymnasium

    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="hmrl.envs.gym_env:LidarNavGymEnv")
