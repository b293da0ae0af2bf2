import math

import numpy as np
import pytest
import torch

from hmrl.geometry import (
    action_to_velocity,
    beam_angles,
    box_distance,
    cylinder_distance,
    goal_polar,
    sector_minima,
    unicycle_step,
    velocity_to_action,
    wrap_angle,
)


@pytest.mark.parametrize("lib", [np, torch])
def test_wrap_angle(lib):
    dtype = np.float64 if lib is np else torch.float64
    a = lib.asarray([0.0, math.pi / 2, 3 * math.pi / 2, -3 * math.pi / 2, 5 * math.pi, -0.1],
                    dtype=dtype)
    expected = [0.0, math.pi / 2, -math.pi / 2, math.pi / 2, -math.pi, -0.1]
    np.testing.assert_allclose(np.asarray(wrap_angle(a)), expected, atol=1e-12)


def test_action_map_is_eq2_and_invertible():
    a = torch.tensor([[-1.0, -1.0], [1.0, 1.0], [0.0, 0.5]])
    vel = action_to_velocity(a, v_max=1.0, w_max=1.0)
    torch.testing.assert_close(vel, torch.tensor([[0.0, -1.0], [1.0, 1.0], [0.5, 0.5]]))
    torch.testing.assert_close(action_to_velocity(a, 2.0, 0.5)[1], torch.tensor([2.0, 0.5]))
    torch.testing.assert_close(velocity_to_action(vel, 1.0, 1.0), a)


def test_unicycle_straight_and_turn():
    pose = np.zeros(3)
    for _ in range(10):
        pose = unicycle_step(pose, np.array([1.0, 0.0]), 0.1)
    np.testing.assert_allclose(pose, [1.0, 0.0, 0.0], atol=1e-12)
    pose = np.zeros(3)
    for _ in range(10):
        pose = unicycle_step(pose, np.array([0.0, 1.0]), 0.1)
    np.testing.assert_allclose(pose, [0.0, 0.0, 1.0], atol=1e-12)
    # a quarter circle of radius 1 ends near (1, 1) facing +y
    pose = np.zeros(3)
    for _ in range(1000):
        pose = unicycle_step(pose, np.array([1.0, 1.0]), math.pi / 2 / 1000)
    np.testing.assert_allclose(pose, [1.0, 1.0, math.pi / 2], atol=1e-6)


def test_goal_polar_robot_frame():
    pose = torch.tensor([[1.0, 1.0, math.pi / 2], [0.0, 0.0, math.pi]])
    goal = torch.tensor([[1.0, 3.0], [0.0, -1.0]])
    out = goal_polar(pose, goal)
    # straight ahead at 2 m; and 1 m to the robot's left (heading -x, goal at -y)
    torch.testing.assert_close(out, torch.tensor([[2.0, 0.0], [1.0, math.pi / 2]]))


def test_beam_angles_symmetric_bins():
    a = beam_angles(180)
    assert a.shape == (180,)
    np.testing.assert_allclose(a[0], -math.pi / 2 + math.pi / 360)
    np.testing.assert_allclose(a + a[::-1], 0.0, atol=1e-12)


def test_sector_minima_order_and_errors():
    ranges = torch.arange(40.0).reshape(1, 40).flip(-1)  # 39 .. 0
    out = sector_minima(ranges, 20)
    torch.testing.assert_close(out, torch.arange(38.0, -1.0, -2.0).unsqueeze(0))
    with pytest.raises(ValueError, match="equal sectors"):
        sector_minima(torch.zeros(1, 41), 20)


def test_box_and_cylinder_distance_hand_computed():
    boxes = np.array([[0.0, 0.0, 1.0, 0.5, 0.0], [0.0, 0.0, 1.0, 0.5, math.pi / 2]])
    pts = np.array([[3.0, 0.0], [2.0, 1.5], [0.0, 0.0]])
    d = box_distance(pts, boxes[None].repeat(3, 0))
    np.testing.assert_allclose(d[:, 0], [2.0, math.sqrt(2.0), -0.5])
    np.testing.assert_allclose(d[:, 1], [2.5, math.hypot(1.5, 0.5), -0.5])
    c = cylinder_distance(np.array([[3.0, 4.0]]), np.array([[[0.0, 0.0, 1.0]]]))
    np.testing.assert_allclose(c, [[4.0]])
    # torch and numpy agree
    dt = box_distance(torch.from_numpy(pts), torch.from_numpy(boxes[None].repeat(3, 0)))
    np.testing.assert_allclose(dt.numpy(), d)
