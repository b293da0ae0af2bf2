"""LTP: candidate rules, heuristic, memory and the goal-substitution transform."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from torchrl.envs import Compose, TransformedEnv

from hmrl.envs.transforms import LocalOptimumDetector, nav_observation
from hmrl.geometry import goal_polar
from hmrl.ltp import (
    LTPConfig,
    LTPGoal,
    LTPMemory,
    gap_candidates,
    goal_blocked,
    goal_in_sight,
    insert_points,
    ltp_scores,
    rank_candidates,
    sector_candidates,
    sector_windows,
)
from hmrl.policies import ConstantPolicy

from .conftest import fixed_env, make_arena

DEG = math.pi / 180


def twelve_beams() -> torch.Tensor:
    """12 beams over pi, 15 deg apart: -82.5, -67.5, ..., 82.5 deg."""
    return (-90 + 7.5 + 15 * torch.arange(12, dtype=torch.float64)) * DEG


def test_sector_windows_slide_and_end_flush_with_the_scan():
    assert sector_windows(12, 4, 3).tolist() == [0, 3, 6, 8]
    assert sector_windows(12, 4, 4).tolist() == [0, 4, 8]
    with pytest.raises(ValueError, match="does not fit"):
        sector_windows(12, 13, 1)


def test_free_sectors_give_points_on_their_bisectors_including_the_edges():
    beams = twelve_beams()
    ranges = torch.full((1, 12), 5.0, dtype=torch.float64)
    ranges[0, 1] = 1.0  # a return at 1 m in the rightmost sector
    pose = torch.tensor([[1.0, 2.0, math.pi / 2]], dtype=torch.float64)
    xy, valid = sector_candidates(ranges, beams, pose, math.pi / 3, 1.5, stride=3)
    # 60 deg = 4 beams; windows at beams 0-3, 3-6, 6-9, 8-11
    assert valid.tolist() == [[False, True, True, True]]
    # window 8-11 touches the left edge: bisector (37.5 + 82.5) / 2 = 60 deg, world 150 deg
    torch.testing.assert_close(xy[0, 3], torch.tensor([1.0 + 1.5 * math.cos(150 * DEG),
                                                       2.0 + 1.5 * math.sin(150 * DEG)],
                                                      dtype=torch.float64))
    # window 3-6: bisector (-37.5 + 7.5) / 2 = -15 deg, world 75 deg
    torch.testing.assert_close(xy[0, 1], torch.tensor([1.0 + 1.5 * math.cos(75 * DEG),
                                                       2.0 + 1.5 * math.sin(75 * DEG)],
                                                      dtype=torch.float64))
    # a long-range sector needs 2.5 m free: the 5 m scan passes, a 2 m one does not
    _, far_ok = sector_candidates(ranges.clamp(max=2.0), beams, pose, math.pi / 6, 2.5)
    assert not far_ok.any()


def test_gaps_put_a_point_midway_between_the_two_end_points():
    beams = torch.tensor([-90.0, -45.0, 0.0, 45.0, 90.0], dtype=torch.float64) * DEG
    ranges = torch.tensor([[2.0, 2.0, 6.0, 6.0, 1.0]], dtype=torch.float64)
    pose = torch.zeros(1, 3, dtype=torch.float64)
    xy, valid = gap_candidates(ranges, beams, pose, threshold=1.5, max_range=10.0)
    assert valid.tolist() == [[False, True, False, True]]  # jumps of 4 m and 5 m
    r2 = math.sqrt(2)
    torch.testing.assert_close(xy[0, 1], torch.tensor([(r2 + 6.0) / 2, -r2 / 2],
                                                      dtype=torch.float64))
    # the last gap touches the scan's left edge (beam 4 at +90 deg)
    torch.testing.assert_close(xy[0, 3], torch.tensor([3 * r2 / 2, (3 * r2 + 1) / 2],
                                                      dtype=torch.float64))
    # readings beyond the lidar's range count as max range
    xy, valid = gap_candidates(torch.tensor([[2.0, 50.0]], dtype=torch.float64),
                               beams[[2, 3]], pose, threshold=1.5, max_range=8.0)
    assert valid.tolist() == [[True]]
    end = 8.0 * torch.tensor([math.cos(45 * DEG), math.sin(45 * DEG)], dtype=torch.float64)
    torch.testing.assert_close(xy[0, 0], (torch.tensor([2.0, 0.0], dtype=torch.float64)
                                          + end) / 2)


@pytest.mark.parametrize("yaw", [3.0, -3.0])
@pytest.mark.parametrize("penalty", [1.0, -1.0])
def test_heuristic_by_hand_with_wrapping_and_both_obstacle_signs(yaw, penalty):
    pose = torch.tensor([[0.0, 0.0, yaw]], dtype=torch.float64)
    xy = torch.tensor([[[-1.0, 0.0], [0.0, 2.0]]], dtype=torch.float64)
    goal = torch.tensor([[-4.0, 4.0]], dtype=torch.float64)
    near = torch.tensor([[True, False]])
    h = ltp_scores(xy, pose, goal, near, w1=1.3, w2=0.7, obstacle_penalty=penalty)
    # candidate 0: d_c = 1, beta2 = pi - yaw wrapped (|.| = pi - 3 either way), d_g = 5
    assert float(h[0, 0]) == pytest.approx(1.3 * (1 + math.pi - 3.0) + 0.7 * 5 + penalty)
    # candidate 1: d_c = 2, beta2 = pi/2 - yaw, d_g = hypot(4, 2), no obstacle
    beta = abs((math.pi / 2 - yaw + math.pi) % (2 * math.pi) - math.pi)
    assert float(h[0, 1]) == pytest.approx(1.3 * (2 + beta) + 0.7 * math.hypot(4, 2))


def test_ranking_is_argmin_first_and_pads_missing_ones():
    scores = torch.tensor([[3.0, 1.0, 2.0, 5.0]])
    valid = torch.tensor([[True, True, False, True]])
    index, ok = rank_candidates(scores, valid, k=3)
    assert index.tolist() == [[1, 0, 3]] and ok.all()
    index, ok = rank_candidates(scores, valid, k=6)
    assert index[0, :3].tolist() == [1, 0, 3] and ok.tolist() == [[True] * 3 + [False] * 3]


def test_memory_capacity_and_deduplication():
    memory = LTPMemory.empty(2, capacity=3)
    far_apart = torch.tensor([[[0.0, 0.0], [2.0, 0.0], [4.0, 0.0], [6.0, 0.0], [8.0, 0.0]],
                              [[0.0, 0.0], [0.1, 0.0], [0.2, 0.0], [3.0, 0.0], [3.3, 0.0]]])
    stored = insert_points(memory, far_apart, torch.ones(2, 5, dtype=torch.bool), 0.5)
    # robot 0: only 3 fit; robot 1: 0.1 and 0.2 duplicate 0.0, 3.3 duplicates 3.0
    assert stored.tolist() == [[True, True, True, False, False],
                               [True, False, False, True, False]]
    assert memory.count().tolist() == [3, 2]
    # a point within the radius of a stored one is a duplicate; a far one takes the free slot
    again = torch.tensor([[[2.2, 0.0]], [[-5.0, 0.0]]])
    stored = insert_points(memory, again, torch.ones(2, 1, dtype=torch.bool), 0.5)
    assert stored.tolist() == [[False], [True]]
    assert memory.count().tolist() == [3, 3]
    assert sorted(memory.xy[1, :, 0].tolist()) == [-5.0, 0.0, 3.0]


def test_goal_in_sight_needs_a_clear_corridor_and_the_distance():
    beams = twelve_beams()
    pose = torch.zeros(2, 3)
    goal = torch.tensor([[2.0, 0.0], [2.0, 0.0]])
    ranges = torch.full((2, 12), 10.0)
    ranges[1, 5] = 1.0  # robot 1: a return at 1 m right next to the goal direction
    sight = goal_in_sight(ranges, beams.float(), pose, goal, max_distance=3.0, corridor=0.3)
    assert sight.tolist() == [True, False]
    far = goal_in_sight(ranges, beams.float(), pose, goal, max_distance=1.5, corridor=0.3)
    assert far.tolist() == [False, False]
    behind = goal_in_sight(ranges, beams.float(), pose, -goal, max_distance=3.0, corridor=0.3)
    assert behind.tolist() == [False, False]


def test_goal_blocked_by_a_return_in_the_rectangle_towards_the_goal():
    """A return 1 m out at -7.5 deg lies 0.13 m off the line to a goal straight ahead (inside
    the 0.3 m half-width); one at 37.5 deg lies 0.61 m off (outside)."""
    beams = twelve_beams().float()
    pose = torch.zeros(3, 3)
    goal = torch.tensor([[3.0, 0.0], [3.0, 0.0], [0.8, 0.0]])
    ranges = torch.full((3, 12), 10.0)
    ranges[0, 5] = 1.0  # -7.5 deg: ahead 0.99 m, side -0.13 m
    ranges[1, 8] = 1.0  # 37.5 deg: ahead 0.79 m, side 0.61 m
    ranges[2, 5] = 1.0  # the goal 0.8 m ahead, nearer than the return
    blocked = goal_blocked(ranges, beams, pose, goal, block_distance=1.5, corridor=0.3)
    assert blocked.tolist() == [True, False, False]
    short = goal_blocked(ranges, beams, pose, goal, block_distance=0.9, corridor=0.3)
    assert short.tolist() == [False, False, False]  # 0.99 m ahead is beyond 0.9 m
    behind = goal_blocked(ranges, beams, pose, -goal, block_distance=1.5, corridor=0.3)
    assert behind.tolist() == [False, False, False]  # outside the field of view


@pytest.mark.parametrize("block_distance", [0.0, 1.5])
def test_a_wall_on_the_way_to_the_goal_arms_the_ltps_with_block_distance(block_distance):
    """A wall 1.25 m ahead across the line to the goal arms the LTPs at the first step with
    block_distance 1.5 m, and they stay armed after the robot has turned until the goal is
    out of view (no longer blocked) until new progress; without it nothing arms before the
    stall."""
    arena = make_arena(boxes=[(1.3, 0.0, 0.05, 1.5, 0.0)], half=6.0)  # wall x 1.25 .. 1.35
    config = LTPConfig(engage="stalled", stall_steps=50, block_distance=block_distance,
                       still_steps=0)
    env, _ = ltp_env(arena, (0.0, 0.0, 0.0), (4.0, 0.0), config=config)
    td = env.reset()
    armed = []
    for step in range(26):  # drives off towards +y, then turns in place: no progress
        td["action"] = torch.tensor([[0.3, 1.0]] if step < 6 else [[0.0, 1.0]])
        td = env.step(td)["next"]
        armed.append(bool(td["ltp", "armed"][0]))
    assert float(td["pose"][0, 2]) > 1.9  # the goal (bearing < -1.9 rad) is out of view
    assert armed == [bool(block_distance)] * 26
    with pytest.raises(ValueError, match="ltp.block_distance needs ltp.engage=stalled"):
        LTPConfig(engage="always", block_distance=1.0)


def ltp_env(arena, start, goal, n=1, config=None):
    base = fixed_env(arena, start, goal, num_robots=n)
    transform = LTPGoal(config or LTPConfig())
    env = TransformedEnv(base, Compose(transform, nav_observation(), LocalOptimumDetector()))
    return env, transform


@pytest.mark.parametrize(("n", "gap_target"), [(1, "edge_midpoint"), (8, "edge_midpoint"),
                                               (8, "opening")])
def test_transform_at_reset_and_shapes(n, gap_target):
    arena = make_arena(boxes=[(2.0, 0.0, 0.1, 1.0, 0.0)], half=6.0)
    env, _ = ltp_env(arena, (-3.0, 0.0, 0.0), (4.0, 0.0), n=n,
                     config=LTPConfig(gap_target=gap_target))
    for td in (env.reset(), env.rand_step(env.reset())["next"]):
        ltp = td["ltp"]
        assert ltp["candidates"].shape == (n, 10, 2) and ltp["scores"].shape == (n, 10)
        assert ltp["shown"].shape == (n, 10) and ltp["selected"].shape == (n, 2)
        for key in ("engaged", "count", "human", "override"):
            assert ltp[key].shape == (n, 1), key
        assert td["observation"].shape == (n, 24)
    td = env.reset()
    # the goal is 7 m away behind a wall: an LTP drives, and the policy sees it
    assert td["ltp", "engaged"].all() and (td["ltp", "count"] > 0).all()
    expected = goal_polar(td["pose"], td["ltp", "selected"])
    torch.testing.assert_close(td["nav", "goal_polar"], expected)
    torch.testing.assert_close(td["observation"][:, 20:22], expected)
    torch.testing.assert_close(td["ltp", "global_goal_polar"],
                               goal_polar(td["pose"], td["goal_xy"]))
    # the shown list is sorted by H and its best is the selected point
    shown = td["ltp", "scores"][td["ltp", "shown"]].reshape(n, -1)
    assert (shown[:, 1:] >= shown[:, :-1]).all()
    torch.testing.assert_close(td["ltp", "candidates"][:, 0], td["ltp", "selected"])


def test_near_goal_in_sight_drives_to_the_goal_itself():
    env, _ = ltp_env(make_arena(half=6.0), (0.0, 0.0, 0.0), (2.0, 0.5))
    td = env.reset()
    assert not td["ltp", "engaged"].any()
    torch.testing.assert_close(td["nav", "goal_polar"], td["ltp", "global_goal_polar"])


def test_key_press_selects_the_candidate_shown_as_that_number_next_step():
    arena = make_arena(boxes=[(2.0, 0.0, 0.1, 1.0, 0.0)], half=6.0)
    env, _ = ltp_env(arena, (-3.0, 0.0, 0.0), (4.0, 0.0))
    td = env.reset()
    shown = td["ltp", "candidates"][0].clone()
    assert td["ltp", "shown"][0, 3]
    td["action"] = torch.tensor([[-1.0, 0.0]])  # stand still
    td["human", "ltp_choice"] = torch.tensor([[3]])
    out = env.step(td)["next"]
    torch.testing.assert_close(out["ltp", "selected"][0], shown[3])
    assert out["ltp", "human"].all() and out["ltp", "override"].all()
    # the choice stays in force without further presses
    out["action"] = torch.tensor([[-1.0, 0.0]])
    out["human", "ltp_choice"] = torch.tensor([[-1]])
    again = env.step(out)["next"]
    torch.testing.assert_close(again["ltp", "selected"][0], shown[3])
    assert again["ltp", "human"].all()


def test_removal_rules_visited_blocked_and_unreachable():
    arena = make_arena(boxes=[(2.0, 0.0, 0.1, 1.0, 0.0)], half=6.0)
    env, ltp = ltp_env(arena, (-3.0, 0.0, 0.0), (4.0, 0.0), config=LTPConfig(step_budget=3))
    td = env.reset()
    memory = ltp.memory
    free = int(torch.nonzero(~memory.valid[0])[0])
    # plant two points: one under the robot (visited), one on the seen wall (blocked)
    memory.xy[0, free] = torch.tensor([-3.1, 0.0])
    memory.xy[0, free + 1] = torch.tensor([1.85, 0.3])
    memory.valid[0, free:free + 2] = True
    selected = td["ltp", "selected"][0].clone()
    still = ConstantPolicy((-1.0, 0.0))  # v = 0, omega = 0: the robot never moves
    out = env.rollout(5, still, auto_reset=False, tensordict=td)
    # planted points were removed at the first step; nothing new near them came back
    stored = memory.xy[0][memory.valid[0]]
    assert torch.linalg.vector_norm(stored - torch.tensor([-3.0, 0.0]), dim=-1).min() >= 0.5
    assert torch.linalg.vector_norm(stored - torch.tensor([1.85, 0.3]), dim=-1).min() > 0.4
    # the selected point was not reached in 3 steps: removed, another one is selected
    picks = out["next", "ltp", "selected"][0]
    assert torch.allclose(picks[0], selected) and not torch.allclose(picks[-1], selected)
    assert (torch.linalg.vector_norm(stored - selected, dim=-1) > 1e-6).all()


def test_a_robot_frozen_on_its_point_gives_it_up_after_freeze_steps():
    """The policy that neither moves nor turns towards its LTP: with freeze_steps the point
    counts as unreachable after that many steps (long before the step budget); turning in
    place is not frozen; off (0), the point stays."""
    arena = make_arena(boxes=[(2.0, 0.0, 0.1, 1.0, 0.0)], half=6.0)
    still = ConstantPolicy((-1.0, 0.0))  # v = 0, omega = 0
    picks = {}
    for freeze in (0, 4):
        env, ltp = ltp_env(arena, (-3.0, 0.0, 0.0), (4.0, 0.0),
                           config=LTPConfig(step_budget=80, freeze_steps=freeze))
        out = env.rollout(8, still, auto_reset=False, tensordict=env.reset())
        picks[freeze] = out["next", "ltp", "selected"][0]
        assert out["next", "ltp", "engaged"][0].all()
    assert torch.equal(picks[0], picks[0][:1].expand(8, 2))  # off: the same point all along
    changed = (picks[4] != picks[4][0]).any(-1)
    # the reset selects it, steps 1-4 (rows 0-3) count to 4, step 5 gives it up
    assert not changed[:4].any() and changed[4]
    turning = ConstantPolicy((-1.0, 1.0))  # v = 0, omega at its maximum: turning in place
    env, ltp = ltp_env(arena, (-3.0, 0.0, 0.0), (4.0, 0.0),
                       config=LTPConfig(step_budget=80, freeze_steps=4, freeze_turn=0.25))
    counts = []
    out = env.rollout(8, turning, auto_reset=False, tensordict=env.reset(),
                      callback=lambda *_: counts.append(int(ltp._still.max())))
    assert float(out["next", "pose"][0, -1, 2]) > 0.5  # it did turn
    assert max(counts) < 4
    with pytest.raises(ValueError, match="freeze_distance"):
        LTPConfig(freeze_distance=0.0)


def _guided_u_trap(operator_map: str, ltp_when: str = "always",
                   ltp_config: LTPConfig | None = None, ltp_margin: float = 0.0,
                   ltp_sight: bool = False, alert_window: int | None = None,
                   ltp_rank: str = "goal"):
    """A U-trap open to the left, the goal behind its closed end, the robot inside looking
    out; LTPs with a simulated person choosing them on ``operator_map`` every step; with
    ``alert_window``, the console's stagnation alert on that window."""
    from hmrl.human import (
        HMCDMFusion,
        HumanInput,
        MachineWeight,
        SimulatedOperator,
        alert_detector,
    )
    from hmrl.human.operators import SimulatedOperatorConfig

    arena = make_arena(boxes=[(1.0, 0.0, 0.1, 1.5, 0.0), (0.0, 1.5, 1.0, 0.1, 0.0),
                              (0.0, -1.5, 1.0, 0.1, 0.0)], half=6.0)
    operator = SimulatedOperator(SimulatedOperatorConfig(
        map=operator_map, bout_probability=0.0, alert_response=0.0, ltp_guidance=True,
        ltp_decision_every=1, ltp_error_rate=0.0, ltp_when=ltp_when, ltp_margin=ltp_margin,
        ltp_sight=ltp_sight, ltp_rank=ltp_rank))
    weight = MachineWeight()
    base = fixed_env(arena, (-0.3, 0.0, math.pi), (4.0, 0.0))
    alert = [] if alert_window is None else [alert_detector(alert_window)]
    env = TransformedEnv(base, Compose(LTPGoal(ltp_config or LTPConfig(enabled=True)),
                                       nav_observation(),
                                       LocalOptimumDetector(), *alert, HMCDMFusion(weight),
                                       HumanInput(operator, weight)))
    return env, operator


