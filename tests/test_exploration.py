import torch
from tensordict import TensorDict
from torchrl.data import Bounded

from hmrl.training import AlgoConfig, make_exploration_policy
from hmrl.training.exploration import ForcedTurnNearObstacles


def td(sectors, action):
    n = len(sectors)
    return TensorDict({"nav": {"sectors": torch.tensor(sectors).repeat_interleave(20, 0)
                               .reshape(n, 20)},
                       "action": torch.tensor(action)}, [n])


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
