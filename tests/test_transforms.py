import pytest
import torch
from torchrl.envs import Compose, TransformedEnv
from torchrl.envs.utils import check_env_specs

from hmrl.envs import LocalOptimumDetector, nav_observation

from .conftest import fixed_env


def stacked(arena, n=1, window=50):
    base = fixed_env(arena, (0.0, 0.0, 0.0), (20.0, 20.0), num_robots=n)
    return TransformedEnv(base, Compose(nav_observation(), LocalOptimumDetector(window, 0.2)))


def run(env, action, steps, td=None):
    td = env.reset() if td is None else td
    flags = []
    for _ in range(steps):
        td["action"] = torch.tensor(action, dtype=torch.float32).expand(env.batch_size[0], 2)
        td = env.step(td)["next"].clone()
        flags.append(td["info", "stuck"][:, 0])
    return torch.stack(flags, dim=-1), td


def test_turning_in_place_is_stuck_after_the_window(open_arena):
    env = stacked(open_arena)
    assert not env.reset()["info", "stuck"].any()  # applied at reset
    flags, _ = run(env, (-1.0, 1.0), 60)
    assert not flags[0, :49].any()
    assert flags[0, 49:].all()  # 50 steps with zero displacement


def test_driving_is_never_stuck(open_arena):
    flags, _ = run(stacked(open_arena), (1.0, 0.0), 80)
    assert not flags.any()


def test_slow_motion_below_threshold_is_stuck(open_arena):
    # v = 0.03 m/s: 0.15 m over 50 steps < 0.2 m
    a1 = 2 * 0.03 - 1
    flags, _ = run(stacked(open_arena), (a1, 0.0), 55)
    assert flags[0, 49:].all()
    # v = 0.05 m/s: 0.25 m over 50 steps
    flags, _ = run(stacked(open_arena), (2 * 0.05 - 1, 0.0), 55)
    assert not flags.any()


def test_partial_reset_clears_only_that_robot(open_arena):
    env = stacked(open_arena, n=2)
    flags, td = run(env, (-1.0, 1.0), 50)
    assert flags[:, -1].all()
    td.set("_reset", torch.tensor([[True], [False]]))
    td = env.reset(td)
    assert td["info", "stuck"][:, 0].tolist() == [False, True]
    flags, _ = run(env, (-1.0, 1.0), 1, td)
    assert flags[:, 0].tolist() == [False, True]


def test_specs_include_stuck_flag(open_arena):
    env = stacked(open_arena, n=3)
    check_env_specs(env)
    assert env.observation_spec["info", "stuck"].shape == (3, 1)
    assert env.observation_spec["observation"].shape == (3, 24)


def test_detector_rejects_bad_parameters():
    with pytest.raises(ValueError):
        LocalOptimumDetector(window=0)
    with pytest.raises(ValueError):
        LocalOptimumDetector(min_displacement=0.0)


def test_window_state_round_trips_through_state_dict(open_arena):
    # the window is written through numpy views: state_dict must see every write
    env = stacked(open_arena, n=2, window=5)
    _, td = run(env, (-1.0, 1.0), 3)
    state = env.transform.state_dict()
    count = [v for k, v in state.items() if k.endswith("_count")][0]
    assert count.tolist() == [3, 3]
    resumed = stacked(open_arena, n=2, window=5)
    resumed.reset()
    resumed.transform.load_state_dict(state)
    flags_a, _ = run(env, (-1.0, 1.0), 4, td)
    flags_b, _ = run(resumed, (-1.0, 1.0), 4, td.clone())
    assert flags_a.tolist() == flags_b.tolist()
    assert flags_a[0].tolist() == [False, True, True, True]  # stuck once 5 steps are seen
