"""hmrl: human-machine hybrid deep reinforcement learning for mobile-robot navigation."""

from hmrl.registration import register_envs  # gymnasium only: a cheap import

__version__ = "0.1.0"

register_envs()