def test_simulated_operator_presses_the_lowest_cost_to_go_candidate():
    env, operator = _guided_u_trap("true")
    td = env.reset()
    td["action"] = torch.tensor([[-1.0, 0.0]])
    out = env.step(td)["next"]
    shown = td["ltp", "candidates"][0][td["ltp", "shown"][0]].double().numpy()
    assert len(shown) >= 2
    field, origin, shape = operator._true_field(0)
    cost = [field[operator._cell(p, origin, shape)] for p in shown]
    best = shown[int(np.argmin(cost))]
    # the heuristic's pick is not the operator's here: the key press overrides it
    np.testing.assert_allclose(out["ltp", "selected"][0].double().numpy(), best, atol=1e-5)
    assert not np.allclose(td["ltp", "selected"][0].double().numpy(), best)
    assert out["ltp", "pressed"].all() and out["ltp", "human"].all()
    assert out["ltp", "override"].all()


def test_the_sight_chooser_ranks_only_points_whose_line_passed_the_test():
    """With ``ltp_sight`` the person passes over the shown points whose straight line failed
    the LTP stage's test (``("ltp", "in_sight")``, set by hand here): it presses the only
    point left, not the one with the lowest cost-to-go."""
    env, operator = _guided_u_trap("true", ltp_sight=True)
    td = env.reset()
    assert td["ltp", "in_sight"].shape == td["ltp", "shown"].shape and td["ltp", "in_sight"].all()
    shown = td["ltp", "candidates"][0][td["ltp", "shown"][0]].double().numpy()
    field, origin, shape = operator._true_field(0)
    best = int(np.argmin([field[operator._cell(p, origin, shape)] for p in shown]))
    selected = td["ltp", "selected"][0].double().numpy()
    other = next(j for j in range(len(shown))
                 if j != best and not np.allclose(shown[j], selected))
    in_sight = torch.zeros_like(td["ltp", "in_sight"])
    in_sight[0, other] = True
    td["ltp", "in_sight"] = in_sight
    td["action"] = torch.tensor([[-1.0, 0.0]])
    out = env.step(td)["next"]
    np.testing.assert_allclose(out["ltp", "selected"][0].double().numpy(), shown[other],
                               atol=1e-5)
    assert out["ltp", "pressed"].all()


