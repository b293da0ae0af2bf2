"""Intervention on the policy's own doubt: the twin critics' signal, the module that writes it
and the operator's rule."""

import csv

import pytest
import torch
from tensordict import TensorDict
from torchrl.data import Bounded

from hmrl.config import ConfigError
from hmrl.human import SimulatedOperator, SimulatedOperatorConfig
from hmrl.models.networks import tfc_q_value
from hmrl.training.config import AlgoConfig, ModelConfig
from hmrl.training.doubt import DOUBT_KEY, CriticDoubt, critic_doubt
from hmrl.training.td3 import make_td3

from .conftest import make_arena
from .test_hmcdm import hmcdm_env
from .test_training import TINY, compose_run


def test_critic_doubt_by_hand():
    q = torch.tensor([[1.0, 5.0, -2.0], [3.0, 2.0, -2.0]])  # Q1 and Q2 of three actions
    assert critic_doubt(q).tolist() == [2.0, 3.0, 0.0]
    assert critic_doubt(q, "low_q").tolist() == [-1.0, -2.0, 2.0]
    with pytest.raises(ValueError, match="signal"):
        critic_doubt(q, "variance")
    with pytest.raises(ValueError, match=r"\[2, \.\.\.\]"):
        critic_doubt(q[:1])


def test_critic_doubt_module_writes_the_learners_twin_critic_gap():
    td3 = make_td3(Bounded(-1.0, 1.0, shape=(2,)), ModelConfig((16, 16), (16, 16)), AlgoConfig())
    td = TensorDict({"observation": torch.rand(5, 24), "action": torch.rand(5, 2) * 2 - 1}, [5])
    out = CriticDoubt(td3.loss)(td)
    q = tfc_q_value(td["observation"], td["action"], td3.loss._flat("qvalue_network_params"))
    torch.testing.assert_close(out[DOUBT_KEY], (q[0] - q[1]).abs().detach())
    assert out[DOUBT_KEY].shape == (5, 1)
    with pytest.raises(ValueError, match="signal"):
        CriticDoubt(td3.loss, "entropy")


def _doubting_operator(quantile=0.9):
    cfg = SimulatedOperatorConfig(map="true", bout_probability=0.0, alert_response=0.0,
                                  reaction_steps=0, command_noise=0.0, bout_steps=(5, 5),
                                  doubt_quantile=quantile, doubt_window=30, doubt_warmup=9)
    operator = SimulatedOperator(cfg, seed=0)
    env = hmcdm_env(make_arena(half=6.0), operator, n=3)
    return operator, env, env.reset()


def test_the_operator_steps_in_where_the_critics_disagree():
    operator, env, td = _doubting_operator()
    a_m, w_m = torch.zeros(3, 2), torch.full((3, 1), 0.5)
    calm = torch.tensor([[0.1], [0.2], [0.1]])
    for k in range(3):  # 9 doubts seen: the warm-up; nobody steps in however large they are
        td[DOUBT_KEY] = calm * 100 if k == 2 else calm
        assert not operator.command(td, a_m, w_m).active.any()
    td[DOUBT_KEY] = torch.tensor([[0.1], [50.0], [0.1]])  # robot 1's critics disagree
    assert operator.command(td, a_m, w_m).active.tolist() == [False, True, False]
    td[DOUBT_KEY] = calm  # its bout goes on (5 steps); calm robots stay alone
    assert operator.command(td, a_m, w_m).active.tolist() == [False, True, False]
    saved = operator.state_dict()
    assert int(saved["_doubts_seen"]) == 15 and saved["_doubts"][10] == 50.0
    del td[DOUBT_KEY]  # no doubt written (e.g. evaluation without critics): bouts only
    for _ in range(4):
        operator.command(td, a_m, w_m)
    assert not operator.command(td, a_m, w_m).active.any()
    td[DOUBT_KEY] = torch.tensor([[float("nan")], [0.1], [0.1]])
    with pytest.raises(ValueError, match="NaN"):
        operator.command(td, a_m, w_m)


def test_the_doubt_rule_is_off_by_default_and_validated():
    operator, env, td = _doubting_operator(quantile=0.0)
    td[DOUBT_KEY] = torch.tensor([[0.0], [1e6], [0.0]])
    for _ in range(5):
        assert not operator.command(td, torch.zeros(3, 2), torch.full((3, 1), 0.5)).active.any()
    with pytest.raises(ConfigError, match="doubt_quantile"):
        compose_run("experiment=hmcdm", "human.simulated.doubt_quantile=1.0")
    with pytest.raises(ConfigError, match="doubt_warmup"):
        compose_run("experiment=hmcdm", "human.simulated.doubt_warmup=0")


def test_a_training_run_where_only_doubt_calls_the_operator(tmp_path):
    from hmrl.training import train
    from hmrl.training.checkpoint import load_checkpoint

    train(compose_run(*TINY, "experiment=hmcdm", "human=oracle", "train.torch_threads=1",
                      "human.simulated.bout_probability=0", "human.simulated.alert_response=0",
                      "human.simulated.doubt_quantile=0.9", "human.simulated.doubt_warmup=40",
                      "human.simulated.doubt_window=200"), tmp_path)
    counters = load_checkpoint(tmp_path / "checkpoints" / "last.pt")["counters"]
    assert counters["human_steps"] > 0  # no bouts, no alerts answered: the doubt rule
    rows = list(csv.DictReader(open(tmp_path / "metrics.csv", newline="")))
    assert max(float(r["takeover_rate"]) for r in rows) > 0


def test_the_operator_steps_in_when_the_robot_nears_an_obstacle():
    cfg = SimulatedOperatorConfig(map="true", bout_probability=0.0, alert_response=0.0,
                                  reaction_steps=0, command_noise=0.0, bout_steps=(3, 3),
                                  danger_distance=0.7)
    operator = SimulatedOperator(cfg, seed=0)
    env = hmcdm_env(make_arena(half=6.0), operator, n=3)
    td = env.reset()
    a_m, w_m = torch.zeros(3, 2), torch.full((3, 1), 0.5)
    ranges = torch.full_like(td["lidar", "ranges"], 5.0)
    ranges[1, 40] = 0.69  # robot 1: one return just inside the danger distance
    ranges[2, :] = 0.71   # robot 2: everything just outside it
    td["lidar", "ranges"] = ranges
    assert operator.command(td, a_m, w_m).active.tolist() == [False, True, False]
    td["lidar", "ranges"] = torch.full_like(ranges, 5.0)  # clear again: the bout runs out
    assert operator.command(td, a_m, w_m).active.tolist() == [False, True, False]
    assert operator.command(td, a_m, w_m).active.tolist() == [False, True, False]
    assert not operator.command(td, a_m, w_m).active.any()
    with pytest.raises(ValueError, match="danger_distance"):
        SimulatedOperatorConfig(danger_distance=-0.1)
