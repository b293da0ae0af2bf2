import numpy as np
import pytest

from hmrl.envs import EnvConfig, ProceduralArena
from hmrl.envs.config import TerminationConfig
from hmrl.evaluation import EvaluationScenarios, evaluate
from hmrl.policies import ConstantPolicy


def test_driving_straight_collides_every_time():
    # full speed ahead: in a walled arena every episode ends in a collision, none is stuck
    result = evaluate(ConstantPolicy((1.0, 0.0)), epochs=2, episodes_per_epoch=6, num_robots=4)
    assert [e["collisions"] for e in result.epochs] == [6, 6]
    assert result.summary["success_rate"] == 0.0
    assert result.summary["local_optimum_episodes"] == 0
    assert [ep["episode"] for ep in result.episodes] == list(range(12))
    # -100 at the wall, at most +0.5 per step of the drive before it
    assert all(-100 <= ep["return"] < -100 + 0.5 * ep["steps"] for ep in result.episodes)
    assert all(ep["path_length"] > 0 for ep in result.episodes)


def test_turning_in_place_times_out_stuck():
    cfg = EnvConfig(termination=TerminationConfig(max_steps=60))
    result = evaluate(ConstantPolicy((-1.0, 1.0)), cfg, epochs=1, episodes_per_epoch=5,
                      num_robots=5)
    assert result.epochs[0]["timeouts"] == 5 and result.epochs[0]["local_optima"] == 5
    assert all(ep["steps"] == 60 for ep in result.episodes)
    # turning in place: v = 0, so the noisy executed v drifts only a little
    assert all(ep["path_length"] < 0.5 for ep in result.episodes)


def test_scenarios_do_not_depend_on_robot_count():
    a = EvaluationScenarios(ProceduralArena())
    first = [a.sample(None) for _ in range(3)]
    again = EvaluationScenarios(ProceduralArena())
    assert [s.index for s in first] == [0, 1, 2]
    for s, t in zip(first, [again.sample(np.random.default_rng(99)) for _ in range(3)],
                    strict=True):
        np.testing.assert_array_equal(s.arena.boxes, t.arena.boxes)
        assert s.start == t.start and s.goal == t.goal
    # a training stream with the same small integer seed draws other scenarios
    train = ProceduralArena().sample(np.random.default_rng(np.random.SeedSequence(0).spawn(1)[0]))
    assert train.start != first[0].start


def test_results_are_written(tmp_path):
    result = evaluate(ConstantPolicy((1.0, 0.0)), epochs=1, episodes_per_epoch=3, num_robots=3)
    out = result.write(tmp_path)
    assert (out / "episodes.csv").read_text().count("\n") == 4
    assert "success_rate" in (out / "summary.json").read_text()


@pytest.mark.parametrize("robots", [1, 7])
def test_outcomes_same_for_any_robot_count_without_noise(robots):
    from hmrl.envs.config import NoiseConfig

    cfg = EnvConfig(noise=NoiseConfig(0, 0, 0, 0))
    result = evaluate(ConstantPolicy((0.6, 0.0)), cfg, epochs=1, episodes_per_epoch=7,
                      num_robots=robots)
    steps = [ep["steps"] for ep in result.episodes]
    reference = evaluate(ConstantPolicy((0.6, 0.0)), cfg, epochs=1, episodes_per_epoch=7,
                         num_robots=3)
    assert steps == [ep["steps"] for ep in reference.episodes]


def test_first_scenario_shifts_the_scenario_range():
    # noise-free and one robot: an episode depends on its scenario alone
    from hmrl.envs.config import NoiseConfig

    cfg = EnvConfig(noise=NoiseConfig(range_std=0.0, action_std=0.0),
                    termination=TerminationConfig(max_steps=30))
    policy = ConstantPolicy((0.5, 0.3))
    whole = evaluate(policy, cfg, epochs=1, episodes_per_epoch=5, num_robots=1)
    tail = evaluate(policy, cfg, epochs=1, episodes_per_epoch=3, num_robots=1, first_scenario=2)
    assert [ep["episode"] for ep in tail.episodes] == [0, 1, 2]
    keys = ("outcome", "steps", "return", "path_length")
    assert [[ep[k] for k in keys] for ep in tail.episodes] == \
        [[ep[k] for k in keys] for ep in whole.episodes[2:]]
    assert [ep["return"] for ep in tail.episodes] != [ep["return"] for ep in whole.episodes[:3]]