def test_evaluation_reports_ltp_use():
    from hmrl.envs import EnvConfig
    from hmrl.envs.config import TerminationConfig
    from hmrl.evaluation import evaluate
    from hmrl.policies import GapFollowerPolicy

    short = EnvConfig(termination=TerminationConfig(max_steps=80))
    result = evaluate(GapFollowerPolicy(), short, epochs=1, episodes_per_epoch=3,
                      num_robots=3, seed=0, ltp=LTPConfig(enabled=True))
    summary = result.summary
    assert 0.0 < summary["ltp_share"] <= 1.0
    assert summary["ltp_human_share"] == 0.0 and summary["ltp_presses"] == 0.0
    assert {"ltp_share", "ltp_presses"} <= set(result.episodes[0])


def test_ltp_goal_on_renamed_keys_with_explicit_sensor():
    from torchrl.envs import RenameTransform

    from hmrl.geometry import beam_angles

    arena = make_arena(boxes=[(2.0, 0.0, 0.1, 1.0, 0.0)], half=6.0)
    base = fixed_env(arena, (-3.0, 0.0, 0.0), (4.0, 0.0), num_robots=2)
    rename = RenameTransform(in_keys=["pose", "goal_xy", ("lidar", "ranges"),
                                      ("nav", "goal_polar")],
                             out_keys=["robot_pose", "target_xy", "scan", "target_polar"],
                             create_copy=True)
    ltp = LTPGoal(LTPConfig(), beam_angles=beam_angles(180), max_range=10.0,
                  pose_key="robot_pose", goal_key="target_xy", ranges_key="scan",
                  goal_polar_key="target_polar", prefix="waypoints")
    env = TransformedEnv(base, Compose(rename, ltp))
    td = env.reset()
    assert td["waypoints", "candidates"].shape == (2, 10, 2)
    torch.testing.assert_close(td["target_polar"],
                               goal_polar(td["robot_pose"], td["waypoints", "selected"]))
    # the original key is untouched: only the renamed copy carries the LTP
    torch.testing.assert_close(td["nav", "goal_polar"], goal_polar(td["pose"], td["goal_xy"]))


@pytest.mark.parametrize("goal_first", [True, False])
def test_goal_in_reach_ends_a_human_choice_unless_configured(goal_first):
    arena = make_arena(boxes=[(0.0, 3.0, 2.0, 0.1, 0.0)], half=6.0)
    env, _ = ltp_env(arena, (0.0, 0.0, 0.0), (2.0, 0.3),
                     config=LTPConfig(goal_over_human=goal_first))
    td = env.reset()
    assert not td["ltp", "engaged"].any() and td["ltp", "shown"][0, 0]  # the goal drives
    td["action"] = torch.tensor([[-1.0, 0.0]])
    td["human", "ltp_choice"] = torch.tensor([[0]])
    out = env.step(td)["next"]
    assert bool(out["ltp", "pressed"][0])
    assert bool(out["ltp", "engaged"][0]) is not goal_first
    assert bool(out["ltp", "human"][0]) is not goal_first


def _cast(origin, beams, segments, max_range=10.0):
    """Ranges of ``beams`` (rad, heading 0) from ``origin`` against wall ``segments``."""
    out = np.full(len(beams), max_range)
    for k, a in enumerate(beams.tolist()):
        d = np.array([math.cos(a), math.sin(a)])
        for p, q in segments:
            p, q = np.asarray(p, float), np.asarray(q, float)
            e = q - p
            den = d[0] * -e[1] + e[0] * d[1]
            if abs(den) < 1e-12:
                continue
            w = p - origin
            t = (w[0] * -e[1] + e[0] * w[1]) / den
            u = (d[0] * w[1] - d[1] * w[0]) / den
            if t > 0 and 0 <= u <= 1:
                out[k] = min(out[k], t)
    return torch.tensor(out[None], dtype=torch.float64)


