"""The simulated operator's driving in narrow spaces (issue 14): the occupancy-grid sensor
map, the sight pursuit, the safety layer's median and stop turn, the velocity guard, and
whole episodes through a 0.9 m door and an office corridor."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from hmrl.human.operators import SimulatedOperator, SimulatedOperatorConfig

DOOR_MAP = """
name: door
size: [6, 4]                       # [-3, 3] x [-2, 2]
obstacles:                         # a wall at x = 0 with a 0.9 m door at y 0.8 .. 1.7
  - {type: box, center: [0.0, -0.6], size: [0.15, 2.8]}
  - {type: box, center: [0.0, 1.85], size: [0.15, 0.3]}
start: [-2.0, -1.0, 0.0]
goal: [2.0, -1.0]
"""

OFFICE_MAP = """
name: office_corridor
size: [10, 6]                      # [-5, 5] x [-3, 3]
obstacles:                         # a 1.6 m corridor (y -0.8 .. 0.8), 0.9 m doors at both ends
  - {type: box, center: [-4.225, -0.8], size: [1.55, 0.15]}
  - {type: box, center: [1.225, -0.8], size: [7.55, 0.15]}
  - {type: box, center: [-1.225, 0.8], size: [7.55, 0.15]}
  - {type: box, center: [4.225, 0.8], size: [1.55, 0.15]}
  - {type: box, center: [0.0, -2.0], size: [0.15, 2.2]}   # the offices' partition walls
  - {type: box, center: [0.0, 2.0], size: [0.15, 2.2]}
