import dataclasses
import math

import numpy as np
import pytest
import torch
from torchrl.collectors import Collector
from torchrl.envs import Compose, TransformedEnv

from hmrl.envs import LocalOptimumDetector, nav_observation
from hmrl.fusion import adaptive_weight, fuse_actions, linear_weight
from hmrl.geometry import action_to_velocity, unicycle_step
from hmrl.human import (
    HMCDM_KEYS,
    HMCDMFusion,
    HumanInput,
    MachineWeight,
    SimulatedOperator,
    SimulatedOperatorConfig,
    alert_detector,
    cost_to_go,
    store_executed_action,
)
from hmrl.policies import ConstantPolicy
from hmrl.training import AlgoConfig, make_replay_buffer
from hmrl.training.td3 import REPLAY_KEYS

from .conftest import fixed_env, make_arena


def test_fusion_hand_computed():
    m = torch.tensor([[1.0, -1.0], [0.2, 0.4]])
    h = torch.tensor([[-1.0, 1.0], [0.6, 0.0]])
    out = fuse_actions(m, h, torch.tensor([[0.5], [0.25]]), torch.tensor([[True], [True]]))
    torch.testing.assert_close(out, torch.tensor([[0.0, 0.0], [0.5, 0.1]]))
    out = fuse_actions(m, h, torch.tensor(0.5), torch.tensor([[False], [True]]))
    torch.testing.assert_close(out, torch.tensor([[1.0, -1.0], [0.4, 0.2]]))


def test_weight_schedules():
    assert linear_weight(0, 0.5, 0.9, 100) == 0.5
    assert linear_weight(50, 0.5, 0.9, 100) == pytest.approx(0.7)
    assert linear_weight(500, 0.5, 0.9, 100) == pytest.approx(0.9)
    w = adaptive_weight(torch.tensor([[0.2], [1.25], [5.0]]), 0.3, 0.9, 0.5, 2.0)
    torch.testing.assert_close(w, torch.tensor([[0.3], [0.6], [0.9]]))
    with pytest.raises(ValueError, match="w_m"):
        MachineWeight("constant", w_m=1.5)


def test_cost_to_go_around_a_wall():
    free = np.ones((5, 5), dtype=bool)
    free[1:4, 2] = False  # a wall in the middle column, open at rows 0 and 4
    d = cost_to_go(free, (2, 4), 1.0)
    assert d[2, 4] == 0 and d[2, 3] == 1.0
    assert np.isinf(d[2, 2])
    # from (2, 0) around the wall: four diagonal moves via (1,1), (0,2), (1,3)
    assert d[2, 0] == pytest.approx(4 * math.sqrt(2))
    assert d[0, 2] == pytest.approx(2 * math.sqrt(2))


def test_field_distance_is_continuous_within_cells_and_inf_when_cut_off():
    from hmrl.planning import field_distance

    free = np.ones((5, 5), dtype=bool)
    d = cost_to_go(free, (2, 4), 1.0)  # goal cell centre at (4.5, 2.5) with corner (0, 0)
    # on the goal's row the 3 x 3 cells give the straight distance, not whole cells
    for x in (0.5, 1.3, 2.75, 4.5):
        assert field_distance(d, (0.0, 0.0), 1.0, (x, 2.5)) == pytest.approx(4.5 - x)
    # off the row: the best cell centre's cost plus the offset to it, here the cell (2, 3)
    # (cost 1, centre (3.5, 2.5)) rather than the point's own (2, 2) (cost 2, 0.4 m away):
    # 2.077, against the straight 2.040
    assert field_distance(d, (0.0, 0.0), 1.0, (2.5, 2.9)) == pytest.approx(
        1.0 + math.hypot(1.0, 0.4))
    blocked = free.copy()
    blocked[:, 1:4] = False
    cut = cost_to_go(blocked, (2, 4), 1.0)
    assert math.isinf(field_distance(cut, (0.0, 0.0), 1.0, (0.2, 2.5)))