def _segment_distance(point, a, b):
    """Distance (m) from ``point`` to the segment a-b."""
    point, a, b = (np.asarray(x, float) for x in (point, a, b))
    t = np.clip(np.dot(point - a, b - a) / np.dot(b - a, b - a), 0, 1)
    return float(np.linalg.norm(point - (a + t * (b - a))))


BEAMS_181 = torch.linspace(-math.pi / 2, math.pi / 2, 181, dtype=torch.float64)
ORIGIN = torch.zeros(1, 3, dtype=torch.float64)
# a wall at x = 3 m with a 0.9 m door (y 0.5 .. 1.4), a far wall at x = 8 m
DOOR = [((3, -20), (3, 0.5)), ((3, 1.4), (3, 20)), ((8, -6), (8, 6))]


def test_opening_points_sit_in_the_door_where_the_papers_graze_the_jamb():
    from hmrl.ltp import opening_candidates

    ranges = _cast(np.zeros(2), BEAMS_181, DOOR)
    ours, ok = opening_candidates(ranges, BEAMS_181, ORIGIN, 1.5, 10.0)
    paper, paper_ok = gap_candidates(ranges, BEAMS_181, ORIGIN, 1.5, 10.0)
    assert ok.tolist() == paper_ok.tolist() and int(ok.sum()) == 2  # the door's two edges
    jambs = ((3, 0.5), (3, 1.4))
    for point in ours[ok].tolist():  # both at the door's centre, 0.45 m from each jamb
        np.testing.assert_allclose(point, (3.0, 0.95), atol=0.03)
        # and the straight drive there keeps clear of both jambs (collision at 0.35 m)
        assert min(_segment_distance(j, (0, 0), point) for j in jambs) > 0.4
    for point in paper[paper_ok].tolist():  # the paper's: the drive grazes a jamb
        assert min(_segment_distance(j, (0, 0), point) for j in jambs) < 0.1


def test_opening_point_beside_a_free_edge_and_none_in_a_dead_end():
    from hmrl.ltp import opening_candidates

    # a wall ending at (2, 0) with nothing beyond it: 1 m beside the end, into the gap
    ranges = _cast(np.zeros(2), BEAMS_181, [((2, -20), (2, 0))])
    xy, ok = opening_candidates(ranges, BEAMS_181, ORIGIN, 1.5, 10.0, max_offset=1.0)
    assert int(ok.sum()) == 1
    np.testing.assert_allclose(xy[ok][0].tolist(), (2.0, 1.0), atol=0.05)
    # inside a closed U (a dead end) no gap, so no point, with either placement
    dead_end = [((-1, -1), (2, -1)), ((2, -1), (2, 1)), ((2, 1), (-1, 1))]
    ranges = _cast(np.zeros(2), BEAMS_181, dead_end)
    assert not opening_candidates(ranges, BEAMS_181, ORIGIN, 1.5, 10.0)[1].any()
    assert not gap_candidates(ranges, BEAMS_181, ORIGIN, 1.5, 10.0)[1].any()


def test_unknown_gap_target_is_refused():
    with pytest.raises(ValueError, match="gap_target"):
        LTPConfig(gap_target="centre")


@pytest.mark.parametrize("release", [True, False])
def test_stalled_engagement_waits_for_a_stall(release):
    """engage=stalled: the goal drives until the robot has made no new progress of
    stall_progress m for stall_steps steps; then LTPs drive until the next new progress
    (stall_release) or for the rest of the episode; a reset disarms them."""
    arena = make_arena(boxes=[(2.0, 0.0, 0.1, 1.0, 0.0)], half=6.0)
    config = LTPConfig(engage="stalled", stall_steps=5, stall_progress=0.2,
                       stall_release=release)
    env, _ = ltp_env(arena, (-3.0, 0.0, 0.0), (4.0, 0.0), config=config)
    td = env.reset()
    # the wall hides the goal: with engage=always an LTP would drive now (test above)
    assert not td["ltp", "engaged"].any() and not td["ltp", "armed"].any()
    assert (td["ltp", "count"] > 0).all()  # the memory is built all the same
    torch.testing.assert_close(td["nav", "goal_polar"], td["ltp", "global_goal_polar"])
    armed = []
    for _ in range(7):  # standing still: no progress
        td["action"] = torch.tensor([[-1.0, 0.0]])
        td = env.step(td)["next"]
        armed.append(bool(td["ltp", "armed"][0]))
    # steps since the last progress: 1, 2, ..., armed from the 5th on
    assert armed == [False, False, False, False, True, True, True]
    assert td["ltp", "engaged"].all()
    torch.testing.assert_close(td["nav", "goal_polar"],
                               goal_polar(td["pose"], td["ltp", "selected"]))
    start = td["pose"][0, 0].item()
    for _ in range(3):  # straight at the goal (the wall is 4.5 m ahead): 0.3 m of progress
        td["action"] = torch.tensor([[1.0, 0.0]])
        td = env.step(td)["next"]
    assert td["pose"][0, 0].item() - start == pytest.approx(0.3, abs=0.01)
    assert bool(td["ltp", "armed"][0]) is not release
    assert not env.reset()["ltp", "armed"].any()


def test_progress_towards_the_goal_restarts_the_stall_count():
    arena = make_arena(half=6.0)
    config = LTPConfig(engage="stalled", stall_steps=3, stall_progress=0.2)
    env, transform = ltp_env(arena, (-5.0, 0.0, 0.0), (5.0, 0.0), config=config)
    td = env.reset()
    for _ in range(20):  # full speed at the goal: 0.1 m per step, progress every 2-3 steps
        td["action"] = torch.tensor([[1.0, 0.0]])
        td = env.step(td)["next"]
        assert not td["ltp", "armed"].any()
    assert int(transform._since[0]) < 3
    with pytest.raises(ValueError, match="ltp.engage"):
        LTPConfig(engage="sometimes")



@pytest.mark.parametrize("still_steps", [0, 4])
def test_standing_in_one_place_stalls_with_still_steps(still_steps):
    """still_steps: turning in place for that many steps arms the LTPs long before
    stall_steps of no progress would; once armed they stay armed when the robot drives off
    (no longer still) until it makes new progress; 0 leaves the progress rule alone."""
    arena = make_arena(half=6.0)
    config = LTPConfig(engage="stalled", stall_steps=50, stall_progress=0.2,
                       still_steps=still_steps, still_distance=0.1)
    env, _ = ltp_env(arena, (-3.0, 0.0, 0.0), (4.0, 0.0), config=config)
    td = env.reset()
    armed = []
    for _ in range(16):  # turning in place at 1 rad/s to face +y
        td["action"] = torch.tensor([[-1.0, 1.0]])
        td = env.step(td)["next"]
        armed.append(bool(td["ltp", "armed"][0]))
    assert td["pose"][0, :2].tolist() == pytest.approx([-3.0, 0.0], abs=1e-6)
    if still_steps:
        assert armed == [False] * 3 + [True] * 13
    else:
        assert not any(armed)
    for _ in range(5):  # drives 0.5 m along +y: no longer still, no progress to the goal
        td["action"] = torch.tensor([[1.0, 0.0]])
        td = env.step(td)["next"]
        assert bool(td["ltp", "armed"][0]) is bool(still_steps)
    for _ in range(20):  # turns back and drives at the goal: new progress disarms them
        td["action"] = torch.tensor([[1.0, -1.0]] if td["pose"][0, 2] > 0.05 else [[1.0, 0.0]])
        td = env.step(td)["next"]
    assert not td["ltp", "armed"].any()
    with pytest.raises(ValueError, match="ltp.still_distance"):
        LTPConfig(still_distance=0.0)

@pytest.mark.parametrize("goal_turn", [0.0, 0.3])
def test_turning_towards_a_goal_behind_is_not_a_stall_with_stall_goal_turn(goal_turn):
    """stall_goal_turn: a robot turning in place towards a goal behind it pauses both stall
    counts (no arming, however long the turn); turning away from the goal still stalls at
    the usual pace; 0 leaves both rules as they were."""
    arena = make_arena(half=6.0)
    config = LTPConfig(engage="stalled", stall_steps=5, stall_progress=0.2, still_steps=4,
                       stall_goal_turn=goal_turn)
    env, transform = ltp_env(arena, (-3.0, 0.0, math.pi), (4.0, 0.0), config=config)
    td = env.reset()
    armed = []
    for _ in range(29):  # turning in place at 1 rad/s from facing away to facing the goal
        td["action"] = torch.tensor([[-1.0, 1.0]])
        td = env.step(td)["next"]
        armed.append(bool(td["ltp", "armed"][0]))
    assert abs(float(td["ltp", "global_goal_polar"][0, 1])) < 0.4
    if goal_turn:
        assert not any(armed)
        assert int(transform._since[0]) <= 2  # the step of latency and the last one
    else:
        assert armed[3:] == [True] * 26
    env2, _ = ltp_env(arena, (-3.0, 0.0, 0.0), (4.0, 0.0), config=config)
    td = env2.reset()
    armed = []
    for _ in range(8):  # turning away from the goal ahead
        td["action"] = torch.tensor([[-1.0, 1.0]])
        td = env2.step(td)["next"]
        armed.append(bool(td["ltp", "armed"][0]))
    assert armed == [False] * 3 + [True] * 5
    with pytest.raises(ValueError, match="ltp.stall_goal_turn"):
        LTPConfig(stall_goal_turn=-0.1)


