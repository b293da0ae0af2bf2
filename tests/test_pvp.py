"""The PVP-style baseline: proxy labels, its critic loss, the human buffer and a tiny run."""

import csv

import pytest
import torch
from tensordict import TensorDict
from torchrl.data import Bounded
from torchrl.objectives import SoftUpdate

from hmrl.config import ConfigError
from hmrl.training.config import AlgoConfig, ModelConfig
from hmrl.training.pvp import ProxyValueTD3Loss, proxy_labels, proxy_value_loss
from hmrl.training.td3 import TwinCriticTD3Loss, make_td3, td3_update

from .test_training import TINY, compose_run

SPEC = Bounded(-1.0, 1.0, shape=(2,))
SMALL = ModelConfig(actor_widths=(16, 16), critic_widths=(16, 16))


def _batch(active: list[bool], seed: int = 0) -> TensorDict:
    g = torch.Generator().manual_seed(seed)
    n = len(active)
    return TensorDict({
        "observation": torch.rand(n, 24, generator=g),
        "action": torch.rand(n, 2, generator=g) * 2 - 1,
        "machine": {"action": torch.rand(n, 2, generator=g) * 2 - 1},
        "human": {"action": torch.rand(n, 2, generator=g) * 2 - 1,
                  "active": torch.tensor(active)[:, None]},
        "next": {"observation": torch.rand(n, 24, generator=g),
                 "reward": torch.rand(n, 1, generator=g) * 10,
                 "done": torch.zeros(n, 1, dtype=torch.bool),
                 "terminated": torch.zeros(n, 1, dtype=torch.bool),
                 "truncated": torch.zeros(n, 1, dtype=torch.bool)},
    }, [n])


def test_proxy_labels_pair_each_takeover_with_the_overridden_action():
    batch = _batch([False, True, False, True])
    states, actions, labels = proxy_labels(batch, proxy_value=2.0)
    assert states.shape == (4, 24) and actions.shape == (4, 2)
    assert labels.tolist() == [2.0, 2.0, -2.0, -2.0]
    torch.testing.assert_close(states, batch["observation"][[1, 3, 1, 3]])
    torch.testing.assert_close(actions[:2], batch["human", "action"][[1, 3]])
    torch.testing.assert_close(actions[2:], batch["machine", "action"][[1, 3]])
    empty = proxy_labels(_batch([False, False]))
    assert [t.shape[0] for t in empty] == [0, 0, 0]
    with pytest.raises(KeyError, match="human"):
        proxy_labels(batch.exclude(("human", "active")))


def test_proxy_value_loss_by_hand():
    q = torch.tensor([[0.5, -1.0], [1.0, 0.0]])  # 2 critics x (Q(s, a_h), Q(s, a_m))
    labels = torch.tensor([1.0, -1.0])
    # critic 0: ((0.5 - 1)^2 + 0) / 2 = 0.125; critic 1: (0 + 1) / 2 = 0.5
    assert float(proxy_value_loss(q, labels)) == pytest.approx(0.625)
    assert float(proxy_value_loss(torch.zeros(2, 0), torch.zeros(0))) == 0.0


def test_pvp_loss_is_reward_free_td_plus_the_proxy_term():
    algo = AlgoConfig(objective="pvp", reward_scale=0.0)
    td3 = make_td3(SPEC, SMALL, algo)
    loss = td3.loss
    assert isinstance(loss, ProxyValueTD3Loss)
    plain = TwinCriticTD3Loss(td3.actor, td3.critic, action_spec=SPEC, num_qvalue_nets=2,
                              delay_actor=True, delay_qvalue=True, reward_scale=0.0,
                              loss_function="l2")
    plain.make_value_estimator(gamma=algo.gamma)
    SoftUpdate(plain, tau=algo.tau)
    SoftUpdate(plain, tau=algo.tau)
    plain.load_state_dict(loss.state_dict())
    batch = _batch([False, True, True, False, True])
    torch.manual_seed(3)
    total, meta = loss.value_loss(batch)
    torch.manual_seed(3)  # the same target smoothing noise
    td_only, _ = plain.value_loss(batch)
    torch.testing.assert_close(meta["loss_td"], td_only.detach())
    torch.testing.assert_close(total.detach(), td_only.detach() + meta["loss_proxy"])
    assert meta["human_rows"] == 3
    # the env reward does not enter: a batch with other rewards has the same loss
    other = batch.clone()
    other["next", "reward"] = -other["next", "reward"]
    torch.manual_seed(3)
    torch.testing.assert_close(loss.value_loss(other)[0], total)


