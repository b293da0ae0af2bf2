"""n-step TD targets (algo.n_steps): hand-computed windows, batches carried over, the loss."""

import io

import pytest
import torch
from tensordict import TensorDict

from hmrl.config import ConfigError
from hmrl.training.config import AlgoConfig, ModelConfig
from hmrl.training.learner import Learner
from hmrl.training.nstep import STEPS_KEY, NStepWindow, n_step_returns
from tests.test_training import TINY, compose_run


def _flags(t, terminal=(), timeout=()):
    terminated = torch.zeros(1, t, dtype=torch.bool)
    truncated = torch.zeros(1, t, dtype=torch.bool)
    terminated[0, list(terminal)] = True
    truncated[0, list(timeout)] = True
    return terminated, terminated | truncated


def test_windows_by_hand_stop_at_a_termination():
    reward = torch.tensor([[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]])
    next_obs = torch.arange(1.0, 7.0).view(1, 6, 1)  # s_{t+1} = t + 1
    terminated, done = _flags(6, terminal=[3])
    total, steps, terminal, ended, last = n_step_returns(reward, terminated, done, next_obs,
                                                         0.5, 3)
    # t=0: 1 + .5*2 + .25*3; t=1: 2 + .5*3 + .25*4 ends in the termination at step 3;
    # t=2: 3 + .5*4 (window cut at the termination); t=3: 4
    assert total.tolist() == [[2.75, 4.5, 5.0, 4.0]]
    assert steps.tolist() == [[3, 3, 2, 1]]
    assert terminal.tolist() == [[False, True, True, True]]
    assert ended.tolist() == [[False, True, True, True]]
    assert last[..., 0].tolist() == [[3.0, 4.0, 4.0, 4.0]]


def test_a_timeout_ends_the_window_but_is_not_terminal():
    reward = torch.tensor([[1.0, 2.0, 3.0, 4.0]])
    next_obs = torch.arange(1.0, 5.0).view(1, 4, 1)
    terminated, done = _flags(4, timeout=[1])
    total, steps, terminal, ended, last = n_step_returns(reward, terminated, done, next_obs,
                                                         0.5, 3)
    # t=0: 1 + .5*2, ends in the timeout (bootstraps from s_2); t=1: 2 alone; t=2 (a new
    # episode): 3 + .5*4
    assert total.tolist() == [[2.0, 2.0]]
    assert steps.tolist() == [[2, 1]]
    assert terminal.tolist() == [[False, False]] and ended.tolist() == [[True, True]]
    assert last[..., 0].tolist() == [[2.0, 2.0]]
    with pytest.raises(ValueError, match="at least"):
        n_step_returns(reward[:, :2], terminated[:, :2], done[:, :2], next_obs[:, :2], 0.5, 3)


def _batch(n, t, seed):
    g = torch.Generator().manual_seed(seed)
    done = torch.rand(n, t, 1, generator=g) < 0.2
    terminated = done & (torch.rand(n, t, 1, generator=g) < 0.5)
    return TensorDict({
        "observation": torch.rand(n, t, 24, generator=g),
        "action": torch.rand(n, t, 2, generator=g),
        ("next", "observation"): torch.rand(n, t, 24, generator=g),
        ("next", "reward"): torch.randn(n, t, 1, generator=g),
        ("next", "done"): done, ("next", "terminated"): terminated,
        ("next", "truncated"): done & ~terminated,
        "ignored": torch.zeros(n, t, 1)}, batch_size=[n, t])


def test_held_steps_give_the_windows_of_one_long_batch_and_survive_a_checkpoint():
    data = _batch(3, 12, seed=0)
    keys = ("observation", "action")
    whole = NStepWindow(4, 0.9, keys)(data)  # positions 0..8 of each robot
    split = NStepWindow(4, 0.9, keys)
    first = split(data[:, :5])  # 0..1
    # a checkpoint between batches: the held steps go through torch.save / weights_only load
    blob = io.BytesIO()
    torch.save(split.state_dict(), blob)
    blob.seek(0)
    resumed = NStepWindow(4, 0.9, keys)
    resumed.load_state_dict(torch.load(blob, weights_only=True))
    second = resumed(data[:, 5:9])  # 2..5
    third = resumed(data[:, 9:])  # 6..8
    parts = torch.cat([p.reshape(3, -1) for p in (first, second, third)], 1)
    assert parts.batch_size == whole.reshape(3, -1).batch_size == (3, 9)
    assert (parts == whole.reshape(3, -1)).all()
    assert "ignored" not in whole.keys() and STEPS_KEY in whole.keys()
    assert int(whole[STEPS_KEY].max()) <= 4 and int(whole[STEPS_KEY].min()) >= 1
    with pytest.raises(ValueError, match="robots"):
        resumed(data[:2, :4])
    with pytest.raises(ValueError, match=r"\[robots, time\]"):
        resumed(data.reshape(-1))


