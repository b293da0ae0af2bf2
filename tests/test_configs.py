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


@pytest.mark.parametrize("name", ["expert_v3", "paper_human_v3", "novice_v3"])
def test_the_v3_presets_compose_on_expert_v3s_driving(name):
    from hmrl.experiment import compose as compose_run

    simulated = compose_run([f"human={name}"]).human.simulated
    assert (simulated.safety_median, simulated.stop_turn) == (5, "away")
    assert (simulated.map_update, simulated.pursuit, simulated.inflation) == (
        "occupancy", "sight", 0.35)
    # the human limits of each preset on top
    limits = {"expert_v3": (2, 0.05, 0.0), "paper_human_v3": (5, 0.1, 0.025),
              "novice_v3": (5, 0.15, 0.0)}
    assert (simulated.reaction_steps, simulated.command_noise,
            simulated.lapse_probability) == limits[name]


@pytest.mark.parametrize("recipe, base, limits", [
    ("hmcdm_paper_human_nstep_30k", "hmcdm_nstep_30k", (5, 0.1, 0.01, 0.8)),
    ("hmcdm_novice_nstep_30k", "hmcdm_nstep_30k", (5, 0.15, 0.0, 0.6)),
    ("hmcdm_paper_human_utd4_ln_mirror_30k", "hmcdm_utd4_ln_mirror_30k", (5, 0.1, 0.01, 0.8))])
def test_the_30k_recipes_with_another_preset_change_only_the_operator(recipe, base, limits):
    from hmrl.experiment import compose as compose_run

    expert = compose_run([f"experiment={base}"])
    other = compose_run([f"experiment={recipe}"])
    simulated = other.human.simulated
    assert (simulated.reaction_steps, simulated.command_noise, simulated.lapse_probability,
            simulated.cruise_speed) == limits
    # the recipe's own operator settings survive the preset override
    assert (simulated.takeover_budget, simulated.danger_distance) == (0.2, 0.7)
    assert to_dict(other.algo) == to_dict(expert.algo)
    assert to_dict(other.train) == to_dict(expert.train)
    assert to_dict(other.env) == to_dict(expert.env)
    assert to_dict(other.model) == to_dict(expert.model)


@pytest.mark.parametrize("recipe, base", [("hmcdm_utd2_30k", "hmcdm_nstep_30k"),
                                          ("basic_drl_utd2_30k", "basic_drl_nstep_30k")])
def test_the_utd2_recipes_change_only_the_update_ratio(recipe, base):
    from hmrl.experiment import compose as compose_run

    new, old = to_dict(compose_run([f"experiment={recipe}"])), to_dict(
        compose_run([f"experiment={base}"]))
    assert new["algo"].pop("utd_ratio") == 2.0 and old["algo"].pop("utd_ratio") == 1.0
    assert (new.pop("name"), old.pop("name")) == (recipe, base)
    assert new == old


@pytest.mark.parametrize("recipe, base", [("hmcdm_utd2_mirror_30k", "hmcdm_utd2_30k"),
                                          ("basic_drl_utd2_mirror_30k", "basic_drl_utd2_30k"),
                                          ("hmcdm_utd4_ln_mirror_30k", "hmcdm_utd4_ln_30k")])
def test_the_mirror_recipes_change_only_the_mirror(recipe, base):
    from hmrl.experiment import compose as compose_run

    new, old = to_dict(compose_run([f"experiment={recipe}"])), to_dict(
        compose_run([f"experiment={base}"]))
    assert new["algo"].pop("mirror_probability") == 0.5
    assert old["algo"].pop("mirror_probability") == 0.0
    assert (new.pop("name"), old.pop("name")) == (recipe, base)
    assert new == old


def test_the_utd4_mirror_reference_differs_from_its_hmcdm_recipe_only_in_the_operator():
    from hmrl.experiment import compose as compose_run

    basic = to_dict(compose_run(["experiment=basic_drl_utd4_ln_mirror_30k"]))
    hmcdm = to_dict(compose_run(["experiment=hmcdm_utd4_ln_mirror_30k"]))
    assert basic["model"] == hmcdm["model"] and basic["model"]["critic_layer_norm"]
    for key in ("utd_ratio", "mirror_probability", "n_steps", "sigma_init", "batch_size"):
        assert basic["algo"][key] == hmcdm["algo"][key], key
    assert basic["human"]["operator"] != hmcdm["human"]["operator"]


