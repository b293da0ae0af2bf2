"""Shared helpers: deterministic, noise-free envs on hand-made arenas; scripts/ as modules."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from hmrl.envs import EnvConfig, FixedMap, FixedMapSource, LidarNavEnv
from hmrl.envs.config import NoiseConfig, RobotConfig, TerminationConfig
from hmrl.envs.scenarios import Arena, ScenarioConfig

NO_NOISE = NoiseConfig(range_std=0.0, range_clip=0.0, action_std=0.0, action_clip=0.0)


def make_arena(boxes=(), cylinders=(), half: float = 30.0) -> Arena:
    """An arena from box rows (cx, cy, hx, hy, yaw) and cylinder rows (cx, cy, r)."""
    return Arena(np.asarray(boxes, dtype=np.float64).reshape(-1, 5),
                 np.asarray(cylinders, dtype=np.float64).reshape(-1, 3),
                 (-half, -half, half, half), "test")


def exact_config(latency: int = 0, max_steps: int = 500, **kw) -> EnvConfig:
    return EnvConfig(noise=NO_NOISE, robot=RobotConfig(latency_steps=latency),
                     termination=TerminationConfig(max_steps=max_steps), **kw)


def fixed_env(arena: Arena, start, goal, num_robots: int = 1, **cfg) -> LidarNavEnv:
    config = exact_config(**cfg)
    source = FixedMapSource(FixedMap(arena, tuple(start), tuple(goal)), config.scenario)
    return LidarNavEnv(num_robots, config, scenario_source=source, seed=0)


@pytest.fixture
def open_arena() -> Arena:
    """No obstacles at all: every ray returns max range."""
    return make_arena()


__all__ = ["NO_NOISE", "ScenarioConfig", "exact_config", "fixed_env", "make_arena"]


def load_script(name: str):
    """``scripts/<name>.py`` as a module, so that a test calls its ``main(argv)`` in-process
    (scripts/ is not a package)."""
    path = Path(__file__).resolve().parents[1] / "scripts" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"script_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
