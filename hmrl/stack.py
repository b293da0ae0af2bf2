"""The env stack and the behaviour policy, assembled in one place for every phase.

:func:`build_stack` is the only code that puts hmrl's transforms together; training,
evaluation, the demo and the console all get their env from it (through
:func:`hmrl.experiment.make_stack` when they start from a run config). The stack is::

    LidarNavEnv -> [LTPGoal] -> nav_observation -> LocalOptimumDetector -> InitTracker
                -> [alert_detector] -> [RewardSum]

and, when a human takes part, :meth:`Stack.policy` wraps the machine policy in an
:class:`~hmrl.human.HMCDMPolicy` (operator input and fusion in the behaviour policy, so the
collector stores the executed action).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

from tensordict import TensorDictBase

__all__ = ["PHASES", "Stack", "build_stack", "make_stack"]

PHASES = ("train", "eval", "console")


@dataclass
class Stack:
    """An env stack and the H-MCDM parts that belong to its behaviour policy.

    ``weight`` (w_m schedule), ``human`` (:class:`~hmrl.human.HumanInput`, bound to ``env``) and
    ``fusion`` (:class:`~hmrl.human.HMCDMFusion`) are None without a human; ``ltp`` is the
    :class:`~hmrl.ltp.LTPGoal` on the env, or None.
    """

    env: object
    weight: object | None = None
    human: object | None = None
    fusion: object | None = None
    ltp: object | None = None

    @property
    def base(self):
        """The :class:`~hmrl.envs.LidarNavEnv` under the transforms."""
        return self.env.base_env

    @property
    def operator(self):
        return None if self.human is None else self.human.operator

    def policy(self, machine: Callable[[TensorDictBase], TensorDictBase] | None):
        """The behaviour policy over ``machine`` (a_m): ``machine`` itself without a human,
        else an :class:`~hmrl.human.HMCDMPolicy` (``machine=None`` for the Human strategy);
        with LTP turning (``ltp.turn_angle > 0``) wrapped in :class:`~hmrl.ltp.TurnInPlace`,
        so the turn is what the env executes and a collector stores."""
        if self.human is None:
            if machine is None:
                raise ValueError("a stack without a human needs a machine policy")
            policy = machine
        else:
            from hmrl.human import HMCDMPolicy

            policy = HMCDMPolicy(machine, self.human, self.fusion)
        if self.ltp is not None and self.ltp.config.turn_angle > 0:
            from hmrl.ltp import TurnInPlace

            policy = TurnInPlace(policy, turn_key=(self.ltp.prefix, "turn"))
        return policy

    def state_dict(self) -> dict:
        """The env's run state: base env (episodes, scenarios, RNGs) and every transform's
        buffers (detector windows, LTP memories)."""
        return {"base": self.base.state_dict(), "transforms": self.env.transform.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        self.base.load_state_dict(state["base"])
        self.env.transform.load_state_dict(state["transforms"])

    def close(self) -> None:
        self.env.close(raise_if_closed=False)


def build_stack(num_robots: int, env_config=None, seed: int | None = None, *, fusion=None,
                human=None, ltp=None, scenario_source=None, episode_returns: bool = False,
                operator_seed: int | None = None) -> Stack:
    """The stack for ``num_robots`` robots of ``env_config`` (an :class:`~hmrl.envs.EnvConfig`).

    ``fusion`` (:class:`~hmrl.human.FusionConfig`, mode not ``none``) with ``human``
    (:class:`~hmrl.human.HumanConfig`) adds the stagnation alert and the operator; ``ltp`` (an
    enabled :class:`~hmrl.ltp.LTPConfig`) substitutes local target points for the goal;
    ``episode_returns`` adds ``RewardSum`` (``"episode_reward"``). ``seed`` seeds the env and,
    unless ``operator_seed`` is given, the operator.
    """
    from torchrl.envs import InitTracker, RewardSum

    from hmrl.envs import make_env

    env = make_env(num_robots, env_config, seed=seed, scenario_source=scenario_source)
    env.append_transform(InitTracker())
    stack = Stack(env)
    if fusion is not None and fusion.mode != "none":
        from hmrl.human import HMCDMFusion, HumanConfig, HumanInput, make_operator, make_weight
        from hmrl.human.transforms import alert_detector

        alone = fusion.mode == "human_only"
        human = human or HumanConfig()
        env.append_transform(alert_detector(fusion.alert_window))
        stack.weight = make_weight(fusion)
        operator = make_operator(human, seed if operator_seed is None else operator_seed,
                                 full_time=alone)
        stack.human = HumanInput(operator, stack.weight, env=env)
        stack.fusion = HMCDMFusion(stack.weight, "human_only" if alone else "fuse")
    if ltp is not None and ltp.enabled:
        from hmrl.ltp import add_ltp

        stack.ltp = add_ltp(env, ltp)
    if episode_returns:
        env.append_transform(RewardSum())
    if env_config is not None and env_config.scenario.family == "mixed":
        from hmrl.envs.transforms import FamilyTag

        env.append_transform(FamilyTag())  # per-family training metrics
    return stack


def make_stack(cfg, phase: str, num_robots: int | None = None,
               scenario_source=None) -> Stack:
    """The env stack of a run config for ``phase``:

    * ``train``: ``train.num_robots`` robots, training goals at least
      ``train.min_start_goal_distance`` away, the operator when ``fusion.mode`` is not
      ``none``, LTPs when enabled, episode returns;
    * ``eval``: ``num_robots`` (default ``eval.num_robots``), the operator only with
      ``eval.with_human`` or the Human strategy;
    * ``console``: one robot, the operator whenever the config has fusion.
    """
    if phase not in PHASES:
        raise ValueError(f"phase must be one of {PHASES}, got {phase!r}")
    env_config, returns = cfg.env, False
    with_human = cfg.fusion.mode != "none"
    if phase == "train":
        num_robots = num_robots or cfg.train.num_robots
        returns = True
        if cfg.train.min_start_goal_distance is not None:
            env_config = dataclasses.replace(env_config, scenario=dataclasses.replace(
                env_config.scenario, min_start_goal_distance=cfg.train.min_start_goal_distance))
    elif phase == "eval":
        num_robots = num_robots or cfg.eval.num_robots
        with_human = cfg.eval.with_human or cfg.fusion.mode == "human_only"
    else:
        num_robots = 1
    return build_stack(num_robots, env_config, cfg.seed,
                       fusion=cfg.fusion if with_human else None, human=cfg.human,
                       ltp=cfg.ltp, scenario_source=scenario_source, episode_returns=returns)