def test_the_td_target_discounts_by_gamma_to_the_window_length():
    learner = Learner(_spec(), 24, ModelConfig(actor_widths=(16, 16), critic_widths=(16, 16)),
                      AlgoConfig(batch_size=4, init_random_frames=0))
    loss = learner.td3.loss
    batch = _batch(1, 6, seed=1).reshape(-1).exclude("ignored")
    batch.set(STEPS_KEY, torch.full((6, 1), 3, dtype=torch.int64))
    torch.manual_seed(0)
    _, with_steps = loss.value_loss(batch)
    loss.value_estimator.gamma.fill_(0.99 ** 3)
    torch.manual_seed(0)
    _, cubed = loss.value_loss(batch.exclude(STEPS_KEY))
    torch.testing.assert_close(with_steps["target_value"], cubed["target_value"])
    loss.value_estimator.gamma.fill_(0.99)
    torch.manual_seed(0)
    _, one_step = loss.value_loss(batch.exclude(STEPS_KEY))
    alive = ~batch["next", "terminated"].squeeze(-1)
    assert not torch.allclose(one_step["target_value"][alive], cubed["target_value"][alive])


def _spec():
    from torchrl.data import Bounded

    return Bounded(-1.0, 1.0, shape=(2,))


def test_the_learner_stores_n_step_transitions_and_keeps_held_steps_in_its_state():
    algo = AlgoConfig(batch_size=4, init_random_frames=0, n_steps=3)
    learner = Learner(_spec(), 24, ModelConfig(actor_widths=(16, 16), critic_widths=(16, 16)),
                      algo)
    data = _batch(2, 5, seed=2)
    assert learner.observe(data) == 10  # env frames, not stored rows
    assert len(learner.buffer) == 2 * 3  # the last 2 steps of each robot wait for their future
    stored = learner.buffer[:]
    expected = NStepWindow(3, 0.99, ("observation", "action"))(data)
    torch.testing.assert_close(stored["next", "reward"], expected["next", "reward"])
    assert (stored[STEPS_KEY] == expected[STEPS_KEY]).all()
    state = learner.state_dict()
    assert state["n_step"]["batch_size"] == [2, 2]
    learner.observe(_batch(2, 5, seed=3))
    assert len(learner.buffer) == 6 + 10
    metrics = learner.update()
    assert metrics["loss_qvalue"] > 0


def test_n_steps_is_validated_and_off_by_default():
    assert AlgoConfig().n_steps == 1
    with pytest.raises(ValueError, match="n_steps"):
        AlgoConfig(n_steps=0)
    with pytest.raises(ValueError, match="objective=pvp"):
        AlgoConfig(n_steps=3, objective="pvp", reward_scale=0.0)
    with pytest.raises(ValueError, match="n_steps >= 2"):
        NStepWindow(1, 0.99, ())


def test_a_tiny_run_with_n_step_targets_resumes(tmp_path):
    from hmrl.training import train
    from hmrl.training.checkpoint import load_checkpoint

    summary = train(compose_run(*TINY, "algo.n_steps=3"), tmp_path)
    assert summary["frames"] == 400 and summary["updates"] > 0
    held = load_checkpoint(tmp_path / "checkpoints" / "last.pt")["learner"]["n_step"]
    assert held["batch_size"] == [4, 2]  # 4 robots, n - 1 steps each
    summary = train(compose_run(*TINY, "algo.n_steps=3", "train.total_frames=480",
                                "resume=true"), tmp_path)
    assert summary["frames"] == 480
    with pytest.raises(ConfigError, match="n_steps"):
        compose_run(*TINY, "algo.n_steps=0")
