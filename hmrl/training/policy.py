"""Loading trained policies for evaluation and deployment."""

from __future__ import annotations

from pathlib import Path

from torchrl.data import Bounded

from hmrl.config import from_dict
from hmrl.models import make_actor
from hmrl.training.checkpoint import load_checkpoint
from hmrl.training.config import ModelConfig


def load_actor(path: str | Path, state_dim: int = 24):
    """The deterministic actor from ``actor.pt`` or a full ``checkpoints/last.pt``."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no policy file at {path}")
    state = load_checkpoint(path)  # digest checked, no pickled code run
    if not isinstance(state, dict) or "config" not in state:
        raise ValueError(f"{path} is not an hmrl policy file (no 'config' entry)")
    model = from_dict(ModelConfig, state["config"]["model"], "model")
    actor = make_actor(Bounded(-1.0, 1.0, shape=(2,)), state_dim, model.actor_widths)
    if "actor" in state:
        actor.load_state_dict(state["actor"])
    else:  # a training checkpoint: the actor's parameters live in the TD3 loss module
        td3 = state["learner"]["td3"] if "learner" in state else state["td3"]
        params = {k.removeprefix("actor_network_params."): v
                  for k, v in td3["loss"].items()
                  if k.startswith("actor_network_params.")}
        actor.load_state_dict(params)
    actor.eval()
    return actor
