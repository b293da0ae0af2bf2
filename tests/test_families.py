"""The benchmark suite's arena families: deterministic by seed, clear starts and goals,
always solvable, the office's map_server round trip, and the suite metrics by hand."""

import math

import numpy as np
import pytest

from hmrl.envs import ScenarioConfig, load_map, make_scenario_source
from hmrl.envs.families import SUITE_FAMILIES, MapsFolderSource, write_map_server
from hmrl.metrics import circling, spl, stuck_flags, times_trapped
from hmrl.planning import clearance_grid, shortest_path_length

N = 6  # scenarios per family and test


def _draw(family: str, j: int, **kwargs):
    source = make_scenario_source(ScenarioConfig(family=family, **kwargs))
    return source.sample(np.random.default_rng([11, j]))


@pytest.mark.parametrize("family", SUITE_FAMILIES)
def test_each_family_is_deterministic_clear_and_solvable(family):
    for j in range(N):
        a, b = _draw(family, j), _draw(family, j)
        np.testing.assert_array_equal(a.arena.boxes, b.arena.boxes)
        np.testing.assert_array_equal(a.arena.cylinders, b.arena.cylinders)
        assert a.start == b.start and a.goal == b.goal and a.family == family
        clear = a.arena.clearance(np.array([a.start[:2], a.goal[:2]]))
        assert (clear >= 0.6).all(), (family, j, clear)
        # an independent planner run: reachable at the collision distance plus a margin
        again = shortest_path_length(a.arena, a.start, a.goal, 0.4, 0.1)
        assert math.isfinite(again) and again == pytest.approx(a.path_length)
        assert a.path_length >= math.dist(a.start[:2], a.goal[:2]) - 0.15
    assert _draw(family, 0).arena.boxes.tobytes() != _draw(family, 1).arena.boxes.tobytes()


def test_cul_de_sac_blocks_the_straight_line_and_puts_the_goal_far():
    for j in range(N):
        s = _draw("cul_de_sac", j)
        start, goal = np.array(s.start[:2]), np.array(s.goal[:2])
        assert 6.0 - 1e-9 <= np.linalg.norm(goal - start) <= 10.0 + 1e-9
        line = start + np.linspace(0, 1, 200)[:, None] * (goal - start)
        assert (s.arena.clearance(line) < 0).any()  # the trap sits on the way
        assert s.path_length > np.linalg.norm(goal - start) + 0.5  # a detour is needed


def test_clutter_keeps_its_gaps_and_maze_goals_are_far_by_path():
    for j in range(N):
        s = _draw("clutter", j)
        inner = s.arena.boxes[4:]  # after the four boundary walls
        circles = np.vstack((np.c_[inner[:, :2], np.hypot(inner[:, 2], inner[:, 3])],
                             s.arena.cylinders))
        assert 20 <= len(circles) <= 35
        d = np.hypot(*(circles[:, None, :2] - circles[None, :, :2]).transpose(2, 0, 1))
        gaps = d - circles[:, None, 2] - circles[None, :, 2]
        np.fill_diagonal(gaps, np.inf)
        assert gaps.min() >= 0.8 - 1e-9
        m = _draw("maze", j)
        assert m.path_length >= 7.0  # goal cells 8-15 m away by the maze, start/goal jittered


def test_office_map_server_round_trip_reproduces_the_geometry(tmp_path):
    s = _draw("office", 3)
    path = write_map_server(s.arena, tmp_path / "office.yaml", resolution=0.05)
    loaded = load_map(path).arena
    res = 0.05
    original = clearance_grid(s.arena, res) < 0
    region = type(s.arena)(loaded.boxes, loaded.cylinders, s.arena.bounds, "crop")
    again = clearance_grid(region, res) < 0
    np.testing.assert_array_equal(original, again)
    rng = np.random.default_rng(0)
    xmin, ymin, xmax, ymax = s.arena.bounds
    points = rng.uniform((xmin, ymin), (xmax, ymax), size=(500, 2))
    free = s.arena.clearance(points) >= 0  # inside obstacles the decomposition differs
    np.testing.assert_allclose(s.arena.clearance(points[free]), loaded.clearance(points[free]),
                               atol=1e-9)


def test_maps_folder_and_mixed_sources(tmp_path):
    for j in range(2):
        write_map_server(_draw("office", j).arena, tmp_path / f"office{j}.yaml")
    source = MapsFolderSource(str(tmp_path))
    assert len(source.maps) == 2
    names = {source.sample(np.random.default_rng([3, j])).arena.name for j in range(10)}
    assert names == {"office"}
    mixed = make_scenario_source(ScenarioConfig(family="mixed", mix={"maze": 1.0,
                                                                     "rooms": 3.0}))
    drawn = [mixed.sample(np.random.default_rng([5, j])).family for j in range(40)]
    assert set(drawn) == {"maze", "rooms"} and drawn.count("rooms") > drawn.count("maze")
    with pytest.raises(ValueError, match="scenario.mix"):
        ScenarioConfig(family="mixed", mix={"kitchen": 1.0})


def test_times_trapped_counts_occurrences_on_hand_built_trajectories():
    still = np.zeros((121, 2))  # 120 steps without moving
    flags = stuck_flags(still)
    assert not flags[:49].any() and flags[49:].all() and times_trapped(flags) == 1
    # stuck, escape (1 m in a step), stuck again: two occurrences
    xy = np.vstack((np.zeros((80, 2)), np.tile([1.0, 0.0], (80, 1))))
    flags = stuck_flags(xy)
    assert times_trapped(flags) == 2
    moving = np.c_[np.arange(200) * 0.05, np.zeros(200)]  # 0.05 m a step: never stuck
    assert times_trapped(stuck_flags(moving)) == 0


def test_spl_and_circling_by_hand():
    assert spl(True, 8.0, 10.0) == pytest.approx(0.8)
    assert spl(True, 8.0, 7.5) == 1.0  # the grid path bounds the true one from above
    assert spl(False, 8.0, 8.0) == 0.0
    assert circling("timeout", 0.6) and not circling("timeout", 2.0)
    assert not circling("success", 0.1)