def hmcdm_env(arena, operator, n=2, w=0.5):
    weight = MachineWeight("constant", w)
    base = fixed_env(arena, (-3.0, 0.0, 0.0), (3.0, 0.0), num_robots=n)
    env = TransformedEnv(base, Compose(nav_observation(), LocalOptimumDetector(),
                                       alert_detector(), HMCDMFusion(weight),
                                       HumanInput(operator, weight)))
    return env


def test_buffer_stores_the_executed_fused_action():
    arena = make_arena(cylinders=[(0.0, 0.0, 0.5)], half=6.0)
    operator = SimulatedOperator(SimulatedOperatorConfig(map="true", bout_probability=0.3,
                                                         bout_steps=(3, 6), reaction_steps=0,
                                                         command_noise=0.0), seed=1)
    env = hmcdm_env(arena, operator)
    # the machine always says "full speed, hard left"; the first 40 frames are random
    collector = Collector(env, ConstantPolicy((1.0, 1.0)), frames_per_batch=40,
                          total_frames=80, init_random_frames=40,
                          postproc=store_executed_action)
    buffer = make_replay_buffer(AlgoConfig(buffer_size=1000, batch_size=8))
    batches = []
    for data in collector:
        batches.append(data)
        buffer.extend(data.reshape(-1).select(*REPLAY_KEYS, *HMCDM_KEYS))
    collector.shutdown()
    data = torch.cat(batches, dim=-1)
    action, machine = data["action"], data["machine", "action"]
    human, active = data["human", "action"], data["human", "active"]
    # the stored action is the fusion where the human is active, a_m elsewhere
    torch.testing.assert_close(action, torch.where(active, 0.5 * machine + 0.5 * human, machine))
    assert active.any() and (~active).any()
    assert not torch.allclose(action[active[..., 0]], machine[active[..., 0]])
    # ... and it is what the robot executed: the pose moved by exactly that command
    alive = ~data["next", "done"][..., 0]
    pred = unicycle_step(data["pose"].double(), action_to_velocity(action.double(), 1.0, 1.0),
                         0.1)
    torch.testing.assert_close(pred[alive][..., :2].float(), data["next", "pose"][alive][..., :2],
                               atol=1e-5, rtol=0)
    # the initial random frames are fused too (a_m random there, not the constant policy)
    first = data[:, :10]
    assert not torch.allclose(first["machine", "action"], torch.tensor([1.0, 1.0]))
    assert (first["human", "active"]).any()
    # the buffer holds the same thing
    assert len(buffer) == 80
    stored = buffer.storage.get(slice(0, 80))
    torch.testing.assert_close(stored["action"],
                               torch.where(stored["human", "active"],
                                           0.5 * stored["machine", "action"]
                                           + 0.5 * stored["human", "action"],
                                           stored["machine", "action"]))


def test_simulated_operator_drives_around_an_obstacle_alone():
    arena = make_arena(boxes=[(0.0, 0.0, 0.2, 1.5, 0.0)], half=6.0)
    operator = SimulatedOperator(SimulatedOperatorConfig(map="true", reaction_steps=1,
                                                         command_noise=0.0), seed=0,
                                 full_time=True)
    weight = MachineWeight()
    base = fixed_env(arena, (-3.0, 0.0, 0.0), (3.0, 0.0))
    env = TransformedEnv(base, Compose(nav_observation(), LocalOptimumDetector(),
                                       alert_detector(), HMCDMFusion(weight, "human_only"),
                                       HumanInput(operator, weight)))
    out = env.rollout(300, ConstantPolicy((-1.0, 0.0)), break_when_any_done=True)
    assert bool(out["next", "info", "success"][0, -1]), out["next", "pose"][0, -1]
    assert out["next", "hmcdm", "human_active"].all()  # human_only: the human always drives