# walls 1.7 m ahead: just beyond the 1.5 m of a free close-range sector, so its point lies
# 0.2 m from the wall. A 0.9 m door (y 0.5 .. 1.4); an inside corner; a dead end 2.4 m wide.
NEAR_DOOR = [((1.7, -20), (1.7, 0.5)), ((1.7, 1.4), (1.7, 20)), ((8, -6), (8, 6))]
CORNER = [((-5, -0.8), (1.7, -0.8)), ((1.7, -0.8), (1.7, 6))]
DEAD_END = [((-1, -1.2), (1.7, -1.2)), ((1.7, -1.2), (1.7, 1.2)), ((1.7, 1.2), (-1, 1.2))]


@pytest.mark.parametrize("walls", [NEAR_DOOR, CORNER, DEAD_END],
                         ids=["door", "corner", "dead_end"])
def test_pulled_back_candidates_keep_their_clearance_from_every_wall(walls):
    from hmrl.ltp import endpoints, pull_back

    ranges = _cast(np.zeros(2), BEAMS_181, walls)
    parts = [sector_candidates(ranges, BEAMS_181, ORIGIN, math.pi / 3, 1.5, 10),
             sector_candidates(ranges, BEAMS_181, ORIGIN, math.pi / 6, 2.5, 10),
             gap_candidates(ranges, BEAMS_181, ORIGIN, 1.5, 10.0)]
    xy = torch.cat([p[0] for p in parts], 1)
    ok = torch.cat([p[1] for p in parts], 1)
    hits = endpoints(ranges, BEAMS_181, ORIGIN)
    moved, kept = pull_back(xy, ORIGIN[:, None, :2], hits, ranges < 9.999, 0.5)

    def clearance(point):
        return min(_segment_distance(point, a, b) for a, b in walls)

    before = [clearance(p) for p in xy[ok].tolist()]
    after = [clearance(p) for p in moved[ok & kept].tolist()]
    assert after and min(after) >= 0.5 - 0.03  # returns are 1 deg apart: a few cm between
    assert min(before) < 0.5  # without the pull-back some would sit against a wall
    # a point that kept its clearance is not moved; moved points lie on the robot's line
    unmoved = [c >= 0.5 + 0.03 for c in before]
    for p, q, stays in zip(xy[ok].tolist(), moved[ok].tolist(), unmoved, strict=True):
        if stays:
            np.testing.assert_allclose(p, q)
        assert abs(p[0] * q[1] - p[1] * q[0]) < 1e-9  # collinear with the robot at 0


def test_pull_back_in_the_transform_leaves_no_new_point_near_a_return():
    arena = make_arena(boxes=[(2.0, 0.0, 0.1, 1.0, 0.0), (0.0, 2.2, 3.0, 0.1, 0.0)], half=6.0)
    env, transform = ltp_env(arena, (0.0, 0.0, 0.0), (4.0, 0.0),
                             config=LTPConfig(pull_back=True, obstacle_clearance=0.5))
    env.reset()
    mem = transform.memory
    points = mem.xy[0][mem.valid[0]].numpy()
    assert len(points) > 3
    assert arena.clearance(points).min() >= 0.5 - 0.03


def test_while_the_goal_drives_the_policy_sees_exactly_the_plain_observation():
    """engage=stalled before any stall: the observation is the plain stack's, bit for bit
    (so the same policy drives the same episode until LTPs engage)."""
    arena = make_arena(boxes=[(0.0, 2.0, 3.0, 0.1, 0.0)], half=6.0)
    plain = TransformedEnv(fixed_env(arena, (-4.0, 0.0, 0.3), (4.5, -0.5)),
                           Compose(nav_observation(), LocalOptimumDetector()))
    env, _ = ltp_env(arena, (-4.0, 0.0, 0.3), (4.5, -0.5),
                     config=LTPConfig(engage="stalled", stall_steps=30))
    a, b = plain.reset(), env.reset()
    for _ in range(40):
        assert torch.equal(a["observation"], b["observation"])
        assert not b["ltp", "engaged"].any()
        action = torch.tensor([[0.8, -0.1]])
        a["action"], b["action"] = action, action.clone()
        a, b = plain.step(a)["next"], env.step(b)["next"]


@pytest.mark.parametrize("ltp_when", ["always", "stalled"])
def test_the_chooser_steps_in_only_while_ltps_may_drive_when_asked(ltp_when):
    """ltp_when=stalled: no key press while the goal drives (LTPs not armed), then presses
    once the robot has stalled (here: standing still for stall_steps)."""
    config = LTPConfig(enabled=True, engage="stalled", stall_steps=3)
    env, _ = _guided_u_trap("true", ltp_when, config)
    td = env.reset()
    pressed, armed = [], []
    for _ in range(6):
        td["action"] = torch.tensor([[-1.0, 0.0]])  # v = 0: no progress towards the goal
        td = env.step(td)["next"]
        pressed.append(bool(td["ltp", "pressed"].any()))
        armed.append(bool(td["ltp", "armed"].any()))
    assert armed == [False, False, True, True, True, True]
    if ltp_when == "always":
        assert pressed[0]
    else:
        assert not any(pressed[:3]) and any(pressed[3:])


def test_the_route_chooser_adds_the_way_to_the_point():
    """ltp_rank=route: the person presses the shown point with the least straight-line
    distance from the robot plus cost-to-go, not the least cost-to-go alone."""
    picks = {}
    for rank in ("goal", "route"):
        env, operator = _guided_u_trap("true", ltp_rank=rank)
        td = env.reset()
        td["action"] = torch.tensor([[-1.0, 0.0]])
        out = env.step(td)["next"]
        shown = td["ltp", "candidates"][0][td["ltp", "shown"][0]].double().numpy()
        field, origin, shape = operator._true_field(0)
        cost = np.array([field[operator._cell(p, origin, shape)] for p in shown])
        here = td["pose"][0, :2].double().numpy()
        if rank == "route":
            cost = cost + np.linalg.norm(shown - here, axis=-1)
        np.testing.assert_allclose(out["ltp", "selected"][0].double().numpy(),
                                   shown[int(np.argmin(cost))], atol=1e-5)
        picks[rank] = out["ltp", "selected"][0].double().numpy()
    assert not np.allclose(picks["goal"], picks["route"])  # the case tells them apart
    with pytest.raises(ValueError, match="ltp_rank"):
        from hmrl.human.operators import SimulatedOperatorConfig

        SimulatedOperatorConfig(ltp_rank="shortest")


def test_the_alert_chooser_presses_only_while_the_console_alert_is_raised():
    """ltp_when=alert: LTPs drive from the first step, but the person presses only once the
    stagnation alert is up (the robot standing still for the 4-step alert window)."""
    env, _ = _guided_u_trap("true", "alert", alert_window=4)
    td = env.reset()
    pressed, alert = [], []
    for _ in range(8):
        td["action"] = torch.tensor([[-1.0, 0.0]])  # v = 0: standing still
        td = env.step(td)["next"]
        pressed.append(bool(td["ltp", "pressed"].any()))
        alert.append(bool(td["human", "alert"].any()))
    first = alert.index(True)
    assert not any(pressed[:first + 1]) and any(pressed[first + 1:])  # it sees last step's alert
    env, _ = _guided_u_trap("true", "alert")  # no alert in the stack: a clear error
    td = env.reset()
    td["action"] = torch.tensor([[-1.0, 0.0]])
    with pytest.raises(KeyError, match="ltp_when=alert needs the stagnation alert"):
        env.step(td)