def test_evaluation_runs_with_the_configured_torch_threads(tmp_path, monkeypatch):
    """hmrl-eval fixes torch's thread count (outcomes depend on it) and restores it after."""
    import torch

    import hmrl.evaluation
    from hmrl.evaluation import EvaluationResult
    from hmrl.experiment import compose, evaluate_run

    seen = []

    def fake(*args, **kwargs):
        seen.append(torch.get_num_threads())
        row = {"episode": 0, "epoch": 0, "outcome": "success", "stuck": False, "steps": 1,
               "return": 1.0, "path_length": 0.1}
        return EvaluationResult([row], [{"epoch": 0, "success_rate": 1.0}])

    monkeypatch.setattr(hmrl.evaluation, "evaluate", fake)
    before = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        cfg = compose(["eval.scripted=gap_follower", "eval.torch_threads=1"],
                      config_name="eval")
        evaluate_run(cfg, tmp_path)
        assert seen == [1] and torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(before)


def test_finished_episodes_are_kept_while_an_evaluation_runs(tmp_path, monkeypatch):
    """A killed hmrl-eval keeps the episodes it finished (episodes.partial.jsonl)."""
    import json

    import hmrl.evaluation
    from hmrl.experiment import PARTIAL_EPISODES, compose, evaluate_run

    real = hmrl.evaluation.evaluate
    seen = []

    def interrupted(*args, on_episode=None, **kwargs):
        def spy(row):
            on_episode(row)
            seen.append(row)
            if len(seen) == 3:
                raise KeyboardInterrupt  # Ctrl-C after the third episode
        return real(*args, on_episode=spy, **kwargs)

    monkeypatch.setattr(hmrl.evaluation, "evaluate", interrupted)
    cfg = compose(["eval.scripted=gap_follower", "eval.epochs=1", "eval.episodes_per_epoch=6",
                   "eval.num_robots=2", "env.termination.max_steps=30"], config_name="eval")
    with pytest.raises(KeyboardInterrupt):
        evaluate_run(cfg, tmp_path)
    kept = [json.loads(x) for x in (tmp_path / PARTIAL_EPISODES).read_text().splitlines()]
    assert kept == seen and len(kept) == 3
    assert (tmp_path / "eval_config.json").exists() and not (tmp_path / "summary.json").exists()
    monkeypatch.setattr(hmrl.evaluation, "evaluate", real)
    evaluate_run(cfg, tmp_path)  # a complete rerun: the final files, no partial one
    assert (tmp_path / "summary.json").exists() and not (tmp_path / PARTIAL_EPISODES).exists()


def test_episode_noise_pairs_episodes_for_any_robot_count():
    # with env noise on: noise.stream=episode makes every episode depend on its scenario and
    # the seed alone, so the rows match whatever the robot count (the shared stream does not)
    from hmrl.envs.config import NoiseConfig

    keys = ("outcome", "steps", "return", "path_length")
    policy = ConstantPolicy((0.6, 0.2))

    def rows(stream, robots, seed=0):
        cfg = EnvConfig(noise=NoiseConfig(stream=stream),
                        termination=TerminationConfig(max_steps=60))
        result = evaluate(policy, cfg, epochs=1, episodes_per_epoch=6, num_robots=robots,
                          seed=seed)
        return [[ep[k] for k in keys] for ep in result.episodes]

    assert rows("episode", 1) == rows("episode", 4)
    assert rows("shared", 1) != rows("shared", 4)
    assert rows("episode", 4) != rows("episode", 4, seed=1)
