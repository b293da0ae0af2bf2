"""Configuration of :class:`~hmrl.envs.LidarNavEnv` (units: m, rad, s)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from hmrl.config import check_positive
from hmrl.envs.scenarios import ScenarioConfig
from hmrl.reward import RewardConfig

__all__ = [
    "EnvConfig",
    "LidarConfig",
    "LocalOptimumConfig",
    "NoiseConfig",
    "RobotConfig",
    "TerminationConfig",
]


@dataclass(frozen=True)
class RobotConfig:
    """Differential-drive robot: disc radius (m), speed limits, control period, latency.

    ``latency_steps`` is the paper's command delay t_w in control periods: the command sent at
    step t is executed at step t + latency_steps (0 = immediately).
    """

    radius: float = 0.2
    v_max: float = 1.0
    w_max: float = 1.0
    dt: float = 0.1
    latency_steps: int = 1

    def __post_init__(self) -> None:
        check_positive("robot", self, ("radius", "v_max", "w_max", "dt"))
        if not isinstance(self.latency_steps, int) or self.latency_steps < 0:
            raise ValueError(f"robot.latency_steps must be an int >= 0, got {self.latency_steps!r}")


@dataclass(frozen=True)
class LidarConfig:
    """Planar lidar centred on the robot, facing forward.

    ``num_beams`` rays over ``fov`` (rad), reduced to ``num_sectors`` minima, right to left.
    """

    num_beams: int = 180
    fov: float = math.pi
    max_range: float = 10.0
    num_sectors: int = 20
    height: float = 0.2
    num_threads: int = 0
    cylinder_segments: int = 32

    def __post_init__(self) -> None:
        check_positive("lidar", self, ("num_beams", "fov", "max_range", "num_sectors", "height"))
        if self.fov > 2 * math.pi:
            raise ValueError(f"lidar.fov must be <= 2 pi rad, got {self.fov}")
        if self.num_beams % self.num_sectors:
            raise ValueError(f"lidar.num_beams={self.num_beams} must be a multiple of "
                             f"lidar.num_sectors={self.num_sectors}")
        if self.num_threads < 0 or self.cylinder_segments < 8:
            raise ValueError("lidar.num_threads must be >= 0 and lidar.cylinder_segments >= 8")


#: how noise is drawn (:class:`NoiseConfig`)
NOISE_STREAMS = ("shared", "episode")


@dataclass(frozen=True)
class NoiseConfig:
    """Gaussian noise N_i of the paper's Table 1, clipped to +-clip.

    Table 1 gives N_i in [-0.2, 0.2]; we read it as a Gaussian with std 0.1 clipped at
    +-0.2 (two standard deviations), on the observed ranges (m) and on the executed
    (v m/s, omega rad/s). Termination and reward use the true ranges.

    ``stream``: where the draws come from. ``shared`` (the default, and what every result
    before it was measured with): one generator for all robots, so the noise an episode
    meets depends on when the other robots' episodes ended. ``episode``: every episode has
    its own generator, seeded by the env seed and the episode's scenario index (evaluation
    scenario j; in training, where scenarios have no index, the robot and its episode
    count): two systems evaluated with the same seed meet the same noise, step by step, on
    every scenario, so their episodes pair exactly and differ only where the systems act
    differently (docs/benchmark.md, "Paired noise").
    """

    range_std: float = 0.1
    range_clip: float = 0.2
    action_std: float = 0.1
    action_clip: float = 0.2
    stream: str = "shared"

    def __post_init__(self) -> None:
        for name in ("range_std", "range_clip", "action_std", "action_clip"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"noise.{name} must be a finite number >= 0, got {value!r}")
        if self.stream not in NOISE_STREAMS:
            raise ValueError(f"noise.stream must be one of {NOISE_STREAMS}, got {self.stream!r}")


@dataclass(frozen=True)
class TerminationConfig:
    """Goal radius delta_D (m), lidar collision range (m), and the episode step limit."""

    goal_radius: float = 0.3
    collision_range: float = 0.35
    max_steps: int = 500

    def __post_init__(self) -> None:
        check_positive("termination", self, ("goal_radius", "collision_range", "max_steps"))


@dataclass(frozen=True)
class LocalOptimumConfig:
    """The paper's local-optimum rule: displacement under ``min_displacement`` m over
    ``window`` consecutive steps."""

    window: int = 50
    min_displacement: float = 0.2

    def __post_init__(self) -> None:
        check_positive("local_optimum", self, ("window", "min_displacement"))


@dataclass(frozen=True)
class EnvConfig:
    """Everything :class:`~hmrl.envs.LidarNavEnv` needs besides the number of robots.

    ``out_of_bounds_action``: ``"error"`` (default) raises on actions outside [-1, 1];
    ``"clip"`` clips them silently.
    """

    robot: RobotConfig = field(default_factory=RobotConfig)
    lidar: LidarConfig = field(default_factory=LidarConfig)
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    termination: TerminationConfig = field(default_factory=TerminationConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    scenario: ScenarioConfig = field(default_factory=ScenarioConfig)
    local_optimum: LocalOptimumConfig = field(default_factory=LocalOptimumConfig)
    out_of_bounds_action: str = "error"

    def __post_init__(self) -> None:
        if self.out_of_bounds_action not in ("error", "clip"):
            raise ValueError("out_of_bounds_action must be 'error' or 'clip', "
                             f"got {self.out_of_bounds_action!r}")
        if self.termination.collision_range >= self.lidar.max_range:
            raise ValueError("termination.collision_range must be below lidar.max_range")
        if self.scenario.start_clearance <= max(self.robot.radius,
                                                self.termination.collision_range):
            raise ValueError(
                f"scenario.start_clearance={self.scenario.start_clearance} m must exceed the "
                f"robot radius and the collision range, or episodes start in collision"
            )