@pytest.mark.parametrize("margin", [0.0, 50.0])
def test_the_chooser_leaves_a_good_enough_target_alone(margin):
    """ltp_margin: while an LTP drives, the person presses only when the best shown point
    is more than the margin nearer the goal (cost-to-go) than the one driven to."""
    env, operator = _guided_u_trap("true", ltp_margin=margin)
    td = env.reset()
    assert td["ltp", "engaged"].all()
    td["action"] = torch.tensor([[-1.0, 0.0]])
    out = env.step(td)["next"]
    field, origin, shape = operator._true_field(0)
    driven = field[operator._cell(td["ltp", "selected"][0].double().numpy(), origin, shape)]
    shown = td["ltp", "candidates"][0][td["ltp", "shown"][0]].double().numpy()
    gain = driven - min(field[operator._cell(p, origin, shape)] for p in shown)
    assert 0 < gain < 50.0  # the heuristic's target is worse, by less than 50 m
    assert bool(out["ltp", "pressed"].all()) == (margin == 0.0)


def test_the_sensor_map_chooser_uses_only_what_the_lidar_revealed():
    """human.simulated.map=sensor: the LTP chooser ranks by cost-to-go on the revealed map,
    so a wall it has not seen (behind the robot) does not count; the true map's does."""
    env, operator = _guided_u_trap("sensor")
    td = env.reset()
    td["action"] = torch.tensor([[-1.0, 0.0]])
    out = env.step(td)["next"]
    seen, origin, shape = operator._seen_field(0)
    true, _, _ = operator._true_field(0)
    wall = operator._cell((1.0, 0.0), origin, shape)  # the closed end, behind the robot
    assert np.isfinite(seen[wall]) and not np.isfinite(true[wall])
    shown = td["ltp", "candidates"][0][td["ltp", "shown"][0]].double().numpy()
    cost = [seen[operator._cell(p, origin, shape)] for p in shown]
    np.testing.assert_allclose(out["ltp", "selected"][0].double().numpy(),
                               shown[int(np.argmin(cost))], atol=1e-5)


def test_revealed_map_marks_returns_and_drops_those_off_the_grid():
    from hmrl.ltp.revealed import mark_returns

    seen = torch.zeros(2, 4, 4, dtype=torch.bool)
    origin = torch.tensor([[0.0, 0.0], [-2.0, -2.0]])
    returns = torch.tensor([[[0.5, 1.5], [3.9, 0.1], [4.1, 0.0]],
                            [[-1.9, -1.9], [0.0, 0.0], [5.0, 5.0]]])
    ok = torch.tensor([[True, True, True], [True, False, True]])
    assert mark_returns(seen, origin, 1.0, returns, ok).tolist() == [True, True]
    assert mark_returns(seen, origin, 1.0, returns, ok).tolist() == [False, False]  # seen
    expected = torch.zeros_like(seen)
    expected[0, 1, 0] = expected[0, 0, 3] = True  # (x 0.5, y 1.5) is row 1, column 0
    expected[1, 0, 0] = True  # the max-range reading and the one off the grid are dropped
    assert torch.equal(seen, expected)


def test_path_field_goes_round_a_seen_wall_and_inflation_closes_a_narrow_passage():
    from hmrl.ltp.revealed import path_field

    seen = np.zeros((5, 5), dtype=bool)
    seen[0:4, 2] = True  # a wall from the top down to row 3; row 4 stays open
    field = path_field(seen, (0, 4), 1.0, inflation=0.0)
    # (0, 0) -> down the left side, through (4, 2), up the right side: 4 straight + 4 diagonal
    assert field[0, 0] == pytest.approx(4 + 4 * math.sqrt(2))
    assert field[0, 3] == pytest.approx(1.0)
    assert math.isinf(field[1, 2])
    # grown by one cell, the wall closes the one-cell gap at row 4: no path from the left
    closed = path_field(seen, (0, 4), 1.0, inflation=1.0)
    assert math.isinf(closed[0, 0])
    assert closed[0, 4] == 0.0 and math.isfinite(closed[1, 4])  # the goal's corner stays free


def test_path_goal_distance_falls_back_to_the_straight_line():
    from hmrl.ltp.revealed import path_goal_distance

    field = torch.full((2, 3, 3), torch.inf)
    field[0, 0, 0], field[0, 1, 1] = 7.0, 2.0
    origin = torch.zeros(2, 2)
    goal = torch.tensor([[2.5, 2.5], [0.0, 0.0]])
    xy = torch.tensor([[[0.5, 0.5], [1.5, 1.5], [2.5, 0.5], [9.0, 9.0]]] * 2)
    d = path_goal_distance(field, origin, 1.0, xy, goal, torch.tensor([True, False]), 100.0)
    straight = torch.linalg.vector_norm(goal[:, None] - xy, dim=-1)
    torch.testing.assert_close(d[0, :2], torch.tensor([7.0, 2.0]))
    assert d[0, 2] == pytest.approx(float(straight[0, 2]) + 100.0)  # the map shows no path
    assert d[0, 3] == pytest.approx(float(straight[0, 3]))  # off the grid
    torch.testing.assert_close(d[1], straight[1])  # no field yet: the straight line


@pytest.mark.parametrize("goal_distance", ["euclidean", "revealed"])
def test_revealed_map_ranks_a_point_behind_a_seen_wall_after_one_outside(goal_distance):
    """In a U open to the left with the goal behind its closed end, the point inside the U is
    nearer the goal in a straight line; along the revealed map the one above the arm is."""
    arena = make_arena(boxes=[(1.0, 0.0, 0.1, 1.5, 0.0), (0.0, 1.5, 1.0, 0.1, 0.0),
                              (0.0, -1.5, 1.0, 0.1, 0.0)], half=6.0)
    config = LTPConfig(enabled=True, goal_distance=goal_distance, w1=0.7, w2=1.3)
    env, transform = ltp_env(arena, (-0.5, 0.0, 0.0), (4.0, 0.0), config=config)
    td = env.reset()  # the robot faces the closed end and sees the U from inside
    inside, outside = [0.3, 0.0], [0.0, 2.4]
    transform.memory.valid[:] = False
    insert_points(transform.memory, torch.tensor([[inside, outside]]),
                  torch.ones(1, 2, dtype=torch.bool), 0.5,
                  near_obstacle=torch.ones(1, 2, dtype=torch.bool))
    td["action"] = torch.zeros(1, 2)
    out = env.step(td)["next"]
    first = out["ltp", "candidates"][0, 0].tolist()
    assert first == pytest.approx(inside if goal_distance == "euclidean" else outside)
    if goal_distance == "revealed":
        from hmrl.ltp.revealed import path_goal_distance

        d_g = path_goal_distance(transform._field, transform._origin, 0.2,
                                 torch.tensor([[inside]]), torch.tensor([[4.0, 0.0]]),
                                 transform._has_field, 24.0)
        assert float(d_g) > math.dist(inside, (4.0, 0.0)) + 3.0  # out of the U and round


def test_revealed_map_state_survives_a_partial_reset_and_a_state_dict():
    config = LTPConfig(enabled=True, goal_distance="revealed")
    env, transform = ltp_env(make_arena(boxes=[(2.0, 1.0, 0.1, 0.5, 0.0)], half=6.0),
                             (0.0, 0.0, 0.0), (3.0, 0.0), n=2, config=config)
    td = env.reset()
    assert transform._seen.shape == (2, 120, 120) and transform._seen.any()
    seen_before = transform._seen[1].clone()
    transform._seen[0, 0, 0] = True
    env.reset(td.set("_reset", torch.tensor([[False], [True]])))
    assert transform._seen[0, 0, 0]  # robot 0 kept its map, robot 1 started again
    assert torch.equal(transform._seen[1], seen_before)
    copy = LTPGoal(config)
    copy.set_extra_state(transform.get_extra_state())
    assert torch.equal(copy._seen, transform._seen)
    assert torch.equal(copy._origin, transform._origin)


def test_revealed_map_config_is_checked():
    with pytest.raises(ValueError, match="goal_distance"):
        LTPConfig(goal_distance="geodesic")
    with pytest.raises(ValueError, match="too many"):
        LTPConfig(map_size=500.0, map_resolution=0.1)


def test_the_sensor_map_chooser_works_without_the_true_geometry(monkeypatch):
    """The non-privileged chooser never reads the arena: with the true map's geometry made
    unreadable it still ranks and presses (the oracle, map=true, cannot)."""
    env, operator = _guided_u_trap("sensor")
    oracle_env, _ = _guided_u_trap("true")
    td, oracle_td = env.reset(), oracle_env.reset()
    arena = env.base_env.scenarios[0].arena

    def no_geometry(*args, **kwargs):
        raise AssertionError("the sensor-map chooser read the true arena")

    monkeypatch.setattr(type(arena), "clearance", no_geometry)
    looks = []
    seen_field = operator._seen_field
    monkeypatch.setattr(operator, "_seen_field", lambda i: looks.append(i) or seen_field(i))
    for _ in range(3):
        td["action"] = torch.tensor([[-1.0, 0.0]])
        td = env.step(td)["next"]
    assert looks == [0, 0, 0]  # it ranked the shown LTPs every step, on its own map
    oracle_td["action"] = torch.tensor([[-1.0, 0.0]])
    with pytest.raises(AssertionError, match="read the true arena"):
        oracle_env.step(oracle_td)


