"""The simulated operator's driving in narrow spaces (issue 14): the occupancy-grid sensor
map, the sight pursuit, and whole episodes through a 0.9 m door and an office corridor."""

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


@pytest.mark.parametrize("layout", ["door", "office"])
def test_expert_v2_passes_a_09_m_door_and_an_office_corridor(tmp_path, layout):
    text = DOOR_MAP if layout == "door" else OFFICE_MAP
    for seed in range(3):  # env noise and operator noise differ per seed
        out = _episode(tmp_path, text, "expert_v2", seed)
        assert out["outcome"] == "success", (layout, seed, out["outcome"], out["steps"])
        # it went through the door(s), not round: the path crosses the wall line in the door
        xy = out["poses"][:, :2]
        if layout == "door":  # through the middle: within 0.2 m of the door's centre line
            crossing = xy[np.argmin(np.abs(xy[:, 0]))]
            assert abs(crossing[1] - 1.25) < 0.2, crossing


def _stub_env(bounds=(-5.0, -5.0, 5.0, 5.0), beams: int = 181):
    arena = SimpleNamespace(bounds=bounds)
    return SimpleNamespace(beam_angles=np.linspace(-math.pi / 2, math.pi / 2, beams),
                           num_robots=1, scenarios=[SimpleNamespace(arena=arena)],
                           config=SimpleNamespace(lidar=SimpleNamespace(max_range=10.0),
                                                  robot=SimpleNamespace(w_max=1.0)))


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