def test_sensor_map_operator_also_gets_there():
    arena = make_arena(boxes=[(0.0, 0.0, 0.2, 1.5, 0.0)], half=6.0)
    operator = SimulatedOperator(SimulatedOperatorConfig(map="sensor", reaction_steps=0,
                                                         command_noise=0.0, replan_every=1),
                                 seed=0, full_time=True)
    weight = MachineWeight()
    base = fixed_env(arena, (-3.0, 0.0, 0.0), (3.0, 0.0))
    env = TransformedEnv(base, Compose(nav_observation(), LocalOptimumDetector(),
                                       alert_detector(), HMCDMFusion(weight, "human_only"),
                                       HumanInput(operator, weight)))
    out = env.rollout(400, ConstantPolicy((-1.0, 0.0)), break_when_any_done=True)
    assert bool(out["next", "info", "success"][0, -1])


def test_full_compensation_makes_the_blend_the_operator_target():
    arena = make_arena(cylinders=[(0.0, 2.0, 0.5)], half=6.0)
    cfg = dict(map="true", bout_probability=1.0, bout_steps=(50, 50), reaction_steps=0,
               command_noise=0.0)

    def first_step(operator, machine):
        env = hmcdm_env(arena, operator, n=1, w=0.5)
        td = env.reset()
        td["action"] = machine
        return env.step(td)["next", "hmcdm"]

    plain = first_step(SimulatedOperator(SimulatedOperatorConfig(**cfg), seed=0),
                       torch.tensor([[0.0, 0.0]]))
    target = plain["human_action"]  # what the operator wants executed, actor space
    machine = target + torch.tensor([[0.1, -0.1]])
    comp = first_step(SimulatedOperator(SimulatedOperatorConfig(**cfg, compensation="full"),
                                        seed=0), machine)
    # a_h = (target - w a_m) / (1 - w) = target - 0.1, so the blend is exactly the target
    torch.testing.assert_close(comp["human_action"], target - torch.tensor([[0.1, -0.1]]),
                               atol=1e-5, rtol=0)
    torch.testing.assert_close(comp["action"], target, atol=1e-5, rtol=0)
    # without compensation the same a_m would pull the blend off the target
    uncompensated = 0.5 * machine + 0.5 * target
    assert not torch.allclose(uncompensated, target)


def test_dilate_is_a_square_max_filter():
    from hmrl.planning import dilate

    mask = np.zeros((6, 7), dtype=bool)
    mask[2, 3] = True
    mask[5, 0] = True
    out = dilate(mask, 1)
    expected = np.zeros_like(mask)
    expected[1:4, 2:5] = True
    expected[4:6, 0:2] = True
    np.testing.assert_array_equal(out, expected)
    np.testing.assert_array_equal(dilate(mask, 0), mask)


def test_cost_to_go_with_cell_costs_by_hand():
    free = np.ones((1, 3), dtype=bool)
    d = cost_to_go(free, (0, 0), 1.0, cell_cost=np.array([[1.0, 3.0, 1.0]]))
    # a move costs its length times the mean of the two cells' costs
    np.testing.assert_allclose(d, [[0.0, 2.0, 4.0]])


def test_obstacle_distance_is_the_chebyshev_ring_count_to_the_bit():
    """The distance transform against rings grown one cell at a time (what obstacle_distance
    computed before scipy): k cells away in any direction is k * resolution, saturated."""
    from hmrl.planning import dilate, obstacle_distance

    rng = np.random.default_rng(5)
    for density, resolution, up_to in ((0.0, 0.1, 1.0), (0.01, 0.1, 1.0), (0.2, 0.2, 0.45),
                                       (0.05, 0.05, 1.05)):
        occupied = rng.random((23, 31)) < density
        ref = np.full(occupied.shape, up_to)
        ref[occupied] = 0.0
        for k in range(1, int(math.ceil(up_to / resolution)) + 1):
            ref[dilate(occupied, k) & (ref == up_to)] = min(k * resolution, up_to)
        np.testing.assert_array_equal(obstacle_distance(occupied, resolution, up_to), ref)
    one = np.zeros((5, 5), bool)
    one[2, 2] = True  # by hand: the ring next to it at 0.1, the border at 0.2
    out = obstacle_distance(one, 0.1, 1.0)
    assert out[2, 2] == 0 and out[1, 1] == out[2, 3] == 0.1 and out[0, 0] == out[4, 2] == 0.2


