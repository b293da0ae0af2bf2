import dataclasses

import pytest
import torch
from tensordict import TensorDict
from torchrl.data import Bounded

from hmrl.models import TFCCritic, make_actor, make_critic
from hmrl.training import AlgoConfig, ModelConfig, make_td3
from hmrl.training.td3 import td3_update

SPEC = Bounded(-1.0, 1.0, shape=(2,))
SMALL = ModelConfig(actor_widths=(32, 24), critic_widths=(32, 24))


def batch(n, seed=0):
    g = torch.Generator().manual_seed(seed)
    return TensorDict({
        "observation": torch.rand(n, 24, generator=g) * 5,
        "action": torch.rand(n, 2, generator=g) * 2 - 1,
        "next": {"observation": torch.rand(n, 24, generator=g) * 5,
                 "reward": torch.randn(n, 1, generator=g),
                 "done": torch.zeros(n, 1, dtype=torch.bool),
                 "terminated": torch.zeros(n, 1, dtype=torch.bool)},
    }, [n])


@pytest.mark.parametrize("n", [1, 32])
def test_shapes_through_actor_critic_and_loss(n):
    td = batch(n)
    actor = make_actor(SPEC, widths=(32, 24))
    out = actor(td.clone())
    assert out["action"].shape == (n, 2) and out["action"].abs().max() <= 1
    critic = make_critic(widths=(32, 24))
    assert critic(td.clone())["state_action_value"].shape == (n, 1)
    td3 = make_td3(SPEC, SMALL, AlgoConfig())
    losses = td3.loss(td.clone())
    assert losses["loss_qvalue"].shape == () and losses["loss_actor"].shape == ()
    assert losses["pred_value"].shape == (2, n)  # twin critics


def test_tfc_cfc_critic_is_eq3():
    critic = TFCCritic(3, 2, (4, 5))
    s, a = torch.randn(6, 3), torch.randn(6, 2)
    l_s = torch.relu(critic.fc_state(s))
    l_c = l_s @ critic.transform_state.weight.T + a @ critic.transform_action.weight.T \
        + critic.transform_action.bias
    torch.testing.assert_close(critic(s, a), critic.head(torch.relu(l_c)))
    assert critic.transform_state.bias is None


@pytest.mark.parametrize("mode, frozen", [("trainable", False), ("reference_frozen", True)])
def test_gradient_flow_per_critic_mode(mode, frozen):
    critic = TFCCritic(24, 2, (16, 8), mode=mode)
    critic(torch.randn(4, 24), torch.randn(4, 2)).sum().backward()
    grads = {n: p.grad is not None for n, p in critic.named_parameters()}
    assert grads["fc_state.weight"] and grads["head.weight"]
    for name in ("transform_state.weight", "transform_action.weight",
                 "transform_action.bias"):
        assert grads[name] is not frozen, name


def test_frozen_weights_stay_at_init_through_td3_updates():
    td3 = make_td3(SPEC, ModelConfig((32, 24), (32, 24), "reference_frozen"), AlgoConfig())
    params = td3.loss.qvalue_network_params
    before = params["module", "transform_state", "weight"].clone()
    head_before = params["module", "head", "weight"].clone()
    for i in range(4):
        td3_update(td3, batch(16, i))
    torch.testing.assert_close(params["module", "transform_state", "weight"], before)
    assert not torch.allclose(params["module", "head", "weight"], head_before)


def test_twin_critics_start_different():
    td3 = make_td3(SPEC, SMALL, AlgoConfig())
    w = td3.loss.qvalue_network_params["module", "fc_state", "weight"]
    assert w.shape[0] == 2 and not torch.allclose(w[0], w[1])


def test_loss_steps_reduce_critic_loss_on_a_fixed_batch():
    torch.manual_seed(0)
    td3 = make_td3(SPEC, SMALL, AlgoConfig(lr_critic=1e-3))
    fixed = batch(64)
    first = td3_update(td3, fixed.clone())["loss_qvalue"]
    for _ in range(60):
        last = td3_update(td3, fixed.clone())["loss_qvalue"]
    assert last < 0.5 * first
    assert td3.updates == 61