start: [-3.0, -2.0, 1.5707963]
goal: [3.0, 2.0]
"""


def _episode(tmp_path, text: str, preset: str, seed: int) -> dict:
    from hmrl.evaluation import run_episode
    from hmrl.experiment import compose

    path = tmp_path / "map.yaml"
    path.write_text(text)
    cfg = compose(["experiment=human_only", f"human={preset}", f"seed={seed}",
                   f"env.scenario.map_file={path}"])
    return run_episode(cfg, None)


@pytest.mark.parametrize("preset", ["expert_v2", "expert_v3"])
@pytest.mark.parametrize("layout", ["door", "office"])
def test_expert_v2_and_v3_pass_a_09_m_door_and_an_office_corridor(tmp_path, layout, preset):
    text = DOOR_MAP if layout == "door" else OFFICE_MAP
    for seed in range(3):  # env noise and operator noise differ per seed
        out = _episode(tmp_path, text, preset, seed)
        assert out["outcome"] == "success", (layout, seed, out["outcome"], out["steps"])
        # it went through the door(s), not round: the path crosses the wall line in the door
        xy = out["poses"][:, :2]
        if layout == "door":  # through the middle: within 0.2 m of the door's centre line
            crossing = xy[np.argmin(np.abs(xy[:, 0]))]
            assert abs(crossing[1] - 1.25) < 0.2, crossing


def _stub_env(bounds=(-5.0, -5.0, 5.0, 5.0), beams: int = 181):
    arena = SimpleNamespace(bounds=bounds)
    robot = SimpleNamespace(v_max=1.0, w_max=1.0, dt=0.1, radius=0.2)
    return SimpleNamespace(beam_angles=np.linspace(-math.pi / 2, math.pi / 2, beams),
                           num_robots=1, scenarios=[SimpleNamespace(arena=arena)],
                           config=SimpleNamespace(lidar=SimpleNamespace(max_range=10.0),
                                                  robot=robot,
                                                  termination=SimpleNamespace(
                                                      collision_range=0.35)))


def _operator(**overrides) -> SimulatedOperator:
    config = SimulatedOperatorConfig(map="sensor", resolution=0.1, **overrides)
    op = SimulatedOperator(config)
    op.bind(_stub_env())
    op.reset(np.array([0]))
    return op


def _wall_scan(op: SimulatedOperator, distance: float) -> np.ndarray:
    """Ranges (m) from the origin, facing +x, to a wall x = ``distance``."""
    return distance / np.cos(op._beam_angles).clip(1e-3, None)


def test_the_occupancy_map_carves_noisy_short_returns_that_hits_keep():
    pose = np.zeros(3)
    maps = {}
    for update in ("hits", "occupancy"):
        op = _operator(map_update=update, carve_margin=0.1)
        ranges = np.minimum(_wall_scan(op, 2.05), 10.0)
        noisy = ranges.copy()
        centre = len(noisy) // 2
        noisy[centre] = 1.85  # one return 0.2 m short (the noise clip), straight ahead
        assert op._reveal(0, pose, noisy)  # new obstacle cells
        for _ in range(3):  # three clean scans of the same wall
            op._reveal(0, pose, ranges)
        maps[update] = op._hits[0]
    row, short, wall = 50, 68, 70  # cells: y = 0 row, x = 1.85 m, x = 2.05 m
    assert maps["hits"][row, short] and maps["hits"][row, wall]
    assert not maps["occupancy"][row, short] and maps["occupancy"][row, wall]
    # the cells in front of the wall are free, and the wall is one cell thick on the map
    assert not maps["occupancy"][row, :wall].any()


def test_joined_returns_close_a_grazing_wall_but_not_a_passable_opening():
    op = _operator(join_distance=0.7)
    pose = np.zeros(3)
    # two returns 0.5 m apart on one surface, and two 0.9 m apart (a door between them)
    hit = np.zeros(len(op._beam_angles), bool)
    ranges = np.full(len(op._beam_angles), 10.0)
    angle = op._beam_angles
    ranges[100] = 3.0 / math.cos(angle[100])
    ranges[101] = ranges[100] + 0.5  # next beam, 0.5 m farther: the same wall at a grazing angle
    ranges[140] = 2.0
    ranges[141] = 2.9  # 0.9 m farther: not joined
    hit[[100, 101, 140, 141]] = True
    points = op._returns(pose, ranges, hit)
    a, b = (pose[:2] + ranges[k] * np.array([math.cos(angle[k]), math.sin(angle[k])])
            for k in (100, 101))
    between = points[4:]
    assert len(between) > 0
    # every joined point lies on the segment between the two near returns
    t = np.clip((between - a) @ (b - a) / np.dot(b - a, b - a), 0, 1)
    np.testing.assert_allclose(between, a + t[:, None] * (b - a), atol=1e-9)
    c, d = (ranges[k] * np.array([math.cos(angle[k]), math.sin(angle[k])]) for k in (140, 141))
    assert np.linalg.norm(between - (c + d) / 2, axis=1).min() > 0.4  # the 0.9 m gap stays open


def test_new_driving_options_are_validated():
    with pytest.raises(ValueError, match="pursuit"):
        SimulatedOperatorConfig(pursuit="spline")
    with pytest.raises(ValueError, match="map_update"):
        SimulatedOperatorConfig(map_update="bayes")
    with pytest.raises(ValueError, match="squeeze_inflation"):
        SimulatedOperatorConfig(inflation=0.3, squeeze_inflation=0.3)
    with pytest.raises(ValueError, match="carve_margin"):
        SimulatedOperatorConfig(carve_margin=-0.1)
    with pytest.raises(ValueError, match="guard_steps"):
        SimulatedOperatorConfig(guard_steps=-1)
    with pytest.raises(ValueError, match="guard_speeds"):
        SimulatedOperatorConfig(guard_speeds=1)


def test_sight_pursuit_takes_the_farthest_plan_point_it_can_reach_clear_of_a_corner():
    from hmrl.planning import obstacle_distance

    op = _operator(pursuit="sight", pursuit_clearance=0.4)
    res = 0.1
    occupied = np.zeros((100, 100), bool)  # world [-5, 5]^2; a block at x >= 0.5, y <= 0.5
    occupied[:55, 55:] = True
    clearance = obstacle_distance(occupied, res, 1.0)
    op._clearances[0], op._grids[0] = clearance, (clearance > 0.35, (-5.0, -5.0))

    def cell(x, y):
        return int((y + 5.0) / res), int((x + 5.0) / res)

    # open space: a straight plan up the y axis far from the block; the farthest point wins
    pose = np.array([-2.0, -1.0, math.pi / 2])
    path = [cell(-2.0, -1.0 + 0.1 * k) for k in range(9)]
    assert op._in_sight(0, pose, path) == path[-1]
    # round the block's corner (0.5, 0.5): up x = 0, then right along y = 1.0
    pose = np.array([0.0, -0.5, math.pi / 2])
    path = [cell(0.0, -0.5 + 0.1 * k) for k in range(16)] + [cell(0.1 * k, 1.0)
                                                             for k in range(1, 9)]
    chosen = op._in_sight(0, pose, path)
    k = path.index(chosen)
    assert 0 < k < len(path) - 1  # a shortcut, but not the last point round the corner
    target = np.array([(chosen[1] + 0.5) * res - 5.0, (chosen[0] + 0.5) * res - 5.0])
    start, corner = pose[:2], np.array([0.5, 0.5])
    t = np.clip(np.dot(corner - start, target - start) / np.dot(target - start, target - start),
                0, 1)
    assert np.linalg.norm(start + t * (target - start) - corner) > 0.35  # the chord is clear
    # the straight line to the last point would cut the corner
    last = np.array([(path[-1][1] + 0.5) * res - 5.0, (path[-1][0] + 0.5) * res - 5.0])
    t = np.clip(np.dot(corner - start, last - start) / np.dot(last - start, last - start), 0, 1)
    assert np.linalg.norm(start + t * (last - start) - corner) < 0.35


def test_slow_clearance_slows_the_sight_pursuit_near_obstacles_only():
    from hmrl.planning import cost_to_go, obstacle_distance

    res = 0.1
    occupied = np.zeros((100, 100), bool)  # world [-5, 5]^2; a wall along x = 0.5 (column 55)
    occupied[:, 55] = True
    clearance = obstacle_distance(occupied, res, 1.0)
    free = clearance > 0.3
    speeds = {}
    for slow in (0.0, 0.7):
        op = _operator(pursuit="sight", slow_clearance=slow, inflation=0.3)
        op._grids[0], op._clearances[0] = (free, (-5.0, -5.0)), clearance
        for x in (-2.95, 0.05):  # driving straight up, 3.5 m and 0.5 m (5 cells) from the wall
            op.env.scenarios[0].goal = (x, 4.0)
            op._fields[0] = cost_to_go(free, (90, int((x + 5.0) / res)), res)
            speeds[slow, x] = op._pursuit(0, np.array([x, -2.0, math.pi / 2]))[0]
    assert speeds[0.0, -2.95] == speeds[0.7, -2.95] == pytest.approx(0.8)  # cruise speed
    assert speeds[0.0, 0.05] == pytest.approx(0.8)  # off: no slowing by the wall
    assert speeds[0.7, 0.05] == pytest.approx(0.8 * (0.5 - 0.3) / (0.7 - 0.3))  # 0.4 m/s


def test_rollout_runs_the_commands_under_way_first_then_holds_each_candidate():
    from hmrl.planning import rollout

    # 0.1 s periods: first a turn in place of 1 rad/s (under way), then 1 m/s straight or a
    # turn in place of -1 rad/s
    poses = rollout(np.zeros(3), np.array([[0.0, 1.0]]), np.array([[1.0, 0.0], [0.0, -1.0]]),
                    steps=2, dt=0.1)
    assert poses.shape == (2, 2, 3)
    np.testing.assert_allclose(poses[0, 0], [0.1 * math.cos(0.1), 0.1 * math.sin(0.1), 0.1])
    np.testing.assert_allclose(poses[0, 1], [0.2 * math.cos(0.1), 0.2 * math.sin(0.1), 0.1])
    np.testing.assert_allclose(poses[1], [[0.0, 0.0, 0.0], [0.0, 0.0, -0.1]], atol=1e-12)


def test_collision_slack_is_the_front_half_plane_at_the_range_and_all_round_at_the_radius():
    from hmrl.planning import collision_slack

    facing_x = np.zeros(3)
    ahead, behind, beside = [0.3, 0.0], [-0.3, 0.0], [0.0, 0.3]
    assert collision_slack(facing_x, np.array([ahead]), 0.35, 0.2) == pytest.approx(-0.05)
    assert collision_slack(facing_x, np.array([behind]), 0.35, 0.2) == pytest.approx(0.1)
    assert collision_slack(facing_x, np.array([beside]), 0.35, 0.2) == pytest.approx(-0.05)
    # turned round, the point behind is in front
    turned = np.array([0.0, 0.0, math.pi])
    assert collision_slack(turned, np.array([behind]), 0.35, 0.2) == pytest.approx(-0.05)
    # the nearest of several, per pose; no points: unbounded
    poses = np.stack((facing_x, turned))
    points = np.array([[1.0, 0.0], [-0.5, 0.0], [-0.1, 0.25]])
    np.testing.assert_allclose(collision_slack(poses, points, 0.35, 0.2),
                               [min(0.65, math.hypot(0.1, 0.25) - 0.2),
                                min(math.hypot(0.1, 0.25) - 0.35, math.hypot(0.1, 0.25) - 0.2)])
    assert collision_slack(poses, np.zeros((0, 2)), 0.35, 0.2).tolist() == [math.inf] * 2


def test_the_guard_keeps_a_safe_command_and_replaces_a_turn_into_a_jamb_beside_the_robot():
    op = _operator(guard_steps=5)
    res = 0.1
    # a door jamb just passed: one obstacle cell left of the robot and a little behind it,
    # 0.25 m from its centre (outside the lidar's front half-plane, clear of the 0.2 m disc)
    op._hits[0][:] = False
    jamb = (-0.05, 0.25)
    op._hits[0][int((jamb[1] + 5.0) / res), int((jamb[0] + 5.0) / res)] = True
    pose = np.zeros(3)
    straight, right, left = np.array([0.5, 0.0]), np.array([0.0, -1.0]), np.array([0.0, 1.0])
    stop = np.zeros(2)
    np.testing.assert_array_equal(op._guard(0, pose, straight), straight)
    np.testing.assert_array_equal(op._guard(0, pose, stop), stop)
    np.testing.assert_array_equal(op._guard(0, pose, right), right)
    # turning left brings the jamb into the front half-plane within 0.35 m: replaced by the
    # nearest sample whose rollout keeps the rule
    from hmrl.planning import collision_slack, rollout

    chosen = op._guard(0, pose, left)
    assert not np.array_equal(chosen, left)
    points = op._obstacle_points(0, pose[:2], 1.0)
    np.testing.assert_allclose(points, [[jamb[0], jamb[1]]], atol=1e-9)
    slack = collision_slack(rollout(pose, np.zeros((0, 2)), chosen[None], 5, 0.1), points,
                            0.35, 0.2)
    assert slack.min() >= 0.0
    assert collision_slack(rollout(pose, np.zeros((0, 2)), left[None], 5, 0.1), points,
                           0.35, 0.2).min() < 0.0
    # the commands under way count: after two queued left turns (0.2 rad) stopping leaves the
    # jamb in the front half-plane, driving on takes the robot past it
    op._queue[0, 0] = left
    op._queue[0, 1] = left
    assert not np.array_equal(op._guard(0, pose, stop), stop)
    np.testing.assert_array_equal(op._guard(0, pose, straight), straight)


def test_the_safety_median_reads_the_wall_not_the_noisiest_beam():
    op = {m: _operator(safety_distance=0.7, stop_distance=0.45, safety_median=m) for m in (1, 5)}
    ranges = np.full(len(op[1]._beam_angles), 1.0)  # a clear way: 1 m in every direction
    spiky = ranges.copy()
    spiky[[80, 95, 110]] = 0.3  # three single noisy beams 0.7 m short, inside the front cone
    # raw: the shortest beam stops the robot; through the median the way is clear
    assert op[1]._keep_clear(0.8, 0.0, spiky)[0] == 0.0
    assert op[5]._keep_clear(0.8, 0.0, spiky) == (0.8, 0.0)
    # a real obstacle (five neighbouring beams at 0.5 m, to the left) still slows and steers
    # the filtered layer away, by as much as the raw layer on a clean scan
    near = ranges.copy()
    near[100:105] = 0.5
    v, omega = op[5]._keep_clear(0.8, 0.0, near)
    assert (v, omega) == pytest.approx(op[1]._keep_clear(0.8, 0.0, near))
    assert v == pytest.approx(0.8 * (1 - (0.7 - 0.5) / (0.7 - 0.45))) and omega < 0
    with pytest.raises(ValueError, match="safety_median"):
        SimulatedOperatorConfig(safety_median=4)


@pytest.mark.parametrize("stop_turn", ["add", "away"])
def test_stop_turn_away_keeps_turning_when_the_plan_turns_towards_the_obstacle(stop_turn):
    op = _operator(safety_distance=0.7, stop_distance=0.45, stop_turn=stop_turn)
    ranges = np.full(len(op._beam_angles), 2.0)
    ranges[120:125] = 0.4  # a jamb 0.4 m away, 30-34 deg to the left: inside the stop distance
    # the plan turns left, towards it, in place
    v, omega = op._keep_clear(0.0, 1.0, ranges)
    assert v == 0.0
    # add: the plan's +1 rad/s and the full turn away cancel, the robot stands still
    assert omega == (pytest.approx(0.0) if stop_turn == "add" else -1.0)
    # short of the stop distance (closeness 0.4) both slow down and add part of the turn away
    ranges[120:125] = 0.6
    assert op._keep_clear(0.8, 1.0, ranges) == pytest.approx((0.8 * 0.6, 1.0 - 0.4))