def test_cost_to_go_equals_a_plain_bellman_ford_to_the_bit():
    """Dijkstra against the fixed point of the grid's own recurrence (what cost_to_go computed
    before scipy), on random grids with and without cell costs: the same floats, so plans and
    results do not change."""
    rng = np.random.default_rng(3)
    moves = [(dr, dc, math.hypot(dr, dc)) for dr in (-1, 0, 1) for dc in (-1, 0, 1)
             if (dr, dc) != (0, 0)]
    for trial in range(4):
        free = rng.random((14, 17)) > 0.3
        goal = (int(rng.integers(14)), int(rng.integers(17)))
        cost = 1.0 + 4.0 * rng.random(free.shape) if trial % 2 else None
        ref = np.full(free.shape, np.inf)
        ref[goal] = 0.0
        changed = True
        while changed:
            changed = False
            for r, c in zip(*np.nonzero(free | (np.arange(free.size).reshape(free.shape)
                                                == goal[0] * 17 + goal[1])), strict=True):
                for dr, dc, length in moves:
                    rr, cc = r + dr, c + dc
                    if 0 <= rr < 14 and 0 <= cc < 17 and (free[rr, cc] or (rr, cc) == goal):
                        w = (length * 0.2 if cost is None  # the implementation's order
                             else length * 0.2 * 0.5 * (cost[r, c] + cost[rr, cc]))
                        if ref[rr, cc] + w < ref[r, c]:
                            ref[r, c], changed = ref[rr, cc] + w, True
        np.testing.assert_array_equal(cost_to_go(free, goal, 0.2, cost), ref)


def test_obstacle_distance_rings():
    from hmrl.planning import obstacle_distance

    occupied = np.zeros((1, 6), dtype=bool)
    occupied[0, 0] = True
    np.testing.assert_allclose(obstacle_distance(occupied, 0.2, 0.7),
                               [[0.0, 0.2, 0.4, 0.6, 0.7, 0.7]])


def test_safety_layer_slows_and_turns_away_by_hand():
    base = fixed_env(make_arena(half=6.0), (0.0, 0.0, 0.0), (3.0, 0.0))
    operator = SimulatedOperator(SimulatedOperatorConfig(safety_distance=0.7, stop_distance=0.45))
    operator.bind(base)
    ranges = np.full(base.beam_angles.shape, 10.0)
    k = int(np.argmin(np.abs(base.beam_angles - 0.3)))  # a return 0.5 m away, to the left
    ranges[k] = 0.5
    v, omega = operator._keep_clear(0.8, 0.0, ranges)
    closeness = (0.7 - 0.5) / (0.7 - 0.45)
    assert v == pytest.approx(0.8 * (1 - closeness))
    assert omega == pytest.approx(-1.0 * closeness)  # w_max 1 rad/s, away = to the right
    # nothing inside the safety distance: the plan's command is untouched
    assert operator._keep_clear(0.8, 0.1, np.full_like(ranges, 5.0)) == (0.8, 0.1)


@pytest.mark.parametrize("budget", [0.25, 1.0])
def test_the_takeover_budget_caps_the_share_of_steps_in_control(budget):
    """An operator who would drive every step (bouts back to back, no delay) is held to its
    share; the state (counts) survives a state_dict round trip."""
    cfg = SimulatedOperatorConfig(map="true", bout_probability=1.0, bout_steps=(50, 50),
                                  reaction_steps=0, command_noise=0.0, takeover_budget=budget,
                                  budget_order="index")
    operator = SimulatedOperator(cfg, seed=0)
    env = hmcdm_env(make_arena(half=6.0), operator, n=3)
    out = env.rollout(40, ConstantPolicy((0.0, 0.0)), break_when_any_done=False)
    share = float(out["next", "hmcdm", "human_active"].float().mean())
    if budget < 1.0:
        assert budget - 0.05 < share <= budget
    else:
        assert share > 0.95
    copy = SimulatedOperator(cfg, seed=0)
    copy.bind(env.base_env)
    copy.load_state_dict(operator.state_dict())
    assert copy._budget.tolist() == operator._budget.tolist()
    if budget < 1.0:  # robot 0 first: it gets all of the help
        per_robot = out["next", "hmcdm", "human_active"].float().mean((1, 2))
        assert per_robot[0] > 0.6 and per_robot[1:].max() < 0.1
        rotating = SimulatedOperator(dataclasses.replace(cfg, budget_order="rotate"), seed=0)
        out = hmcdm_env(make_arena(half=6.0), rotating, n=3).rollout(
            40, ConstantPolicy((0.0, 0.0)), break_when_any_done=False)
        per_robot = out["next", "hmcdm", "human_active"].float().mean((1, 2))
        # the same share, spread over the three robots
        assert budget - 0.05 < float(per_robot.mean()) <= budget
        assert float(per_robot.min()) > 0.15