def test_actor_update_every_second_step():
    td3 = make_td3(SPEC, SMALL, AlgoConfig())
    metrics = [td3_update(td3, batch(8, i), policy_delay=2) for i in range(4)]
    assert ["loss_actor" in m for m in metrics] == [False, True, False, True]


def test_invalid_model_config():
    with pytest.raises(ValueError, match="critic_mode"):
        ModelConfig(critic_mode="frozen")
    with pytest.raises(ValueError, match="critic_widths"):
        ModelConfig(critic_widths=(10,))


@pytest.mark.parametrize("mode,layer_norm", [("trainable", False), ("reference_frozen", False),
                                             ("trainable", True)])
def test_twin_critic_loss_matches_torchrl_td3loss(mode, layer_norm):
    """hmrl's batched losses give TorchRL's TD3Loss values and gradients on the same parameters
    (a terminated transition included: no bootstrap there)."""
    from torchrl.objectives import TD3Loss, ValueEstimators

    td3 = make_td3(SPEC, ModelConfig((32, 24), (32, 24), mode, layer_norm),
                   AlgoConfig(loss_function="l2"))
    ref = TD3Loss(td3.actor, td3.critic, action_spec=SPEC, num_qvalue_nets=2,
                  loss_function="l2")
    ref.make_value_estimator(ValueEstimators.TD0, gamma=0.99)
    ref.load_state_dict(td3.loss.state_dict())
    b = batch(16, seed=3)
    b["next", "terminated"][:4] = True
    torch.manual_seed(5)
    loss, meta = td3.loss.value_loss(b)
    torch.manual_seed(5)
    loss_ref, meta_ref = ref.value_loss(b)
    torch.testing.assert_close(loss, loss_ref)
    torch.testing.assert_close(meta["target_value"], meta_ref["target_value"])
    torch.testing.assert_close(meta["pred_value"], meta_ref["pred_value"])
    grads = torch.autograd.grad(loss, list(td3.loss.qvalue_network_params.values(True, True)),
                                allow_unused=True)
    grads_ref = torch.autograd.grad(loss_ref, list(ref.qvalue_network_params.values(True, True)),
                                    allow_unused=True)
    for g, g_ref in zip(grads, grads_ref, strict=True):
        assert (g is None) == (g_ref is None)  # frozen W_Ts, W_Ta, b_Ta: no gradient
        if g is not None:
            torch.testing.assert_close(g, g_ref)
    actor_loss, _ = td3.loss.actor_loss(b)
    actor_ref, _ = ref.actor_loss(b)
    torch.testing.assert_close(actor_loss, actor_ref)
    actor_params = list(td3.loss.actor_network_params.values(True, True))
    for g, g_ref in zip(torch.autograd.grad(actor_loss, actor_params),
                        torch.autograd.grad(actor_ref, list(ref.actor_network_params.values(
                            True, True))), strict=True):
        torch.testing.assert_close(g, g_ref)


def test_batched_tfc_q_value_equals_each_critic():
    from hmrl.models.networks import tfc_q_value

    critics = [TFCCritic(6, 2, (5, 4)) for _ in range(3)]
    stacked = {name: torch.stack([dict(c.named_parameters())[name] for c in critics])
               for name, _ in critics[0].named_parameters()}
    s, a = torch.randn(7, 6), torch.randn(7, 2)
    q = tfc_q_value(s, a, stacked)
    assert q.shape == (3, 7, 1)
    for k, critic in enumerate(critics):
        torch.testing.assert_close(q[k], critic(s, a))


