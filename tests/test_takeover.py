"""The takeover cost (algo.takeover_cost): hand-built trajectories, the held step, the learner."""

import pytest
import torch

from hmrl.config import ConfigError
from hmrl.training.config import AlgoConfig, ModelConfig
from hmrl.training.learner import Learner
from hmrl.training.nstep import NStepWindow
from hmrl.training.takeover import charge_takeovers, takeover_starts
from tests.test_nstep import _batch, _spec
from tests.test_training import TINY, compose_run


def test_a_takeover_charges_the_machine_step_before_it_within_one_episode():
    active = torch.tensor([[0, 0, 1, 1, 0, 1, 0, 1]], dtype=torch.bool)
    done = torch.tensor([[0, 0, 0, 0, 0, 0, 1, 0]], dtype=torch.bool)
    # step 1 -> 2: a takeover; 2 -> 3 the operator goes on (no charge); 4 -> 5 a new one;
    # 6 ends the episode, so the operator driving step 7 (a new episode) charges nothing
    assert takeover_starts(active, done).tolist() == [[False, True, False, False, True,
                                                       False, False]]
    reward = torch.arange(8.0).view(1, 8)
    charged = charge_takeovers(reward, active, done, 10.0)
    assert charged.tolist() == [[0.0, -9.0, 2.0, 3.0, -6.0, 5.0, 6.0]]
    assert reward.tolist() == [list(map(float, range(8)))]  # the input is not changed
    with pytest.raises(ValueError, match=">= 0"):
        charge_takeovers(reward, active, done, -1.0)
    with pytest.raises(ValueError, match="robots, time"):
        takeover_starts(active[0], done[0])


def _with_operator(data, seed):
    g = torch.Generator().manual_seed(seed)
    data.set(("human", "active"), torch.rand(*data.batch_size, 1, generator=g) < 0.4)
    return data


def test_the_window_holds_one_step_more_and_gives_the_windows_of_one_long_batch():
    data = _with_operator(_batch(3, 12, seed=4), seed=5)
    keys = ("observation", "action", ("human", "active"))

    def charge(d):
        return charge_takeovers(d["next", "reward"].squeeze(-1), d["human", "active"].squeeze(-1),
                                d["next", "done"].squeeze(-1), 10.0)

    whole = NStepWindow(3, 0.9, keys, charge)(data)  # t = 0..8: step 11's successor unknown
    split = NStepWindow(3, 0.9, keys, charge)
    parts = [split(data[:, :5]), split(data[:, 5:9]), split(data[:, 9:])]
    assert [p.numel() for p in parts] == [3 * 2, 3 * 4, 3 * 3]
    joined = torch.cat([p.reshape(3, -1) for p in parts], 1)
    assert (joined == whole.reshape(3, -1)).all()
    # against the plain windows of the same batch on the charged reward, by hand
    plain = data[:, :-1].clone()
    plain.set(("next", "reward"), charge(data)[..., None])
    expected = NStepWindow(3, 0.9, keys)(torch.cat((plain, data[:, -1:]), 1))
    torch.testing.assert_close(whole.reshape(3, -1)["next", "reward"],
                               expected.reshape(3, -1)["next", "reward"][:, :9])
    uncharged = NStepWindow(3, 0.9, keys)(data).reshape(3, -1)[:, :9]
    changed = whole.reshape(3, -1)["next", "reward"] != uncharged["next", "reward"]
    assert changed.any() and not changed.all()  # the cost changed some windows, not all
    # one-step transitions with the charged reward
    one = NStepWindow(1, 0.9, keys, charge)(data)
    torch.testing.assert_close(one.reshape(3, -1)["next", "reward"].squeeze(-1), charge(data))


def test_the_learner_stores_charged_rewards_and_needs_an_operator():
    algo = AlgoConfig(batch_size=4, init_random_frames=0, takeover_cost=5.0)
    model = ModelConfig(actor_widths=(16, 16), critic_widths=(16, 16))
    learner = Learner(_spec(), 24, model, algo)
    data = _with_operator(_batch(2, 6, seed=6), seed=7)
    assert learner.observe(data) == 12
    assert len(learner.buffer) == 2 * 5  # each robot's last step waits for its successor
    stored = learner.buffer[:]["next", "reward"].reshape(2, 5)
    expected = charge_takeovers(data["next", "reward"].squeeze(-1),
                                data["human", "active"].squeeze(-1),
                                data["next", "done"].squeeze(-1), 5.0)
    torch.testing.assert_close(stored, expected)
    assert (stored != data["next", "reward"].squeeze(-1)[:, :5]).any()
    assert learner.update()["loss_qvalue"] > 0
    with pytest.raises(KeyError, match="takeover_cost"):
        Learner(_spec(), 24, model, algo).observe(_batch(2, 6, seed=6))


def test_the_takeover_cost_is_validated_and_off_by_default():
    assert AlgoConfig().takeover_cost == 0
    with pytest.raises(ValueError, match="takeover_cost"):
        AlgoConfig(takeover_cost=-1.0)
    with pytest.raises(ValueError, match="objective=pvp"):
        AlgoConfig(takeover_cost=1.0, objective="pvp", reward_scale=0.0)
    with pytest.raises(ConfigError, match="takeover_cost"):
        compose_run(*TINY, "algo.takeover_cost=nan")


def test_a_tiny_hmcdm_run_with_a_takeover_cost_holds_one_step_and_resumes(tmp_path):
    from hmrl.training import train
    from hmrl.training.checkpoint import load_checkpoint
    from hmrl.training.loop import _Run

    args = [*TINY, "experiment=hmcdm", "human=oracle", "human.simulated.bout_probability=0.3",
            "algo.takeover_cost=5", "train.save_buffer=true", "train.torch_threads=1",
            "train.total_frames=200"]
    summary = train(compose_run(*args), tmp_path)
    assert summary["frames"] == 200 and summary["updates"] > 0
    held = load_checkpoint(tmp_path / "checkpoints" / "last.pt")["learner"]["n_step"]
    robots = held["batch_size"][0]
    assert held["batch_size"] == [robots, 1]  # one-step targets, one step waiting
    train(compose_run(*args[:-1], "train.total_frames=400", "resume=true"), tmp_path)
    run = _Run(compose_run(*args[:-1], "train.total_frames=400", "resume=true"), tmp_path)
    run.load(tmp_path / "checkpoints" / "last.pt")
    stored = run.learner.buffer[:]
    assert len(stored) == 400 - robots
    assert int(stored["human", "active"].sum()) > 0