def test_long_range_overrides_only_the_distance():
    cfg = compose_env("env=long_range")
    assert cfg.scenario.min_start_goal_distance == 6.0
    assert to_dict(cfg)["robot"] == to_dict(EnvConfig())["robot"]


def test_bad_override_fails_by_name():
    with pytest.raises(ConfigError, match="num_beam"):
        compose_env("+env.lidar.num_beam=90")
    with pytest.raises(ConfigError, match="lidar.num_beams"):
        compose_env("env.lidar.num_beams=190")


@pytest.mark.parametrize(("overrides", "message"), [
    ({"resume": "no"}, "resume must be true or false, got 'no'"),
    ({"train": {"save_buffer": "maybe"}}, "train.save_buffer must be true or false"),
    ({"algo": {"batch_size": 2.5}}, "algo.batch_size must be an integer, got 2.5"),
    ({"algo": {"policy_delay": 1.5}}, "algo.policy_delay must be an integer"),
    ({"seed": "abc"}, "seed must be an integer"),
    ({"eval": {"num_robots": True}}, "eval.num_robots must be an integer, got True"),
    ({"ltp": {"w1": "big"}}, "ltp.w1 must be a number"),
    ({"eval": {"checkpoint": 3}}, "eval.checkpoint must be a string or null"),
])
def test_values_of_the_wrong_type_fail_by_name(overrides, message):
    from hmrl.training.config import RunConfig

    with pytest.raises(ConfigError, match=message.replace(".", r"\.").replace("(", r"\(")):
        from_dict(RunConfig, overrides)


def test_numbers_and_lists_of_the_right_type_pass():
    from hmrl.training.config import RunConfig

    cfg = from_dict(RunConfig, {"ltp": {"w1": 1, "obstacle_clearance": 0.5}, "seed": 3,
                                "eval": {"checkpoint": None}})
    assert cfg.ltp.w1 == 1 and cfg.seed == 3  # an int where a number belongs is a number


def test_list_values_are_checked_item_by_item():
    from hmrl.training.config import RunConfig

    with pytest.raises(ConfigError, match="model.actor_widths must be a list of integers"):
        from_dict(RunConfig, {"model": {"actor_widths": [1.5, 2]}})
    with pytest.raises(ConfigError, match="model.critic_widths must be a list of 2"):
        from_dict(RunConfig, {"model": {"critic_widths": [10]}})


def test_algorithm_2_on_the_families_and_its_control_differ_only_in_the_ltps():
    """ltp_drl_train_mixed continues the whole H-MCDM learner of the same seed on env=mixed
    with hmrl's LTP defaults in the training stack; drl_train_mixed is the same without LTPs."""
    from hmrl.experiment import compose as compose_run

    alg2 = compose_run(["experiment=ltp_drl_train_mixed", "seed=2"])
    control = compose_run(["experiment=drl_train_mixed", "seed=2"])
    tuned = compose_run(["ltp=tuned"]).ltp
    assert alg2.train.init_from == "outputs/hmcdm_retrain/seed2/checkpoints/last.pt"
    assert alg2.env.scenario.family == "mixed" and alg2.fusion.mode == "none"
    assert alg2.ltp == tuned and not control.ltp.enabled
    assert (alg2.train.total_frames, alg2.algo.sigma_init, alg2.algo.init_random_frames) == (
        100_000, 0.1, 0)
    assert to_dict(alg2) | {"ltp": None, "name": None} == to_dict(control) | {
        "ltp": None, "name": None}


def test_the_mixed_100k_recipe_changes_only_the_env_and_the_budget():
    from hmrl.experiment import compose as compose_run

    new = to_dict(compose_run(["experiment=hmcdm_utd4_ln_mirror_mixed_100k"]))
    old = to_dict(compose_run(["experiment=hmcdm_utd4_ln_mirror_30k"]))
    mixed = to_dict(compose_run(["experiment=hmcdm_utd4_ln_mirror_30k", "env=mixed"]))
    assert new["env"] == mixed["env"] != old["env"]
    assert new["env"]["scenario"]["family"] == "mixed"
    assert (new["train"].pop("total_frames"), old["train"].pop("total_frames")) == (100000, 30000)
    assert new["train"].pop("eval_at_frames") == [10000, 30000, 100000]
    old["train"].pop("eval_at_frames")
    for run in (new, old):
        run.pop("env"), run.pop("name")
    assert new == old