def test_preactivation_penalty_adds_its_term_and_pulls_a_saturated_actor_back():
    """actor loss = -Q1 + lambda mean(pre-tanh^2); a saturated actor (pre-tanh ~ 25) gets no
    gradient from Q alone, and the penalty's gradient brings it back into range."""
    model = ModelConfig((32, 24), (32, 24))
    plain = make_td3(SPEC, model, AlgoConfig())
    penalised = make_td3(SPEC, model, AlgoConfig(preactivation_penalty=1e-3))
    penalised.loss.load_state_dict(plain.loss.state_dict())
    b = batch(16, seed=4)
    state = b["observation"]
    pre = plain.actor.module.preactivation(state)
    torch.testing.assert_close(torch.tanh(pre), plain.actor.module(state))
    loss_plain, _ = plain.loss.actor_loss(b)
    loss_pen, _ = penalised.loss.actor_loss(b)
    torch.testing.assert_close(loss_pen, loss_plain + 1e-3 * pre.pow(2).mean())
    for td3 in (plain, penalised):  # drive the last layer's bias into saturation
        with torch.no_grad():
            td3.actor.module.net[-2].bias.fill_(25.0)
    last_bias = [td3.actor.module.net[-2].bias for td3 in (plain, penalised)]
    g_plain = torch.autograd.grad(plain.loss.actor_loss(b)[0], last_bias[0])[0]
    g_pen = torch.autograd.grad(penalised.loss.actor_loss(b)[0], last_bias[1])[0]
    assert g_plain.abs().max() < 1e-8  # tanh'(25) ~ 1e-21: Q cannot move it
    assert (g_pen > 1e-3).all()  # the penalty pushes the bias down, towards the range
    with pytest.raises(ValueError, match="preactivation_penalty"):
        AlgoConfig(preactivation_penalty=-1.0)


def test_human_imitation_loss_by_hand_and_in_the_actor_loss():
    """mean|Q| (whole batch) x mean((a - a_h)^2) over the human rows only."""
    from hmrl.training.td3 import human_imitation_loss

    action = torch.tensor([[0.5, 0.0], [0.0, 1.0], [1.0, 1.0]])
    human = torch.tensor([[0.0, 0.0], [0.0, 0.0], [1.0, -1.0]])
    active = torch.tensor([[True], [False], [True]])
    q = torch.tensor([2.0, -4.0, 0.0])
    loss, rows = human_imitation_loss(action, human, active, q)
    # rows 0 and 2: errors^2 0.25, 0, 0, 4 -> mean 1.0625; mean|Q| = 2
    assert rows == 2 and loss.item() == pytest.approx(2 * 1.0625)
    none, zero_rows = human_imitation_loss(action, human, torch.zeros(3, 1, dtype=torch.bool), q)
    assert zero_rows == 0 and none.item() == 0.0
    with pytest.raises(ValueError, match="one bool per row"):
        human_imitation_loss(action, human, active.float(), q)
    with pytest.raises(ValueError, match="a_h has shape"):
        human_imitation_loss(action, human[:, :1], active, q)
    # in the actor loss: -Q1 + weight x the term, with the actor's own actions
    model = ModelConfig((32, 24), (32, 24))
    plain = make_td3(SPEC, model, AlgoConfig())
    cloning = make_td3(SPEC, model, AlgoConfig(imitation_weight=0.4))
    cloning.loss.load_state_dict(plain.loss.state_dict())
    b = batch(16, seed=5)
    with pytest.raises(KeyError, match="imitation_weight"):
        cloning.loss.actor_loss(b)
    g = torch.Generator().manual_seed(6)
    b["human"] = TensorDict({"action": torch.rand(16, 2, generator=g) * 2 - 1,
                             "active": torch.rand(16, 1, generator=g) < 0.3}, [16])
    loss_plain, meta_plain = plain.loss.actor_loss(b)
    loss_bc, meta = cloning.loss.actor_loss(b)
    expected, rows = human_imitation_loss(plain.actor.module(b["observation"]),
                                          b["human", "action"], b["human", "active"],
                                          meta_plain["state_action_value_actor"])
    assert rows == meta["imitation_rows"] == int(b["human", "active"].sum()) > 0
    torch.testing.assert_close(loss_bc, loss_plain + 0.4 * expected)
    # its gradient pulls the actor towards a_h: a few steps on the term alone lower the error
    actor = cloning.actor
    opt = torch.optim.Adam(actor.parameters(), lr=1e-2)
    active_rows = b["human", "active"].reshape(-1)

    def error():
        return (actor.module(b["observation"])[active_rows]
                - b["human", "action"][active_rows]).pow(2).mean().item()

    before = error()
    for _ in range(20):
        term, _ = human_imitation_loss(actor.module(b["observation"]), b["human", "action"],
                                       b["human", "active"], torch.ones(16))
        opt.zero_grad()
        term.backward()
        opt.step()
    assert error() < 0.5 * before
    with pytest.raises(ValueError, match="imitation_weight"):
        AlgoConfig(imitation_weight=float("nan"))


