import math

import numpy as np
import pytest

from hmrl.envs import ProceduralArena
from hmrl.envs.world import MAX_RAYS_PER_CALL, ArenaWorld

from .conftest import make_arena


@pytest.fixture(scope="module")
def world():
    w = ArenaWorld(2, max_range=10.0)
    w.set_arena(0, make_arena(boxes=[(3.0, 0.0, 0.5, 20.0, 0.0)]))  # face at x = 2.5
    w.set_arena(1, make_arena(cylinders=[(0.0, 0.0, 4.0)]))
    yield w
    w.close()


def test_arenas_do_not_see_each_other(world):
    # rays of arena 0 pointing away from its wall hit nothing, although arena 1 has obstacles
    ranges = world.cast(np.array([0]), np.array([[0.0, 0.0]]), np.array([[math.pi]]))
    assert ranges[0, 0] == pytest.approx(10.0)
    ranges = world.cast(np.array([1]), np.array([[6.0, 0.0]]), np.array([[math.pi]]))
    # the 32-gon circumscribes the circle: a ray through a vertex stops r (1/cos(pi/32) - 1)
    # = 19 mm short of a 4 m cylinder, and never passes through it
    assert 2.0 - 0.02 < ranges[0, 0] <= 2.0


@pytest.mark.parametrize("count", [MAX_RAYS_PER_CALL - 1, MAX_RAYS_PER_CALL,
                                   MAX_RAYS_PER_CALL + 1, 2 * MAX_RAYS_PER_CALL + 5])
def test_ray_batches_past_pybullet_limit_keep_every_ray(world, count):
    # all rays from the origin of arena 0 towards the wall at angles in (-60, 60) degrees
    angles = np.linspace(-math.pi / 3, math.pi / 3, count)
    ranges = world.cast(np.zeros(1, dtype=int), np.zeros((1, 2)), angles[None])
    np.testing.assert_allclose(ranges[0], np.minimum(2.5 / np.cos(angles), 10.0), atol=1e-4)


def test_mesh_ranges_match_exact_clearance():
    rng = np.random.default_rng(3)
    scenarios = [ProceduralArena().sample(rng) for _ in range(8)]
    w = ArenaWorld(8, max_range=10.0)
    for i, sc in enumerate(scenarios):
        w.set_arena(i, sc.arena)
    starts = np.array([sc.start[:2] for sc in scenarios])
    angles = np.tile(np.linspace(-math.pi, math.pi, 2000, endpoint=False), (8, 1))
    nearest = w.cast(np.arange(8), starts, angles).min(-1)
    exact = np.array([sc.arena.clearance(sc.start[:2]) for sc in scenarios])
    # rays are 0.18 deg apart, cylinders are 32-gons: a few mm at most
    np.testing.assert_allclose(nearest, exact, atol=5e-3)
    w.close()


def test_rebuilding_after_budget_keeps_geometry():
    w = ArenaWorld(2, max_range=10.0)
    w.shape_budget = 3
    wall = make_arena(boxes=[(3.0, 0.0, 0.5, 20.0, 0.0)])
    for _ in range(5):  # crosses the budget: the client is reset and both arenas rebuilt
        w.set_arena(0, wall)
        w.set_arena(1, make_arena())
    r = w.cast(np.array([0, 1]), np.zeros((2, 2)), np.zeros((2, 1)))
    np.testing.assert_allclose(r[:, 0], [2.5, 10.0], atol=1e-4)
    w.close()


def test_rebuilding_arenas_leaks_no_python_objects():
    import gc

    rng = np.random.default_rng(0)
    arenas = [ProceduralArena().sample(rng).arena for _ in range(60)]
    w = ArenaWorld(4, max_range=10.0)
    for i, a in enumerate(arenas[:10]):  # warm-up: one list set per mesh size
        w.set_arena(i % 4, a)
    gc.collect()
    before = len(gc.get_objects())
    for i, a in enumerate(arenas[10:]):
        w.set_arena(i % 4, a)
    gc.collect()
    # without the reusable lists pybullet would keep ~340 lists per mesh: 17,000 here
    assert len(gc.get_objects()) - before < 200
    # refilling the shared lists does not alter meshes built earlier
    r = w.cast(np.arange(4), np.array([a.bounds[:2] for a in arenas[-4:]]) * 0,
               np.zeros((4, 1)))
    w2 = ArenaWorld(4, max_range=10.0)
    for i, a in enumerate(arenas[-4:]):
        w2.set_arena((len(arenas) - 4 + i - 10) % 4, a)
    r2 = w2.cast(np.arange(4), np.zeros((4, 2)), np.zeros((4, 1)))
    np.testing.assert_allclose(r, r2, atol=1e-6)
    w.close()
    w2.close()


def test_an_arena_too_big_for_one_mesh_fails_by_name_and_a_big_one_still_builds():
    from hmrl.envs import MapError
    from hmrl.envs.world import MAX_MESH_VERTICES

    w = ArenaWorld(1, max_range=10.0)
    try:
        n = MAX_MESH_VERTICES // 8  # 8 vertices per box: exactly the limit
        grid = np.stack([np.arange(n) % 128, np.arange(n) // 128], -1) * 0.3
        rows = np.column_stack([grid, np.full((n, 2), 0.1), np.zeros(n)])
        w.set_arena(0, make_arena(boxes=rows))  # builds
        with pytest.raises(MapError, match=r"16,385 boxes .* at most 131,072"):
            w.set_arena(0, make_arena(boxes=np.vstack([rows, rows[:1] + 50.0])))
    finally:
        w.close()


def test_an_occupancy_map_of_too_many_rectangles_is_refused_at_load(tmp_path):
    from PIL import Image

    from hmrl.envs import MapError
    from hmrl.envs.scenarios import load_map

    checker = (np.indices((184, 184)).sum(0) % 2 * 255).astype(np.uint8)  # no two merge
    Image.fromarray(checker).save(tmp_path / "speckle.pgm")
    (tmp_path / "speckle.yaml").write_text(
        "image: speckle.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n")
    with pytest.raises(MapError, match="16,928 rectangles.*coarser resolution"):
        load_map(tmp_path / "speckle.yaml")
