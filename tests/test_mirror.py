"""Left-right mirror augmentation: the pure mirror, the env's symmetry that justifies it, and
the replay-buffer transform (algo.mirror_probability)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from hmrl.envs import OBSERVATION_KEYS
from hmrl.geometry import mirror_action, mirror_state
from hmrl.training.config import AlgoConfig
from hmrl.training.mirror import MirrorAugmentation
from hmrl.training.td3 import make_replay_buffer
from tests.conftest import fixed_env, make_arena


def test_mirror_state_by_hand():
    # 3 sectors (right, centre, left), goal 2 m at +0.5 rad (left), last v 0.4 m/s, omega -0.3
    state = torch.tensor([1.0, 2.0, 3.0, 2.0, 0.5, 0.4, -0.3])
    expected = torch.tensor([3.0, 2.0, 1.0, 2.0, -0.5, 0.4, 0.3])
    assert torch.equal(mirror_state(state, num_sectors=3), expected)
    assert np.array_equal(mirror_state(state.numpy(), num_sectors=3), expected.numpy())
    batch = torch.randn(5, 24)
    assert torch.equal(mirror_state(mirror_state(batch)), batch)  # an involution
    assert torch.equal(mirror_action(torch.tensor([[0.2, 0.7]])), torch.tensor([[0.2, -0.7]]))
    assert np.array_equal(mirror_action(np.array([-1.0, 0.0])), np.array([-1.0, -0.0]))


def test_mirror_rejects_other_layouts():
    with pytest.raises(ValueError, match="24 entries, got 25"):
        mirror_state(torch.zeros(2, 25), num_sectors=20)
    with pytest.raises(ValueError, match=r">= 5 entries\), got 4"):
        mirror_state(torch.zeros(4))  # no room for a sector
    with pytest.raises(ValueError, match="got 3 entries"):
        mirror_action(torch.zeros(3))


def _observation(td) -> torch.Tensor:
    return torch.cat([td.get(k) for k in OBSERVATION_KEYS], -1)


def test_the_env_is_symmetric_under_the_mirror():
    """The mirrored arena, start and goal, driven by the mirrored actions, give the mirrored
    observations and the same rewards and flags: what makes a mirrored transition real."""
    boxes = np.array([[2.0, 1.2, 0.3, 0.8, 0.4], [4.5, -0.8, 1.0, 0.2, 0.0]])
    cylinders = np.array([[3.0, -1.5, 0.3]])
    flipped_boxes = boxes * np.array([1, -1, 1, 1, -1])
    flipped_cylinders = cylinders * np.array([1, -1, 1])
    env = fixed_env(make_arena(boxes, cylinders), (0.0, 0.2, 0.3), (6.0, 1.0), latency=1)
    twin = fixed_env(make_arena(flipped_boxes, flipped_cylinders), (0.0, -0.2, -0.3),
                     (6.0, -1.0), latency=1)
    td, td_twin = env.reset(), twin.reset()
    torch.testing.assert_close(_observation(td_twin), mirror_state(_observation(td)),
                               atol=1e-4, rtol=0)
    gen = torch.Generator().manual_seed(0)
    rewards = []
    for _ in range(40):
        action = torch.rand(1, 2, generator=gen) * 2 - 1
        td = env.step(td.set("action", action))["next"]
        td_twin = twin.step(td_twin.set("action", mirror_action(action)))["next"]
        torch.testing.assert_close(_observation(td_twin), mirror_state(_observation(td)),
                                   atol=1e-4, rtol=0)
        torch.testing.assert_close(td_twin["reward"], td["reward"], atol=1e-5, rtol=0)
        assert torch.equal(td_twin["done"], td["done"])
        rewards.append(float(td["reward"]))
        if td["done"].any():
            break
    assert len(set(rewards)) > 5  # the drive saw varied steps, not one repeated reward
    env.close()
    twin.close()


def _batch(rows: int = 64) -> TensorDict:
    gen = torch.Generator().manual_seed(1)
    return TensorDict({
        "observation": torch.rand(rows, 24, generator=gen),
        "action": torch.rand(rows, 2, generator=gen) * 2 - 1,
        "human": {"action": torch.rand(rows, 2, generator=gen) * 2 - 1,
                  "active": torch.rand(rows, 1, generator=gen) < 0.5},
        "next": {"observation": torch.rand(rows, 24, generator=gen),
                 "reward": torch.randn(rows, 1, generator=gen),
                 "done": torch.zeros(rows, 1, dtype=torch.bool),
                 "terminated": torch.zeros(rows, 1, dtype=torch.bool)},
    }, batch_size=[rows])


def test_the_transform_mirrors_whole_rows_together():
    batch = _batch()
    torch.manual_seed(3)
    out = MirrorAugmentation(0.5)(batch.clone())
    flipped = ~torch.isclose(out["observation"], batch["observation"]).all(-1)
    assert 15 < int(flipped.sum()) < 49  # about half of 64 (binomial, 4 std either side)
    for key in ("observation", ("next", "observation")):
        torch.testing.assert_close(out.get(key)[flipped], mirror_state(batch.get(key)[flipped]))
        torch.testing.assert_close(out.get(key)[~flipped], batch.get(key)[~flipped])
    for key in ("action", ("human", "action")):
        torch.testing.assert_close(out.get(key)[flipped], mirror_action(batch.get(key)[flipped]))
        torch.testing.assert_close(out.get(key)[~flipped], batch.get(key)[~flipped])
    for key in (("next", "reward"), ("human", "active"), ("next", "done")):
        assert torch.equal(out.get(key), batch.get(key))
    every = MirrorAugmentation(1.0)(batch.clone())
    torch.testing.assert_close(every["observation"], mirror_state(batch["observation"]))


def _rows_of(sample: torch.Tensor, rows: torch.Tensor) -> bool:
    """Whether every row of ``sample`` is exactly one of ``rows``."""
    return bool((sample[:, None, :] == rows[None, :, :]).all(-1).any(-1).all())


def test_the_buffer_stores_unmirrored_and_samples_mirrored():
    algo = AlgoConfig(mirror_probability=1.0, batch_size=16)
    buffer = make_replay_buffer(algo)
    batch = _batch(16)
    buffer.extend(batch.clone())
    stored = buffer.storage[:16]
    torch.testing.assert_close(stored["observation"], batch["observation"])
    sample = buffer.sample()
    # every sampled row is the mirror of a stored one
    assert _rows_of(sample["observation"], mirror_state(batch["observation"]))
    assert not _rows_of(sample["observation"], batch["observation"])
    plain = make_replay_buffer(AlgoConfig(batch_size=16))
    plain.extend(batch.clone())
    assert _rows_of(plain.sample()["observation"], batch["observation"])


@pytest.mark.parametrize("value", [-0.1, 1.5, math.nan])
def test_mirror_probability_is_checked(value):
    with pytest.raises(ValueError, match="mirror_probability"):
        AlgoConfig(mirror_probability=value)


def test_the_transform_refuses_bad_batches():
    with pytest.raises(KeyError, match="no 'observation'"):
        MirrorAugmentation(0.5)(TensorDict({"action": torch.zeros(3, 2)}, batch_size=[3]))
    with pytest.raises(ValueError, match="probability"):
        MirrorAugmentation(0.0)


@pytest.mark.parametrize("objective", ["td3", "pvp"])
def test_the_learner_trains_on_mirrored_samples(objective):
    """Both of the learner's buffers (PVP keeps a second one for the human rows) sample
    mirrored rows, and an update runs on them."""
    from torchrl.data import Bounded

    from hmrl.training.config import ModelConfig
    from hmrl.training.learner import Learner

    extra = {"reward_scale": 0.0} if objective == "pvp" else {}
    algo = AlgoConfig(mirror_probability=1.0, batch_size=8, init_random_frames=0,
                      objective=objective, **extra)
    learner = Learner(Bounded(-1.0, 1.0, shape=(2,)), 24, ModelConfig((16, 16), (16, 16)), algo)
    batch = _batch(32)
    batch["w_m"] = torch.full((32, 1), 0.5)
    batch["machine"] = TensorDict({"action": torch.zeros(32, 2)}, [32])
    batch["next", "truncated"] = torch.zeros(32, 1, dtype=torch.bool)
    learner.observe(batch.clone())
    mirrored = mirror_state(batch["observation"])
    buffers = [learner.buffer] + ([learner.human_buffer] if objective == "pvp" else [])
    for buffer in buffers:
        sample = buffer.sample(8) if objective == "pvp" else buffer.sample()
        assert _rows_of(sample["observation"], mirrored)
    metrics = learner.update()
    assert math.isfinite(metrics["loss_qvalue"])
