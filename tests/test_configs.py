from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from hmrl.config import ConfigError, from_dict, to_dict
from hmrl.envs import EnvConfig, LidarNavEnv

CONF = Path(__file__).resolve().parents[1] / "conf"


def compose_env(*overrides):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=list(overrides))
    return from_dict(EnvConfig, OmegaConf.to_container(cfg.env, resolve=True), "env")


def test_standard_yaml_is_the_dataclass_default():
    assert compose_env() == EnvConfig()


@pytest.mark.parametrize("name", sorted(p.stem for p in (CONF / "env").glob("*.yaml")))
def test_every_env_config_composes_and_builds(name):
    cfg = compose_env(f"env={name}")
    env = LidarNavEnv(1, cfg, seed=0)
    assert env.reset()["lidar", "ranges"].shape == (1, cfg.lidar.num_beams)
    env.close()


def test_long_range_overrides_only_the_distance():
    cfg = compose_env("env=long_range")
    assert cfg.scenario.min_start_goal_distance == 6.0
    assert to_dict(cfg)["robot"] == to_dict(EnvConfig())["robot"]


def test_bad_override_fails_by_name():
    with pytest.raises(ConfigError, match="num_beam"):
        compose_env("+env.lidar.num_beam=90")
    with pytest.raises(ConfigError, match="lidar.num_beams"):
        compose_env("env.lidar.num_beams=190")