def test_turn_update_starts_keeps_and_ends_a_turn_by_hand():
    """The turn-in-place rule on five hand-set robots: it starts only where an LTP drives,
    the robot has rested long enough and the point is far enough off the heading; it keeps
    its direction, ends within stop_angle, after the goal takes over or at a new target,
    and each target gets one turn."""
    from hmrl.ltp import turn_update

    kw = {"start_angle": 1.0, "stop_angle": 0.3, "start_steps": 5}
    zero = torch.zeros(5)
    no = torch.zeros(5, dtype=torch.bool)
    bearing = torch.tensor([-2.0, 2.0, 2.0, 0.5, 2.0])
    resting = torch.tensor([5, 5, 4, 9, 9])
    engaged = torch.tensor([True, True, True, True, False])
    turning, turned = turn_update(zero, no, bearing, resting, engaged, no, **kw)
    # right turn; left turn; not rested enough; point ahead enough; the goal drives
    assert turning.tolist() == [-1.0, 1.0, 0.0, 0.0, 0.0]
    assert turned.tolist() == [True, True, False, False, False]
    # near +-pi the bearing flips sign: the turn keeps its direction; within 0.3 rad it ends
    turning, turned = turn_update(turning, turned, torch.tensor([3.1, 0.29, 2.0, 0.5, 2.0]),
                                  resting + 1, engaged, no, **kw)
    assert turning.tolist() == [-1.0, 0.0, 1.0, 0.0, 0.0]
    # robot 1 has had its turn for this target: no second one while it rests
    turning, turned = turn_update(turning, turned, torch.tensor([3.1, 2.0, 2.0, 0.5, 2.0]),
                                  resting + 2, engaged, no, **kw)
    assert turning.tolist() == [-1.0, 0.0, 1.0, 0.0, 0.0]
    # a new target for robot 1 allows another turn; the goal taking over ends robot 2's
    engaged = torch.tensor([True, True, False, True, False])
    new = torch.tensor([False, True, False, False, False])
    turning, turned = turn_update(turning, turned, torch.tensor([3.1, 2.0, 2.0, 0.5, 2.0]),
                                  resting + 3, engaged, new, **kw)
    assert turning.tolist() == [-1.0, 1.0, 0.0, 0.0, 0.0]
    assert turned.tolist() == [True, True, False, False, False]


def test_a_robot_at_a_wall_turns_in_place_towards_its_point_and_hands_back():
    """A robot facing a wall 0.9 m ahead, the goal behind it, a policy that stands still:
    with turn_angle the behaviour policy turns it in place (v = 0) towards the LTP in force
    until that point is within turn_stop ahead, then the policy's own action is executed
    again; with turn_angle = 0 nothing turns and ("ltp", "turn") stays 0."""
    from hmrl.ltp import TurnInPlace

    arena = make_arena(boxes=[(1.0, 0.0, 0.1, 3.0, 0.0)], half=6.0)
    still = ConstantPolicy((-1.0, 0.0))
    for angle in (0.0, 1.0):
        config = LTPConfig(enabled=True, turn_angle=angle, turn_stop=0.3, turn_steps=3)
        env, _ = ltp_env(arena, (0.0, 0.0, 0.0), (-5.0, 0.0), config=config)
        policy = TurnInPlace(still) if angle else still
        out = env.rollout(30, policy, auto_reset=False, tensordict=env.reset())
        turn = out["next", "ltp", "turn"][0, :, 0]
        action = out["action"][0]
        pose = out["next", "pose"][0]
        assert torch.equal(pose[:, :2], torch.zeros(30, 2))  # v = 0 throughout
        if not angle:
            assert not turn.any() and float(pose[-1, 2]) == 0.0
            continue
        assert out["next", "ltp", "engaged"][0].all()
        on = (turn != 0).nonzero().flatten()
        # rests for 3 steps (the reset's update counts as the first), then turns left
        assert on[0] == 2 and turn[on].eq(1.0).all()
        assert torch.equal(on, torch.arange(2, int(on[-1]) + 1))  # one unbroken turn
        # the executed action is the turn where one was commanded at the step before
        assert action[3:int(on[-1]) + 2].tolist() == [[-1.0, 1.0]] * (int(on[-1]) - 1)
        assert action[int(on[-1]) + 2:].eq(torch.tensor([-1.0, 0.0])).all()
        bearing = out["next", "nav", "goal_polar"][0, :, 1]
        assert abs(float(bearing[-1])) < 0.3 and float(pose[-1, 2]) > 0.9
    with pytest.raises(ValueError, match="turn_angle"):
        LTPConfig(turn_angle=0.2, turn_stop=0.3)


def test_turn_in_place_refuses_an_env_without_the_turn_command():
    from hmrl.ltp import TurnInPlace

    policy = TurnInPlace(ConstantPolicy((0.0, 0.0)))
    from tensordict import TensorDict

    with pytest.raises(KeyError, match="turn_angle > 0"):
        policy(TensorDict({"observation": torch.zeros(1, 24)}, batch_size=[1]))


def test_the_stack_wraps_the_behaviour_policy_only_when_ltps_turn():
    from hmrl.ltp import TurnInPlace
    from hmrl.stack import build_stack

    machine = ConstantPolicy((0.0, 0.0))
    for angle, wrapped in ((0.0, False), (1.0, True)):
        stack = build_stack(2, ltp=LTPConfig(enabled=True, turn_angle=angle), seed=0)
        policy = stack.policy(machine)
        assert isinstance(policy, TurnInPlace) is wrapped
        td = policy(stack.env.reset())
        assert td["action"].shape == (2, 2) and td["ltp", "turn"].shape == (2, 1)
        stack.close()


