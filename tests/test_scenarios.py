import math

import numpy as np
import pytest
from PIL import Image

from hmrl.envs import LidarNavEnv, MapError, ProceduralArena, ScenarioConfig, ScenarioError
from hmrl.envs.scenarios import FixedMapSource, load_map, make_scenario_source, occupancy_to_boxes

from .conftest import exact_config


def test_procedural_scenarios_respect_clearances_and_distance():
    cfg = ScenarioConfig()
    src = ProceduralArena(cfg)
    rng = np.random.default_rng(0)
    for _ in range(50):
        sc = src.sample(rng)
        assert sc.arena.clearance(sc.start[:2]) >= cfg.start_clearance
        assert sc.arena.clearance(sc.goal) >= cfg.goal_clearance
        assert math.dist(sc.start[:2], sc.goal) >= cfg.min_start_goal_distance
        half = cfg.arena_size / 2
        assert all(abs(v) < half for v in (*sc.start[:2], *sc.goal))
        # walls + 2 U-traps (3 boxes) + 2 L-walls (2 boxes) + 4 boxes; 3 cylinders
        assert sc.arena.boxes.shape == (4 + 6 + 4 + 4, 5)
        assert sc.arena.cylinders.shape == (3, 3)


def test_procedural_scenarios_are_seeded():
    a = ProceduralArena().sample(np.random.default_rng(7))
    b = ProceduralArena().sample(np.random.default_rng(7))
    c = ProceduralArena().sample(np.random.default_rng(8))
    np.testing.assert_array_equal(a.arena.boxes, b.arena.boxes)
    assert a.start == b.start and a.goal == b.goal
    assert not np.array_equal(a.arena.boxes, c.arena.boxes)


def test_impossible_procedural_config_fails_clearly():
    with pytest.raises(ScenarioError, match="could not place"):
        ProceduralArena(ScenarioConfig(num_boxes=40, max_tries=5)).sample(
            np.random.default_rng(0))
    with pytest.raises(ValueError, match="min_start_goal_distance"):
        ScenarioConfig(min_start_goal_distance=20.0)
    with pytest.raises(ValueError, match="box_size"):
        ScenarioConfig(box_size=(1.0, 0.5))


def test_primitive_yaml_map(tmp_path):
    path = tmp_path / "room.yaml"
    path.write_text("""
name: room
size: [6, 4]
obstacles:
  - {type: box, center: [0, 0], size: [1, 2], yaw: 0.5}
  - {type: cylinder, center: [2, 1], radius: 0.3}
start: [-2, -1, 0]
goal: [2.0, -1.2]
""")
    fm = load_map(path)
    assert fm.arena.name == "room" and fm.start == (-2.0, -1.0, 0.0) and fm.goal == (2.0, -1.2)
    assert fm.arena.bounds == (-3.0, -2.0, 3.0, 2.0)
    assert fm.arena.boxes.shape == (1 + 4, 5) and fm.arena.cylinders.shape == (1, 3)
    np.testing.assert_allclose(fm.arena.boxes[0], [0, 0, 0.5, 1.0, 0.5])
    # usable by the env through the config alone
    env = LidarNavEnv(2, exact_config(scenario=ScenarioConfig(map_file=str(path))), seed=0)
    td = env.reset()
    np.testing.assert_allclose(td["pose"].numpy(), [[-2, -1, 0]] * 2)