def test_the_imitation_weight_anneals_with_env_frames_and_the_learner_applies_it():
    algo = AlgoConfig(imitation_weight=2.5, imitation_weight_end=0.5, imitation_anneal_frames=1000)
    assert [algo.imitation_weight_at(f) for f in (0, 250, 1000, 5000)] == [2.5, 2.0, 0.5, 0.5]
    assert AlgoConfig(imitation_weight=0.4).imitation_weight_at(10**6) == 0.4  # constant
    late = dataclasses.replace(algo, imitation_anneal_start=3000)  # held, then the same slope
    assert [late.imitation_weight_at(f) for f in (0, 3000, 3250, 4000, 9000)] == [
        2.5, 2.5, 2.0, 0.5, 0.5]
    with pytest.raises(ValueError, match="imitation_anneal_start"):
        dataclasses.replace(algo, imitation_anneal_start=-1)
    for bad in (dict(imitation_weight=0.0, imitation_weight_end=0.1, imitation_anneal_frames=10),
                dict(imitation_weight=1.0, imitation_weight_end=0.1),
                dict(imitation_weight=1.0, imitation_weight_end=-0.1, imitation_anneal_frames=10)):
        with pytest.raises(ValueError, match="imitation_weight_end"):
            AlgoConfig(**bad)
    from hmrl.training.learner import Learner

    learner = Learner(SPEC, 24, ModelConfig((16, 16), (16, 16)),
                      dataclasses.replace(algo, batch_size=4, init_random_frames=0))
    b = batch(8, seed=1)
    b["human"] = TensorDict({"action": torch.zeros(8, 2), "active": torch.ones(8, 1, dtype=bool)},
                            [8])
    learner.observe(b)
    learner.frames = 500  # as if 500 frames had been observed
    learner.update()
    assert learner.td3.loss.imitation_weight == pytest.approx(1.5)


def test_the_normalised_critic_ignores_the_scale_of_its_hidden_layers():
    """With ``layer_norm`` each hidden layer is normalised before its ReLU: scaling the first
    layer (weights and bias) by a positive factor leaves Q unchanged; without it Q moves."""
    torch.manual_seed(0)
    s, a = torch.randn(9, 6), torch.randn(9, 2)
    for layer_norm in (True, False):
        critic = TFCCritic(6, 2, (16, 12), layer_norm=layer_norm)
        q = critic(s, a)
        with torch.no_grad():
            critic.fc_state.weight.mul_(3.0)
            critic.fc_state.bias.mul_(3.0)
        moved = (critic(s, a) - q).abs().max()
        assert (moved < 1e-4) if layer_norm else (moved > 1e-2)  # eps of layer_norm
    plain = TFCCritic(6, 2, (5, 4))
    normed = TFCCritic(6, 2, (5, 4), layer_norm=True)
    assert plain.state_dict().keys() == normed.state_dict().keys()  # no new parameters
