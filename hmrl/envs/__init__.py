"""The lidar navigation world: env, scenarios, transforms."""

from hmrl.envs.config import (
    EnvConfig,
    LidarConfig,
    LocalOptimumConfig,
    NoiseConfig,
    RobotConfig,
    TerminationConfig,
)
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
    "LocalOptimumConfig",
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
             scenario_source=None):
    """The standard stack: ``LidarNavEnv`` + 24-dim ``"observation"`` + ``("info","stuck")``.

    Transforms that rewrite the goal (LTP) go between the base env and ``nav_observation``.
    """
    from torchrl.envs import Compose, TransformedEnv

    config = config or EnvConfig()
    base = LidarNavEnv(num_robots, config, scenario_source=scenario_source, seed=seed)
    lo = config.local_optimum
    return TransformedEnv(base, Compose(nav_observation(),
                                        LocalOptimumDetector(lo.window, lo.min_displacement)))
