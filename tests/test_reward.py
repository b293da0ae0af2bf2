import numpy as np
import pytest
import torch

from hmrl.reward import RewardConfig, navigation_reward, proximity_penalty


def test_proximity_penalty_eq5_including_boundary():
    x = torch.tensor([0.0, 0.4, 0.999, 1.0, 3.0])
    torch.testing.assert_close(proximity_penalty(x), torch.tensor([1.0, 0.6, 0.001, 0.0, 0.0]))


def test_reward_cases_hand_computed():
    vel = np.array([[0.8, -0.3], [0.5, 0.5], [1.0, 0.0], [0.2, 0.1]])
    l_min = np.array([0.5, 2.0, 0.1, 0.3])
    success = np.array([False, False, True, True])
    collision = np.array([False, False, False, True])
    r = navigation_reward(vel, l_min, success, collision)
    # 1/2 (0.8 - 0.3 - 0.5) = 0 ; 1/2 (0.5 - 0.5 - 0) = 0 ; goal ; goal wins over collision
    np.testing.assert_allclose(r, [0.0, 0.0, 100.0, 100.0])
    r = navigation_reward(vel[:2], np.array([0.9, 1.0]), success[:2], np.array([False, True]))
    np.testing.assert_allclose(r, [0.5 * (0.8 - 0.3 - 0.1), -100.0])


def test_reward_constants_from_config():
    cfg = RewardConfig(goal_reward=10.0, collision_reward=-5.0, proximity_range=2.0)
    r = navigation_reward(torch.tensor([[0.0, 0.0]] * 3), torch.tensor([1.0, 1.0, 1.0]),
                          torch.tensor([True, False, False]), torch.tensor([False, True, False]),
                          cfg)
    torch.testing.assert_close(r, torch.tensor([10.0, -5.0, -0.5]))
    with pytest.raises(ValueError, match="proximity_range"):
        RewardConfig(proximity_range=0.0)


def test_progress_reward_hand_computed_and_not_finite_is_zero():
    from hmrl.reward import progress_reward

    before = np.array([5.0, 5.0, 2.0, np.inf, 3.0])
    after = np.array([4.9, 5.2, 2.0, 4.0, np.inf])
    # 5 x 0.1 towards, 5 x 0.2 away, still, and no path before / after
    np.testing.assert_allclose(progress_reward(before, after, 5.0), [0.5, -1.0, 0.0, 0.0, 0.0])
    t = progress_reward(torch.tensor([1.0, 1.0]), torch.tensor([0.75, torch.inf]), 2.0)
    torch.testing.assert_close(t, torch.tensor([0.5, 0.0]))


def test_progress_is_added_to_the_non_terminal_case_only():
    vel = np.array([[1.0, 0.0]] * 3)
    r = navigation_reward(vel, np.full(3, 2.0), np.array([False, True, False]),
                          np.array([False, False, True]), progress=np.array([0.3, 0.3, 0.3]))
    np.testing.assert_allclose(r, [0.5 + 0.3, 100.0, -100.0])


@pytest.mark.parametrize("bad,match", [
    (dict(progress_weight=-1.0), "progress_weight"),
    (dict(progress_weight=float("nan")), "progress_weight"),
    (dict(progress_distance="geodesic"), "progress_distance"),
    (dict(progress_clearance=0.0), "progress_clearance"),
])
def test_progress_settings_are_checked_by_name(bad, match):
    with pytest.raises(ValueError, match=match):
        RewardConfig(**bad)
