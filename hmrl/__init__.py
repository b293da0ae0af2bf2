"""hmrl: human-machine hybrid deep reinforcement learning for mobile-robot navigation."""

from hmrl.envs.gym_env import register_envs

__version__ = "0.1.0"

register_envs()