def test_pvp_updates_learn_the_proxy_values_on_takeovers():
    # a high critic rate: 100 updates reach what 300 at 3e-3 did (q ~ +0.8 / -0.8), in a third
    # of the time
    algo = AlgoConfig(objective="pvp", reward_scale=0.0, lr_critic=1e-2, gamma=0.5)
    torch.manual_seed(0)
    td3 = make_td3(SPEC, SMALL, algo)
    batch = _batch([True] * 16 + [False] * 16)
    for _ in range(100):
        td3_update(td3, batch, policy_delay=2)
    params = td3.loss._flat("qvalue_network_params")
    from hmrl.models.networks import tfc_q_value

    states, actions, _ = proxy_labels(batch)
    q = tfc_q_value(states, actions, params).detach().squeeze(-1).mean(0)
    # the human's actions valued near +1, the overridden machine actions near -1
    assert float(q[:16].mean()) > 0.5 and float(q[16:].mean()) < -0.5


def test_pvp_config_needs_an_operator_and_valid_settings():
    with pytest.raises(ConfigError, match="pvp"):
        compose_run("algo=pvp")
    with pytest.raises(ConfigError, match="imitation_weight"):  # nobody to imitate
        compose_run("algo.imitation_weight=0.4")
    with pytest.raises(ConfigError, match="human_batch_share"):
        compose_run("experiment=pvp", "algo.human_batch_share=1")
    with pytest.raises(ConfigError, match="objective"):
        compose_run("algo.objective=haco")
    cfg = compose_run("experiment=pvp")
    assert (cfg.algo.objective, cfg.algo.reward_scale, cfg.fusion.w_m) == ("pvp", 0.0, 0.0)


def test_tiny_pvp_run_keeps_takeovers_in_the_human_buffer_and_resumes(tmp_path):
    from hmrl.training import train
    from hmrl.training.checkpoint import load_checkpoint
    from hmrl.training.loop import _Run

    args = [*TINY, "experiment=pvp", "human=oracle", "human.simulated.bout_probability=0.3",
            "train.save_buffer=true", "train.torch_threads=1", "train.total_frames=200"]
    train(compose_run(*args), tmp_path)
    train(compose_run(*args[:-1], "train.total_frames=400", "resume=true"), tmp_path)
    rows = list(csv.DictReader(open(tmp_path / "metrics.csv", newline="")))
    assert any(r["loss_proxy"] not in ("", "nan") for r in rows)
    run = _Run(compose_run(*args[:-1], "train.total_frames=400", "resume=true"), tmp_path)
    run.load(tmp_path / "checkpoints" / "last.pt")
    human, everything = run.learner.human_buffer[:], run.learner.buffer[:]
    assert len(everything) == 400
    assert len(human) == int(everything["human", "active"].sum()) > 0
    assert bool(human["human", "active"].all())
    torch.testing.assert_close(human["action"], human["human", "action"])  # takeover: a = a_h
    batch = run.learner.sample()
    assert batch.shape == (16,) and int(batch["human", "active"].sum()) >= 8
    assert load_checkpoint(tmp_path / "checkpoints" / "last.pt")["counters"]["human_steps"] \
        == len(human)