def test_map_server_map(tmp_path):
    # 40 x 20 cells of 0.1 m: free inside, one occupied block, border occupied
    img = np.full((20, 40), 254, dtype=np.uint8)
    img[0, :] = img[-1, :] = 0
    img[:, 0] = img[:, -1] = 0
    img[5:10, 20:25] = 0  # rows 5-9 from the top, columns 20-24
    img[15, 5] = 205  # unknown -> treated as an obstacle
    Image.fromarray(img).save(tmp_path / "floor.pgm")
    (tmp_path / "floor.yaml").write_text(
        "image: floor.pgm\nresolution: 0.1\norigin: [-2.0, -1.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    fm = load_map(tmp_path / "floor.yaml")
    arena = fm.arena
    assert arena.bounds == pytest.approx((-2.0, -1.0, 2.0, 1.0))
    # the block spans x in [-2 + 2.0, -2 + 2.5] and y in [-1 + (20-10)*0.1, -1 + (20-5)*0.1]
    assert arena.clearance(np.array([0.25, 0.25])) < 0  # inside the block
    assert arena.clearance(np.array([0.25, 0.7])) == pytest.approx(0.2)  # 0.2 m above it
    assert arena.clearance(np.array([-1.45, -0.55])) < 0  # the unknown cell
    assert arena.clearance(np.array([-1.0, -0.5])) > 0.3
    src = FixedMapSource(fm, ScenarioConfig(min_start_goal_distance=1.0))
    sc = src.sample(np.random.default_rng(0))
    assert arena.clearance(sc.start[:2]) >= 0.6 and arena.clearance(sc.goal) >= 0.6


def test_occupancy_to_boxes_covers_exactly():
    rng = np.random.default_rng(0)
    grid = rng.random((12, 15)) < 0.4
    covered = np.zeros_like(grid, dtype=int)
    for r0, c0, nr, nc in occupancy_to_boxes(grid):
        covered[r0:r0 + nr, c0:c0 + nc] += 1
    np.testing.assert_array_equal(covered, grid.astype(int))  # no gaps, no overlaps


@pytest.mark.parametrize("text, match", [
    ("obstacles: []\n", "size"),
    ("size: [4, 4]\n", "missing the key 'obstacles'"),
    ("size: [4, 4]\nobstacles:\n  - {type: box, center: [0, 0]}\n", "missing the key 'size'"),
    ("size: [4, 4]\nobstacles:\n  - {type: cone, center: [0, 0]}\n", "'box' or 'cylinder'"),
    ("size: [4, 4]\nobstacles:\n  - {type: box, center: [0], size: [1, 1]}\n", "center"),
    ("size: [4, 4]\nobstacles: [a: [\n", "not valid YAML"),
    ("image: missing.png\nresolution: 0.05\norigin: [0, 0, 0]\n", "image not found"),
    ("- 1\n- 2\n", "mapping"),
    # values of the wrong type are refused, not reinterpreted (issue 19)
    ('size: "55"\nobstacles: []\n', r"size must be a list of 2 numbers, got '55'"),
    ('size: [4, 4]\nobstacles:\n  - {type: box, center: "12", size: [1, 1]}\n',
     r"obstacles\[0\]\.center must be a list of 2 numbers"),
    ('size: [4, 4]\nwalls: "false"\nobstacles: []\n', "walls must be true or false"),
    ("size: [4, 4]\nwall_thickness: -0.1\nobstacles: []\n", "wall_thickness must be > 0"),
    ("size: [4, 4]\nobstacles:\n  - {type: cylinder, center: [0, 0], radius: north}\n",
     r"obstacles\[0\]\.radius must be a finite number, got 'north'"),
    ("size: [4, 4]\nobstcles: []\nobstacles: []\n", r"unknown key\(s\) \['obstcles'\]"),
    ("size: [4, 4]\nobstacles:\n  - {type: box, center: [0, 0], size: [1, 1], yaww: 1}\n",
     r"unknown key\(s\) \['yaww'\] in obstacles\[0\]"),
    ("size: [4, 4]\nbounds: [0, 0, 4, 4]\nobstacles: []\n", "either 'size' or 'bounds'"),
    ("size: [4, 4]\ngoal: [5, 0]\nobstacles: []\n", "goal .* lies outside the map's bounds"),
])
def test_broken_map_files_fail_by_name(tmp_path, text, match):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(MapError, match=match):
        load_map(path)


def test_unreadable_map_files_fail_by_name(tmp_path):
    (tmp_path / "latin1.yaml").write_bytes("name: caf\xe9\n".encode("latin-1"))
    with pytest.raises(MapError, match="latin1.yaml: not UTF-8"):
        load_map(tmp_path / "latin1.yaml")
    (tmp_path / "m.pgm").write_bytes(b"P5\n10 nonsense\n255\n" + bytes(100))
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n")
    with pytest.raises(MapError, match="cannot read image"):
        load_map(tmp_path / "m.yaml")
    Image.fromarray(np.full((10, 10), 255, dtype=np.uint8)).save(tmp_path / "ok.png")
    (tmp_path / "inf.yaml").write_text("image: ok.png\nresolution: .inf\norigin: [0, 0, 0]\n")
    with pytest.raises(MapError, match="resolution must be a finite number, got inf"):
        load_map(tmp_path / "inf.yaml")


def test_map_file_not_found_and_no_free_cell(tmp_path):
    with pytest.raises(MapError, match="not found"):
        load_map(tmp_path / "nope.yaml")
    Image.fromarray(np.zeros((10, 10), dtype=np.uint8)).save(tmp_path / "full.png")
    (tmp_path / "full.yaml").write_text("image: full.png\nresolution: 0.1\norigin: [0, 0, 0]\n")
    with pytest.raises(MapError, match="no free cell"):
        load_map(tmp_path / "full.yaml")


def test_fixed_start_inside_obstacle_and_cramped_map(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text("size: [4, 4]\nobstacles:\n  - {type: cylinder, center: [0, 0], radius: 0.5}"
                    "\nstart: [0.2, 0, 0]\n")
    with pytest.raises(MapError, match=r"m\.yaml: the start \(0\.2, 0\.0, 0\.0\) lies inside "
                                       r"an obstacle"):
        make_scenario_source(ScenarioConfig(map_file=str(path)))
    path.write_text(path.read_text().replace("[0.2, 0, 0]", "[0.7, 0, 0]"))
    with pytest.raises(MapError, match=r"m\.yaml: the start .* is 0\.20 m from an obstacle"):
        make_scenario_source(ScenarioConfig(map_file=str(path)))
    path.write_text("size: [1, 1]\nobstacles: []\n")
    src = make_scenario_source(ScenarioConfig(map_file=str(path), max_tries=3))
    with pytest.raises(ScenarioError, match="no start/goal pair"):
        src.sample(np.random.default_rng(0))
