"""Networks of the paper's Fig. 3: the actor and the TFC/CFC critic, and their TorchRL wrappers."""

from hmrl.models.networks import CRITIC_MODES, Actor, TFCCritic, make_actor, make_critic

__all__ = ["CRITIC_MODES", "Actor", "TFCCritic", "make_actor", "make_critic"]