def test_sweep_is_clear_only_where_the_turn_shows_no_near_seen_cell():
    """One seen cell 0.3 m behind-left of a robot facing +x (bearing ~2.4 rad): a left turn
    of pi brings it into view, a right turn of 1 rad does not, one of pi does; a cell as near
    but ahead is in view already, and one 1.5 m behind is not near."""
    from hmrl.ltp import sweep_is_clear

    res, origin, pose = 0.2, torch.tensor([-3.0, -3.0]), torch.tensor([0.1, 0.1, 0.0])

    def grid(*points):
        seen = torch.zeros(30, 30, dtype=torch.bool)
        for x, y in points:
            seen[int((y + 3.0) // res), int((x + 3.0) // res)] = True
        return seen

    behind_left = grid((-0.1, 0.3))  # cell centre (-0.1, 0.3): 0.28 m away, 2.36 rad
    assert not sweep_is_clear(behind_left, origin, res, pose, +1.0, math.pi, 0.35)
    assert sweep_is_clear(behind_left, origin, res, pose, -1.0, 1.0, 0.35)
    assert not sweep_is_clear(behind_left, origin, res, pose, -1.0, math.pi, 0.35)
    ahead = grid((0.3, 0.1))
    assert sweep_is_clear(ahead, origin, res, pose, +1.0, math.pi, 0.35)
    far_behind = grid((-1.4, 0.1))
    assert sweep_is_clear(far_behind, origin, res, pose, +1.0, math.pi, 0.35)
    assert sweep_is_clear(torch.zeros(30, 30, dtype=torch.bool), origin, res, pose, 1.0,
                          math.pi, 0.35)
    with pytest.raises(ValueError, match="goal_distance=revealed"):
        LTPConfig(turn_angle=1.0, turn_clearance=0.35)


def test_a_blocked_turn_does_not_start_and_its_target_is_given_up():
    """turn_clearance on the transform's own revealed map: a seen cell 0.3 m behind-left
    blocks a left turn of 2 rad; the turn does not start and the target counts as
    unreachable (spent step budget) at the next update, so another point is selected; with
    nothing seen behind the turn starts."""
    arena = make_arena(half=6.0)
    config = LTPConfig(enabled=True, turn_angle=1.5, turn_clearance=0.35,
                       goal_distance="revealed")
    env, ltp = ltp_env(arena, (0.1, 0.1, 0.0), (4.0, 0.0), config=config)
    env.reset()
    pose = torch.tensor([[0.1, 0.1, 0.0]])
    ltp._turning[0] = 1.0
    ltp._clear_turns(pose, torch.tensor([2.0]), torch.tensor([True]))
    assert float(ltp._turning[0]) == 1.0 and int(ltp._steps_on[0]) < config.step_budget
    res, origin = config.map_resolution, ltp._origin[0]
    col, row = torch.floor((torch.tensor([-0.1, 0.3]) - origin) / res).long().tolist()
    ltp._seen[0, row, col] = True
    ltp._clear_turns(pose, torch.tensor([2.0]), torch.tensor([True]))
    assert float(ltp._turning[0]) == 0.0 and int(ltp._steps_on[0]) == config.step_budget


def test_a_collector_stores_the_turn_that_the_env_executed():
    """Algorithm 2 learns from what was executed: with TurnInPlace as the behaviour policy a
    TorchRL collector stores the turn (-1, +-1) wherever the observation commanded one, and
    the robot's heading moved by exactly those turns."""
    from torchrl.collectors import Collector

    from hmrl.ltp import TurnInPlace

    arena = make_arena(boxes=[(1.0, 0.0, 0.1, 3.0, 0.0)], half=6.0)
    config = LTPConfig(enabled=True, turn_angle=1.0, turn_stop=0.3, turn_steps=3)
    env, _ = ltp_env(arena, (0.0, 0.0, 0.0), (-5.0, 0.0), config=config)
    collector = Collector(env, TurnInPlace(ConstantPolicy((-1.0, 0.0))), frames_per_batch=20,
                          total_frames=20, auto_register_policy_transforms=False)
    batch = next(iter(collector))
    collector.shutdown()
    turn, action = batch["ltp", "turn"][0, :, 0], batch["action"][0]
    assert turn.abs().sum() >= 5
    expected = torch.stack((-torch.ones(20), torch.where(turn != 0, turn, 0.0)), -1)
    assert torch.equal(action, expected)
    heading = float(batch["next", "pose"][0, -1, 2])
    assert heading == pytest.approx(0.1 * float(turn.sum()), abs=1e-5)  # w_max 1, dt 0.1


def test_line_clearance_is_the_distance_from_the_segment_by_hand():
    from hmrl.ltp.heuristic import line_clearance

    start = torch.tensor([[0.0, 0.0], [1.0, 1.0]])
    ends = torch.tensor([[[2.0, 0.0], [0.0, 2.0]], [[1.0, 1.0], [4.0, 5.0]]])
    obstacles = torch.tensor([[[1.0, 0.3], [3.0, 0.0]], [[1.0, 2.0], [9.0, 9.0]]])
    valid = torch.tensor([[True, True], [True, False]])
    gap = line_clearance(start, ends, obstacles, valid)
    # row 0: (1, 0.3) lies 0.3 beside the middle of the first segment; from the second one
    # (the y axis up to 2) (1, 0.3) is 1 away and (3, 0) 3 away
    # row 1: a zero-length segment measures from its point; (1, 2) projects onto the
    # segment (1, 1) -> (4, 5) at t = 4/25: the distance is |(1, 2) - (1.48, 1.64)| = 0.6
    torch.testing.assert_close(gap, torch.tensor([[0.3, 1.0], [1.0, 0.6]]))
    none = line_clearance(start, ends, obstacles, torch.zeros_like(valid))
    assert torch.isinf(none).all()


def test_first_in_sight_takes_the_best_clear_point_and_falls_back_to_the_best():
    from hmrl.ltp.heuristic import first_in_sight

    index = torch.tensor([[4, 2, 7], [1, 3, 0], [5, 6, 0], [0, 0, 0]])
    ok = torch.tensor([[True, True, True], [True, True, True], [True, True, False],
                       [False, False, False]])
    clear = torch.tensor([[False, True, True], [False, False, False], [False, False, True],
                          [True, True, True]])
    # the second ranked; none clear -> the best; the clear one is not stored -> the best;
    # nothing stored -> -1
    assert first_in_sight(index, ok, clear).tolist() == [2, 1, 5, -1]


def test_seen_points_are_the_centres_of_the_seen_cells_padded_per_robot():
    from hmrl.ltp.revealed import seen_points

    seen = torch.zeros(3, 4, 4, dtype=torch.bool)
    seen[0, 1, 0] = seen[0, 0, 3] = seen[2, 3, 3] = True
    origin = torch.tensor([[0.0, 0.0], [5.0, 5.0], [-2.0, -2.0]])
    xy, valid = seen_points(seen, origin, 0.5)
    assert xy.shape == (3, 2, 2) and valid.tolist() == [[True, True], [False, False],
                                                        [True, False]]
    # row-major order: cell (0, 3) before (1, 0); (r, c) -> (x, y) = origin + (c, r + .5) res
    torch.testing.assert_close(xy[0], torch.tensor([[1.75, 0.25], [0.25, 0.75]]))
    torch.testing.assert_close(xy[2, 0], torch.tensor([-0.25, -0.25]))
    sub, sub_ok = seen_points(seen, origin, 0.5, rows=torch.tensor([2]))
    assert sub.shape == (1, 1, 2) and sub_ok.all()


@pytest.mark.parametrize("goal_distance", ["euclidean", "revealed"])
def test_sight_clearance_drives_to_the_best_point_it_can_reach_in_a_straight_line(
        goal_distance):
    """A wall ahead ends 0.2 m right of the robot's heading; ranked towards the goal (a small
    w1), the best point is the gap point past the wall's end, whose line grazes it. With
    ``sight_clearance`` the robot drives to the best shown point whose line keeps 0.4 m."""
    from hmrl.ltp.candidates import endpoints
    from hmrl.ltp.heuristic import line_clearance

    arena = make_arena(boxes=[(1.5, 1.4, 0.1, 1.6, 0.0)], half=6.0)
    picked = {}
    for clearance in (0.0, 0.4):
        config = LTPConfig(engage="always", w1=0.1, w2=1.3, sight_clearance=clearance,
                           goal_distance=goal_distance)
        env, transform = ltp_env(arena, (0.0, 0.0, 0.0), (4.0, 1.5), config=config)
        td = env.reset()
        beams, max_range = transform._sensor()
        ranges = td["lidar", "ranges"].float()
        hits = endpoints(ranges, beams, td["pose"].float())
        here = td["pose"][:, :2].float()
        shown = td["ltp", "candidates"][td["ltp", "shown"]][None]
        gaps = line_clearance(here, shown, hits, ranges < max_range - 1e-3)[0]
        selected = td["ltp", "selected"][0]
        picked[clearance] = int(torch.isclose(shown[0], selected).all(-1).nonzero()[0])
        assert td["ltp", "engaged"].all()
        in_sight = td["ltp", "in_sight"][td["ltp", "shown"]]
        if clearance == 0:
            assert gaps[0] < 0.1  # the best point grazes the wall's end
            assert in_sight.all()  # not tested
        else:
            assert gaps[picked[clearance]] >= 0.4
            assert (gaps[:picked[clearance]] < 0.4).all()  # every better one grazes
            if goal_distance == "euclidean":  # the scan alone: the test is these distances
                assert torch.equal(in_sight, gaps >= 0.4)
    assert picked == {0.0: 0, 0.4: picked[0.4]} and picked[0.4] > 0
    with pytest.raises(ValueError, match="ltp.sight_clearance"):
        LTPConfig(sight_clearance=-0.1)


@pytest.mark.parametrize("keep", [False, True])
def test_sight_keep_holds_the_point_in_force_while_its_line_stays_clear(keep):
    """The wall scene above: the robot drives to the best point with a clear line. A better
    ranked point with a clear line appears (put into the memory by hand): without
    ``sight_keep`` the robot switches to it at the next step, with it the point in force
    stays."""
    arena = make_arena(boxes=[(1.5, 1.4, 0.1, 1.6, 0.0)], half=6.0)
    config = LTPConfig(engage="always", w1=0.1, w2=1.3, sight_clearance=0.4, sight_keep=keep)
    env, transform = ltp_env(arena, (0.0, 0.0, 0.0), (4.0, 1.5), config=config)
    td = env.reset()
    first = td["ltp", "selected"][0].clone()
    memory = transform.memory
    free = int((~memory.valid[0]).nonzero()[0])
    better = torch.tensor([3.0, -1.5])  # 0.49 m from the wall's end along the line to it
    memory.xy[0, free], memory.valid[0, free] = better, True
    td["action"] = torch.tensor([[-1.0, 0.0]])  # stand still
    out = env.step(td)["next"]
    shown = out["ltp", "candidates"][0]
    assert torch.isclose(shown, better).all(-1).nonzero()[0] < \
        torch.isclose(shown, first).all(-1).nonzero()[0]  # it ranks above the point in force
    torch.testing.assert_close(out["ltp", "selected"][0], first if keep else better)