def test_bouts_start_with_a_perception_delay_and_full_time_drives_always():
    arena = make_arena(half=6.0)
    cfg = SimulatedOperatorConfig(map="true", bout_probability=1.0, bout_steps=(5, 5),
                                  reaction_steps=2, command_noise=0.0)
    env = hmcdm_env(arena, SimulatedOperator(cfg, seed=0), n=1)
    out = env.rollout(10, ConstantPolicy((0.0, 0.0)), break_when_any_done=False)
    active = out["next", "hmcdm", "human_active"][0, :, 0].tolist()
    # decided at step 0, acting from step 2 for 5 steps, then a new bout starts at once
    assert active[:9] == [False, False, True, True, True, True, True, False, False]
    weight = MachineWeight()
    base = fixed_env(arena, (-3.0, 0.0, 0.0), (3.0, 0.0))
    alone = TransformedEnv(base, Compose(nav_observation(), LocalOptimumDetector(),
                                         alert_detector(), HMCDMFusion(weight, "human_only"),
                                         HumanInput(SimulatedOperator(
                                             SimulatedOperatorConfig(bout_probability=0.0),
                                             full_time=True), weight)))
    out = alone.rollout(20, ConstantPolicy((-1.0, 0.0)), break_when_any_done=True)
    # with no bouts at all, full time still drives: the robot moves towards the goal
    assert float(out["next", "pose"][0, -1, 0]) > -2.0


def _operator():
    return SimulatedOperator(SimulatedOperatorConfig(map="true", bout_probability=0.3,
                                                     bout_steps=(3, 6), reaction_steps=0,
                                                     command_noise=0.0), seed=1)


def test_collector_with_the_behaviour_policy_stores_the_fused_action_without_postproc():
    from torchrl.envs import InitTracker

    from hmrl.human import HMCDMPolicy
    from hmrl.training.exploration import RandomWarmup

    arena = make_arena(cylinders=[(0.0, 0.0, 0.5)], half=6.0)
    weight = MachineWeight("constant", 0.5)
    env = TransformedEnv(fixed_env(arena, (-3.0, 0.0, 0.0), (3.0, 0.0), num_robots=2),
                         Compose(nav_observation(), LocalOptimumDetector(), InitTracker(),
                                 alert_detector()))
    machine = RandomWarmup(ConstantPolicy((1.0, 1.0)), env.action_spec_unbatched, frames=20)
    policy = HMCDMPolicy(machine, HumanInput(_operator(), weight, env=env),
                         HMCDMFusion(weight))
    # the documented two lines: an env and the behaviour policy, nothing else to remember
    collector = Collector(env, policy, frames_per_batch=40, total_frames=80)
    data = torch.cat(list(collector), dim=-1)
    collector.shutdown()
    action, machine_action = data["action"], data["machine", "action"]
    human, active = data["human", "action"], data["human", "active"]
    torch.testing.assert_close(action, torch.where(active, 0.5 * machine_action + 0.5 * human,
                                                   machine_action))
    assert active.any() and (~active).any()
    alive = ~data["next", "done"][..., 0]  # it is what the robot executed
    pred = unicycle_step(data["pose"].double(), action_to_velocity(action.double(), 1.0, 1.0),
                         0.1)
    torch.testing.assert_close(pred[alive][..., :2].float(), data["next", "pose"][alive][..., :2],
                               atol=1e-5, rtol=0)
    warm = data[:, :10]  # the random warm-up steps are fused too
    assert not torch.allclose(warm["machine", "action"], torch.tensor([1.0, 1.0]))
    torch.testing.assert_close(data[:, 10:]["machine", "action"],
                               torch.ones_like(data[:, 10:]["machine", "action"]))


