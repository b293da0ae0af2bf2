"""Typed configuration of a training / evaluation run (built from the Hydra config)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from hmrl.config import check_positive
from hmrl.envs.config import EnvConfig
from hmrl.human.config import FusionConfig, HumanConfig
from hmrl.ltp.config import LTPConfig

__all__ = ["AlgoConfig", "EvalConfig", "LoggerConfig", "ModelConfig", "RunConfig", "TrainConfig"]


@dataclass(frozen=True)
class ModelConfig:
    """Actor widths (24 -> w1 -> w2 -> 2) and the TFC/CFC critic's widths and mode;
    ``critic_layer_norm``: normalise the critic's hidden layers (not in the paper, off;
    :class:`~hmrl.models.TFCCritic`)."""

    actor_widths: tuple[int, ...] = (800, 600)
    critic_widths: tuple[int, int] = (800, 600)
    critic_mode: str = "trainable"
    critic_layer_norm: bool = False

    def __post_init__(self) -> None:
        from hmrl.models import CRITIC_MODES

        if self.critic_mode not in CRITIC_MODES:
            raise ValueError(f"model.critic_mode must be one of {CRITIC_MODES}, "
                             f"got {self.critic_mode!r}")
        if len(self.critic_widths) != 2 or min(self.critic_widths) < 1:
            raise ValueError(f"model.critic_widths must be two positive ints, "
                             f"got {self.critic_widths}")
        if not self.actor_widths or min(self.actor_widths) < 1:
            raise ValueError(f"model.actor_widths must be positive ints, got {self.actor_widths}")


@dataclass(frozen=True)
class AlgoConfig:
    """TD3 hyper-parameters (Table 1 and the text) and the exploration schedule.

    ``tau``: the text says 0.005, Table 1 says 0.05 (see docs/design-choices.md).
    Exploration: Gaussian noise on the actor-space action, std annealed linearly from
    ``sigma_init`` to ``sigma_end`` over ``sigma_anneal_frames`` env frames.
    ``objective``: ``td3`` (the paper's) or ``pvp`` (the PVP-style baseline of
    :mod:`hmrl.training.pvp`: ``proxy_value`` labels on the human's takeovers, a separate
    human buffer supplying ``human_batch_share`` of each batch). ``reward_scale`` multiplies
    the env reward in the TD targets (PVP: 0, reward-free). ``preactivation_penalty`` > 0
    adds that times the mean squared pre-tanh output of the actor to the actor loss (as SAC's
    reference code does): an actor driven into tanh saturation gets no gradient from Q and
    stays there (a policy fixed at v = 0, |omega| = 1; docs/results.md, "Sample efficiency");
    the penalty pulls it back. 0: off (the paper's TD3). ``imitation_weight`` > 0 adds
    behaviour cloning of a_h on the batch's human rows to the actor loss, scaled to |Q| as
    in TD3+BC (:func:`~hmrl.training.td3.human_imitation_loss`; 0.4 = TD3+BC's alpha 2.5).
    0: off (the paper's H-MCDM learns from the fused actions through Q alone).
    ``imitation_weight_end`` (None: constant): the weight goes linearly from
    ``imitation_weight`` to this over ``imitation_anneal_frames`` env frames from
    ``imitation_anneal_start`` (held until then) and stays there
    (:meth:`imitation_weight_at`; trust the human while the critic knows little, as DAPG
    decays its demonstration term).
    ``n_steps`` > 1: n-step TD targets (the discounted reward of up to n executed steps, then
    the bootstrap; :mod:`hmrl.training.nstep`). 1: TD3's one-step targets, as in the paper.
    ``takeover_cost`` > 0 subtracts that from the env reward of each transition after which
    the operator takes over (HACO's intervention cost, :mod:`hmrl.training.takeover`); needs
    an operator in the loop. 0: off, as in the paper.
    ``mirror_probability`` > 0: each sampled transition is replaced by its left-right mirror
    image with that probability (:mod:`hmrl.training.mirror`; 0.5: symmetric batches). 0:
    off, as in the paper.
    ``actor_average_frames`` > 0: the deployed actor (periodic evaluations, ``actor.pt``) is an
    exponential moving average of the trained actor's parameters with that time constant in
    env frames (:meth:`actor_average_decay`; Polyak averaging of the iterates); training and
    exploration still use the trained actor. 0: off (the last iterate), as in the paper.
    """

    gamma: float = 0.99
    tau: float = 0.005
    lr_actor: float = 1e-3
    lr_critic: float = 1e-3
    fused_adam: bool = True
    policy_noise: float = 0.2
    noise_clip: float = 0.5
    policy_delay: int = 2
    loss_function: str = "l2"
    batch_size: int = 128
    utd_ratio: float = 0.25
    buffer_size: int = 1_000_000
    buffer_storage: str = "tensor"
    init_random_frames: int = 5_000
    sigma_init: float = 1.0
    sigma_end: float = 0.1
    sigma_anneal_frames: int = 500_000
    forced_turn_near_obstacles: bool = False
    forced_turn_distance: float = 0.6
    forced_turn_probability: float = 0.15
    objective: str = "td3"
    reward_scale: float = 1.0
    proxy_value: float = 1.0
    human_batch_share: float = 0.5
    preactivation_penalty: float = 0.0
    imitation_weight: float = 0.0
    imitation_weight_end: float | None = None
    imitation_anneal_frames: int = 0
    imitation_anneal_start: int = 0
    n_steps: int = 1
    takeover_cost: float = 0.0
    mirror_probability: float = 0.0
    actor_average_frames: int = 0

    def __post_init__(self) -> None:
        if self.objective not in ("td3", "pvp"):
            raise ValueError(f"algo.objective must be td3 or pvp, got {self.objective!r}")
        if isinstance(self.n_steps, bool) or not isinstance(self.n_steps, int) \
                or self.n_steps < 1:
            raise ValueError(f"algo.n_steps must be an integer >= 1 (1: TD3's one-step "
                             f"targets), got {self.n_steps!r}")
        if self.n_steps > 1 and self.objective != "td3":
            raise ValueError(f"algo.n_steps={self.n_steps} sums the env reward over n steps; "
                             f"algo.objective={self.objective} learns without it: use "
                             "n_steps=1")
        for name in ("reward_scale", "preactivation_penalty", "imitation_weight",
                     "takeover_cost"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"algo.{name} must be a finite number >= 0, got {value}")
        if not (math.isfinite(self.mirror_probability) and 0 <= self.mirror_probability <= 1):
            raise ValueError(f"algo.mirror_probability is the share of sampled transitions "
                             f"mirrored, in [0, 1], got {self.mirror_probability}")
        if isinstance(self.actor_average_frames, bool) \
                or not isinstance(self.actor_average_frames, int) or self.actor_average_frames < 0:
            raise ValueError(f"algo.actor_average_frames is the averaged actor's time constant "
                             f"in env frames, an integer >= 0 (0: off), got "
                             f"{self.actor_average_frames!r}")
        if self.takeover_cost and self.objective != "td3":
            raise ValueError(f"algo.takeover_cost={self.takeover_cost} is charged on the env "
                             f"reward; algo.objective={self.objective} learns without it: use "
                             "takeover_cost=0")
        if self.imitation_anneal_start < 0:
            raise ValueError("algo.imitation_anneal_start must be >= 0 env frames, got "
                             f"{self.imitation_anneal_start}")
        if self.imitation_weight_end is not None:
            end = self.imitation_weight_end
            if not (math.isfinite(end) and end >= 0 and self.imitation_weight > 0
                    and self.imitation_anneal_frames > 0):
                raise ValueError(
                    "algo.imitation_weight_end anneals the imitation term: it needs "
                    "imitation_weight > 0, imitation_anneal_frames > 0 and an end >= 0, got "
                    f"{self.imitation_weight} -> {end} over {self.imitation_anneal_frames} frames")
        if not 0 < self.human_batch_share < 1:
            raise ValueError(f"algo.human_batch_share must be in (0, 1), "
                             f"got {self.human_batch_share}")
        check_positive("algo", self, ("proxy_value",))
        check_positive("algo", self, ("lr_actor", "lr_critic", "policy_delay", "batch_size",
                                 "utd_ratio", "buffer_size", "sigma_anneal_frames", "tau"))
        if not 0 < self.gamma < 1:
            raise ValueError(f"algo.gamma must be in (0, 1), got {self.gamma}")
        if not 0 < self.tau <= 1:
            raise ValueError(f"algo.tau must be in (0, 1], got {self.tau}")
        if self.loss_function not in ("l2", "smooth_l1", "l1"):
            raise ValueError(f"algo.loss_function must be l2, smooth_l1 or l1, "
                             f"got {self.loss_function!r}")
        if self.buffer_storage not in ("tensor", "memmap"):
            raise ValueError(f"algo.buffer_storage must be 'tensor' or 'memmap', "
                             f"got {self.buffer_storage!r}")
        if self.init_random_frames < 0 or self.sigma_end < 0 or self.sigma_init < 0:
            raise ValueError("algo.init_random_frames, sigma_init and sigma_end must be >= 0")

    def actor_average_decay(self) -> float:
        """The moving average's decay per actor update: ``exp(-1 / K)`` with ``K`` the actor
        updates in ``actor_average_frames`` env frames (``utd_ratio / policy_delay`` a frame),
        so an update's weight falls by e in that many frames. Needs
        ``actor_average_frames`` > 0."""
        if self.actor_average_frames <= 0:
            raise ValueError("algo.actor_average_frames is 0: the actor is not averaged")
        updates = self.actor_average_frames * self.utd_ratio / self.policy_delay
        return math.exp(-1.0 / updates)

    def imitation_weight_at(self, frames: int) -> float:
        """The imitation term's weight after ``frames`` env frames (constant unless
        ``imitation_weight_end`` is set: then linear to it over ``imitation_anneal_frames``
        from ``imitation_anneal_start``)."""
        if self.imitation_weight_end is None:
            return self.imitation_weight
        progress = min(1.0, max(0, frames - self.imitation_anneal_start)
                       / self.imitation_anneal_frames)
        return self.imitation_weight + progress * (self.imitation_weight_end
                                                   - self.imitation_weight)


@dataclass(frozen=True)
class TrainConfig:
    """Budget and cadence, in env frames (one frame = one robot step).

    Periodic evaluation (``eval_episodes`` episodes, on fixed scenarios drawn from
    ``eval_seed``, the run's seed if None) runs every ``eval_every_frames`` frames, every
    ``eval_every_minutes`` of training time and/or once the frame count reaches each of
    ``eval_at_frames`` (a learning curve at chosen budgets, e.g. 10k, 30k, 100k, 300k); each
    writes a row of ``evals.csv``. Its scenarios are the evaluation scenarios
    ``eval_first_scenario`` + 0, 1, ... (the reported evaluations use 0, 1, ...; a large
    offset keeps a tuning criterion off them). Training time
    (what ``max_wall_minutes`` bounds) excludes these evaluations. ``stop_at_eval_success``
    > 0 ends the run at the first periodic evaluation that reaches it. ``save_eval_actors``
    keeps the actor of each periodic evaluation as ``actors/actor_<frames>.pt`` (the format
    of ``actor.pt``), so a point of the learning curve can be evaluated again elsewhere
    (another arena, more episodes).
    ``init_from``: start from a trained policy instead of from scratch (Algorithm 2 goes on
    training the H-MCDM policy): a run's ``checkpoints/last.pt`` (actor, twin critics, their
    targets and both optimisers) or an ``actor.pt`` (the actor and its target; the critics
    start fresh). ``actor_freeze_frames``: no actor step for that many frames, so that fresh
    critics learn the given policy's values before they steer it.
    ``min_start_goal_distance`` (m), if set, replaces the env's for the *training* episodes
    only (nearer goals give early successes); evaluation always uses the env config."""

    num_robots: int = 16
    total_frames: int = 300_000
    frames_per_batch: int = 256
    max_wall_minutes: float = 0.0
    log_every_frames: int = 5_000
    eval_every_frames: int = 50_000
    eval_episodes: int = 48
    eval_every_minutes: float = 0.0
    eval_at_frames: tuple[int, ...] = ()
    eval_seed: int | None = None
    eval_first_scenario: int = 0
    stop_at_eval_success: float = 0.0
    save_eval_actors: bool = True
    init_from: str | None = None
    actor_freeze_frames: int = 0
    checkpoint_every_frames: int = 25_000
    save_buffer: bool = False
    torch_threads: int = 1
    max_episodes: int = 0
    min_start_goal_distance: float | None = None

    def __post_init__(self) -> None:
        check_positive("train", self, ("num_robots", "total_frames", "frames_per_batch",
                                  "log_every_frames", "checkpoint_every_frames",
                                  "torch_threads"))
        if self.frames_per_batch % self.num_robots:
            raise ValueError(f"train.frames_per_batch={self.frames_per_batch} must be a "
                             f"multiple of train.num_robots={self.num_robots}")
        if self.min_start_goal_distance is not None and self.min_start_goal_distance < 0:
            raise ValueError("train.min_start_goal_distance must be >= 0 m")
        if min(self.eval_every_frames, self.eval_episodes, self.max_wall_minutes,
               self.max_episodes, self.eval_every_minutes, self.eval_first_scenario) < 0:
            raise ValueError("train.eval_every_frames, eval_every_minutes, eval_episodes, "
                             "eval_first_scenario, max_wall_minutes and max_episodes must be "
                             ">= 0")
        if any(f <= 0 for f in self.eval_at_frames) or \
                list(self.eval_at_frames) != sorted(set(self.eval_at_frames)):
            raise ValueError(f"train.eval_at_frames must be increasing positive frame counts, "
                             f"got {list(self.eval_at_frames)}")
        if self.actor_freeze_frames < 0:
            raise ValueError("train.actor_freeze_frames must be >= 0")
        if not 0 <= self.stop_at_eval_success <= 1:
            raise ValueError("train.stop_at_eval_success must be a success rate in [0, 1]")


@dataclass(frozen=True)
class EvalConfig:
    """The paper's protocol: ``epochs`` x ``episodes_per_epoch`` (paper: 100 x 50).

    ``with_human``: the run's operator and fusion take part (H-MCDM policies are evaluated
    alone by default, as in the paper; ``human_only`` always uses the operator).
    ``scripted: gap_follower`` evaluates the scripted reference controller instead of a
    checkpoint. ``first_scenario`` shifts the scenario range (reported results use 0; tune
    on a disjoint range, e.g. 100000). ``trace``: also write ``traces.npz``, every episode's
    poses and (with LTPs) the target in force per step (for :mod:`hmrl.ltp.diagnosis`).
    ``torch_threads``: torch's intra-op threads while evaluating (fixed, because a policy's
    float results, and so rare outcomes, depend on it; 1 is also the fastest for these
    networks)."""

    epochs: int = 20
    episodes_per_epoch: int = 50
    num_robots: int = 25
    checkpoint: str | None = None
    out_dir: str | None = None
    with_human: bool = False
    scripted: str | None = None
    first_scenario: int = 0
    trace: bool = False
    torch_threads: int = 1

    def __post_init__(self) -> None:
        check_positive("eval", self, ("epochs", "episodes_per_epoch", "num_robots",
                                      "torch_threads"))
        if self.first_scenario < 0:
            raise ValueError("eval.first_scenario must be >= 0")
        if self.scripted not in (None, "gap_follower"):
            raise ValueError(f"eval.scripted must be null or gap_follower, got {self.scripted!r}")


@dataclass(frozen=True)
class LoggerConfig:
    """``backend``: ``csv`` (metrics.csv only) or ``tensorboard`` (also TensorBoard events)."""

    backend: str = "csv"
    progress_bar: bool = True

    def __post_init__(self) -> None:
        if self.backend not in ("csv", "tensorboard"):
            raise ValueError(f"logger.backend must be 'csv' or 'tensorboard', "
                             f"got {self.backend!r}")


@dataclass(frozen=True)
class RunConfig:
    """Everything one run needs."""

    name: str = "basic_drl"
    seed: int = 0
    resume: bool = False
    env: EnvConfig = field(default_factory=EnvConfig)
    model: ModelConfig = field(default_factory=ModelConfig)
    algo: AlgoConfig = field(default_factory=AlgoConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    eval: EvalConfig = field(default_factory=EvalConfig)
    logger: LoggerConfig = field(default_factory=LoggerConfig)
    fusion: FusionConfig = field(default_factory=FusionConfig)
    human: HumanConfig = field(default_factory=HumanConfig)
    ltp: LTPConfig = field(default_factory=LTPConfig)

    def __post_init__(self) -> None:
        guided = self.human.operator == "simulated" and self.human.simulated.ltp_guidance
        if guided and not self.ltp.enabled:
            raise ValueError("human.simulated.ltp_guidance needs local target points (ltp=paper)")
        if self.algo.objective == "pvp" and (self.human.operator == "none"
                                             or self.fusion.mode == "none"):
            raise ValueError("algo.objective=pvp learns from the human's takeovers: it needs "
                             "an operator and a fusion (experiment=pvp)")
        if self.algo.imitation_weight > 0 and (self.human.operator == "none"
                                               or self.fusion.mode == "none"):
            raise ValueError("algo.imitation_weight > 0 imitates the human's commands: it "
                             "needs an operator and a fusion (experiment=hmcdm_imitation_100k)")
        if self.fusion.mode != "none" and self.human.operator == "none":
            raise ValueError(f"fusion.mode={self.fusion.mode!r} needs a human operator "
                             "(human=expert, novice, ...)")
