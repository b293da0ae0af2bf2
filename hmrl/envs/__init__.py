"""The lidar navigation world: env, scenarios, transforms."""

from hmrl.envs.config import EnvConfig, LidarConfig, NoiseConfig, RobotConfig, TerminationConfig
from hmrl.envs.lidar_nav import LidarNavEnv
from hmrl.envs.scenarios import (
    Arena,
    FixedMap,
    FixedMapSource,
    MapError,
    ProceduralArena,
    Scenario,
    ScenarioConfig,
    ScenarioError,
    load_map,
    make_scenario_source,
)
from hmrl.envs.transforms import OBSERVATION_KEYS, LocalOptimumDetector, nav_observation

__all__ = [
    "OBSERVATION_KEYS",
    "Arena",
    "EnvConfig",
    "FixedMap",
    "FixedMapSource",
    "LidarConfig",
    "LidarNavEnv",
    "LocalOptimumDetector",
    "MapError",
    "NoiseConfig",
    "ProceduralArena",
    "RobotConfig",
    "Scenario",
    "ScenarioConfig",
    "ScenarioError",
    "TerminationConfig",
    "load_map",
    "make_env",
    "make_scenario_source",
    "nav_observation",
]


def make_env(num_robots: int = 1, config: EnvConfig | None = None, seed: int | None = None,
             stuck_window: int = 50, stuck_displacement: float = 0.2):
    """The standard stack: ``LidarNavEnv`` + 24-dim ``"observation"`` + local-optimum flag."""
    from torchrl.envs import Compose, TransformedEnv

    base = LidarNavEnv(num_robots, config, seed=seed)
    return TransformedEnv(base, Compose(nav_observation(),
                                        LocalOptimumDetector(stuck_window, stuck_displacement)))