def test_policy_and_env_placements_store_the_same_transitions():
    from torchrl.envs import InitTracker

    from hmrl.human import HMCDMPolicy

    arena = make_arena(cylinders=[(0.0, 0.0, 0.5)], half=6.0)
    keys = ["action", ("machine", "action"), ("human", "action"), ("human", "active"), "w_m",
            ("next", "pose")]
    # env placement: the transforms on the inverse path + the documented postproc
    env = hmcdm_env(arena, _operator())
    collector = Collector(env, ConstantPolicy((1.0, 1.0)), frames_per_batch=40,
                          total_frames=80, postproc=store_executed_action)
    on_env = torch.cat([d.select(*keys) for d in collector], dim=-1)
    collector.shutdown()
    # policy placement
    weight = MachineWeight("constant", 0.5)
    env = TransformedEnv(fixed_env(arena, (-3.0, 0.0, 0.0), (3.0, 0.0), num_robots=2),
                         Compose(nav_observation(), LocalOptimumDetector(), InitTracker(),
                                 alert_detector()))
    policy = HMCDMPolicy(ConstantPolicy((1.0, 1.0)), HumanInput(_operator(), weight, env=env),
                         HMCDMFusion(weight))
    collector = Collector(env, policy, frames_per_batch=40, total_frames=80)
    in_policy = torch.cat([d.select(*keys) for d in collector], dim=-1)
    collector.shutdown()
    assert on_env["human", "active"].any()
    for key in keys:
        torch.testing.assert_close(in_policy[key], on_env[key], msg=str(key))


def test_an_attention_lapse_holds_the_stick_where_it_was():
    arena = make_arena(cylinders=[(1.0, 0.5, 0.3)], half=6.0)

    def commands(**lapses):
        cfg = SimulatedOperatorConfig(map="true", reaction_steps=0, command_noise=0.0, **lapses)
        operator = SimulatedOperator(cfg, seed=0, full_time=True)
        out = hmcdm_env(arena, operator, n=1).rollout(12, ConstantPolicy((0.0, 0.0)),
                                                      break_when_any_done=False)
        return out["next", "hmcdm", "human_action"][0], operator

    steering, _ = commands()
    assert float((steering[1:] - steering[:-1]).abs().max()) > 0.05  # it steers round
    # lapses back to back from the first step: the stick never leaves rest (v = 0, omega = 0)
    held, operator = commands(lapse_probability=1.0, lapse_steps=(3, 3))
    torch.testing.assert_close(held, torch.tensor([[-1.0, 0.0]]).expand(12, 2))
    assert "_lapse" in operator.state_dict()
    # occasional lapses: some steps repeat the step before exactly, not all
    some, _ = commands(lapse_probability=0.3, lapse_steps=(2, 2))
    repeats = (some[1:] == some[:-1]).all(-1)
    assert 0 < int(repeats.sum()) < 11
    with pytest.raises(ValueError, match="lapse_steps"):
        SimulatedOperatorConfig(lapse_steps=(0, 3))


def test_stick_deflection_by_hand():
    from hmrl.metrics import stick_deflection

    a_h = np.array([[-1.0, 0.0], [1.0, -1.0], [0.0, 0.5], [1.0, 1.0]])  # actor space
    active = np.array([True, True, True, False])
    # rest: 0; full speed + full turn: 1; half speed + half turn: 0.5; inactive: 0
    np.testing.assert_allclose(stick_deflection(a_h, active), [0.0, 1.0, 0.5, 0.0])
    torch.testing.assert_close(stick_deflection(torch.tensor(a_h), torch.tensor(active)),
                               torch.tensor([0.0, 1.0, 0.5, 0.0], dtype=torch.float64))
