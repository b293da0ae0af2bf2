"""TD3 training shared by every experiment (they differ in config only)."""

from hmrl.training.config import (
    AlgoConfig,
    EvalConfig,
    LoggerConfig,
    ModelConfig,
    RunConfig,
    TrainConfig,
)
from hmrl.training.loop import train
from hmrl.training.td3 import (
    REPLAY_KEYS,
    TD3,
    make_exploration_policy,
    make_replay_buffer,
    make_td3,
)

__all__ = [
    "REPLAY_KEYS",
    "TD3",
    "AlgoConfig",
    "EvalConfig",
    "LoggerConfig",
    "ModelConfig",
    "RunConfig",
    "TrainConfig",
    "make_exploration_policy",
    "make_replay_buffer",
    "make_td3",
    "train",
]
