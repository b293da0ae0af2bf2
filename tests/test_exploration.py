import torch
from tensordict import TensorDict
from torchrl.data import Bounded

from hmrl.training import AlgoConfig, make_exploration_policy
from hmrl.training.exploration import ForcedTurnNearObstacles


def td(sectors, action, is_init=False):
    n = len(sectors)
    return TensorDict({"nav": {"sectors": torch.tensor(sectors).repeat_interleave(20, 0)
                               .reshape(n, 20)},
                       "action": torch.tensor(action),
                       "is_init": torch.full((n, 1), is_init)}, [n])


def test_forced_turn_only_near_obstacles_and_holds_for_a_bout():
    torch.manual_seed(0)
    module = ForcedTurnNearObstacles(distance=0.6, probability=1.0)
    out = module(td([[0.5], [3.0]], [[0.3, 0.2], [0.3, 0.2]]))
    assert out["action"][0, 0] == -1.0  # near: v = 0, random turn
    torch.testing.assert_close(out["action"][1], torch.tensor([0.3, 0.2]))  # far: untouched
    turn = out["action"][0, 1].clone()
    for _ in range(6):  # the bout holds the same turn even once the obstacle is far
        out = module(td([[3.0], [3.0]], [[0.3, 0.2], [0.3, 0.2]]))
        torch.testing.assert_close(out["action"][0], torch.stack((torch.tensor(-1.0), turn)))


def test_forced_turn_bout_ends_with_the_episode_and_the_stack_says_when():
    import pytest

    from hmrl.stack import build_stack

    torch.manual_seed(0)
    module = ForcedTurnNearObstacles(distance=0.6, probability=1.0)
    module(td([[0.5]], [[0.3, 0.2]]))
    assert int(module._left[0]) > 0
    out = module(td([[3.0]], [[0.3, 0.2]], is_init=True))  # a new episode: no bout
    torch.testing.assert_close(out["action"][0], torch.tensor([0.3, 0.2]))
    assert "_left" in module.state_dict()  # run state in buffers
    with pytest.raises(KeyError, match="InitTracker"):
        ForcedTurnNearObstacles()(TensorDict({"nav": {"sectors": torch.ones(1, 20)},
                                              "action": torch.zeros(1, 2)}, [1]))
    stack = build_stack(2, seed=0)  # every hmrl stack provides the flag
    first = stack.env.reset()
    assert first["is_init"].all()
    first["action"] = torch.zeros(2, 2)
    assert not stack.env.step(first)["next", "is_init"].any()
    stack.close()


def test_exploration_noise_anneals_and_stays_in_bounds():
    from hmrl.models import make_actor

    spec = Bounded(-1.0, 1.0, shape=(2,))
    algo = AlgoConfig(sigma_init=1.0, sigma_end=0.1, sigma_anneal_frames=100)
    policy, noise = make_exploration_policy(make_actor(spec, widths=(8, 8)), spec, algo)
    out = policy(TensorDict({"observation": torch.rand(256, 24)}, [256]))
    assert out["action"].abs().max() <= 1.0
    noise.step(50)
    assert abs(float(noise.sigma) - 0.55) < 1e-5
    noise.step(100)
    assert abs(float(noise.sigma) - 0.1) < 1e-6
