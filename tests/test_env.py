import math

import numpy as np
import pytest
import torch
from tensordict import TensorDict
from torchrl.envs.utils import check_env_specs

from hmrl.config import ConfigError, from_dict
from hmrl.envs import EnvConfig, LidarNavEnv, make_env, make_scenario_source
from hmrl.envs.config import LidarConfig, RobotConfig
from hmrl.geometry import beam_angles

from .conftest import fixed_env, make_arena

EXPECTED_KEYS = {
    ("nav", "sectors"): ((20,), torch.float32),
    ("nav", "goal_polar"): ((2,), torch.float32),
    ("nav", "last_action"): ((2,), torch.float32),
    ("lidar", "ranges"): ((180,), torch.float32),
    "pose": ((3,), torch.float32),
    "goal_xy": ((2,), torch.float32),
    ("info", "success"): ((1,), torch.bool),
    ("info", "collision"): ((1,), torch.bool),
    ("info", "timeout"): ((1,), torch.bool),
    ("info", "stuck"): ((1,), torch.bool),
    "observation": ((24,), torch.float32),
    "done": ((1,), torch.bool),
}


def drive(env, action, steps):
    td = env.reset()
    outs = []
    for _ in range(steps):
        td["action"] = torch.tensor(action, dtype=torch.float32).expand(env.num_robots, 2)
        td = env.step(td)
        outs.append(td["next"])
        td = td["next"].clone()
    return torch.stack(outs, dim=-1)


@pytest.mark.parametrize("n", [1, 8])
def test_specs_and_key_shapes(n):
    env = make_env(n, seed=0)
    check_env_specs(env)
    reset = env.reset()
    reset["action"] = env.action_spec.rand()
    step = env.step(reset)["next"]
    for td in (reset, step):
        for key, (shape, dtype) in EXPECTED_KEYS.items():
            assert td[key].shape == (n, *shape), key
            assert td[key].dtype == dtype, key
    for key in ("reward", "terminated", "truncated"):
        assert step[key].shape == (n, 1)
    assert step["reward"].dtype == torch.float32
    # the observation is the paper's concatenation, in order
    torch.testing.assert_close(step["observation"], torch.cat(
        [step["nav", "sectors"], step["nav", "goal_polar"], step["nav", "last_action"]], -1))
    env.close()


def test_kinematics_straight_and_turn(open_arena):
    env = fixed_env(open_arena, (0.0, 0.0, 0.0), (20.0, 20.0))
    out = drive(env, (1.0, 0.0), 10)  # v = 1 m/s, omega = 0
    np.testing.assert_allclose(out["pose"][0, -1].numpy(), [1.0, 0.0, 0.0], atol=1e-6)
    out = drive(env, (-1.0, 1.0), 10)  # v = 0, omega = 1 rad/s
    np.testing.assert_allclose(out["pose"][0, -1].numpy(), [0.0, 0.0, 1.0], atol=1e-6)
    np.testing.assert_allclose(out["nav", "last_action"][0, -1].numpy(), [0.0, 1.0])


def test_latency_delays_commands(open_arena):
    env = fixed_env(open_arena, (0.0, 0.0, 0.0), (20.0, 20.0), latency=2)
    x = drive(env, (1.0, 0.0), 5)["pose"][0, :, 0].numpy()
    np.testing.assert_allclose(x, [0.0, 0.0, 0.1, 0.2, 0.3], atol=1e-6)
    # the two commands sent last wait in the queue, oldest first (physical v m/s, omega rad/s)
    np.testing.assert_allclose(env.pending_commands, [[[1.0, 0.0], [1.0, 0.0]]])
    assert env.pending_commands is not env.pending_commands  # a copy, not the env's own queue


def test_lidar_against_wall_is_analytic():
    # robot at the origin facing +x; wall face at x = 2 m, 40 m tall in y
    d = 2.0
    arena = make_arena(boxes=[(d + 0.5, 0.0, 0.5, 20.0, 0.0)])
    env = fixed_env(arena, (0.0, 0.0, 0.0), (-5.0, 5.0))
    td = env.reset()
    angles = beam_angles(180)
    expected = np.minimum(d / np.cos(angles), 10.0)
    np.testing.assert_allclose(td["lidar", "ranges"][0].numpy(), expected, atol=1e-4)
    sectors = expected.reshape(20, 9).min(-1)
    np.testing.assert_allclose(td["nav", "sectors"][0].numpy(), sectors, atol=1e-4)
    # the central sectors see the wall at ~2 m, the outermost ones see max range
    assert abs(sectors[10] - d / math.cos(math.pi / 360)) < 1e-3
    assert sectors[0] == pytest.approx(10.0) and sectors[-1] == pytest.approx(10.0)


def test_sector_order_is_right_to_left():
    # a cylinder to the robot's right (-y) shows up in the first sectors
    arena = make_arena(cylinders=[(0.0, -2.0, 0.5)])
    env = fixed_env(arena, (0.0, 0.0, 0.0), (5.0, 5.0))
    sectors = env.reset()["nav", "sectors"][0]
    assert sectors[:2].min() < 2.0 and sectors[-2:].min() == pytest.approx(10.0)


def test_driving_into_wall_collides():
    arena = make_arena(boxes=[(3.0, 0.0, 0.5, 20.0, 0.0)])  # face at x = 2.5
    env = fixed_env(arena, (0.0, 0.0, 0.0), (-5.0, 5.0))
    out = drive(env, (1.0, 0.0), 30)
    done = out["done"][0, :, 0]
    first = int(torch.nonzero(done)[0])
    last = out[0, first]
    assert bool(last["info", "collision"]) and bool(last["terminated"])
    assert not bool(last["truncated"]) and not bool(last["info", "success"])
    assert float(last["reward"]) == -100.0
    # lidar threshold 0.35 m: stops when the face is 2.5 - x < 0.35, i.e. at x ~ 2.2
    assert 2.1 < float(last["pose"][0]) <= 2.2 + 1e-6


def test_contact_check_catches_obstacles_behind_the_lidar():
    # a pillar behind the robot: outside the 180-degree front lidar's view
    arena = make_arena(cylinders=[(-1.0, 0.0, 0.3)])
    env = fixed_env(arena, (0.0, 0.0, 0.0), (5.0, 0.0))
    out = drive(env, (-1.0, 0.0), 1)
    assert not bool(out["info", "collision"][0, 0])
    # put the robot's back 0.05 m into the pillar (no legal motion of a forward-only robot
    # gets there, so set the state directly); standing still must end in collision although
    # the lidar sees nothing within 0.35 m
    env._pose[0] = (-0.55, 0.0, 0.0)
    td = env.step(TensorDict({"action": torch.tensor([[-1.0, 0.0]])}, batch_size=[1]))["next"]
    assert float(td["lidar", "ranges"].min()) > 0.35
    assert bool(td["info", "collision"][0]) and bool(td["terminated"][0])


def test_reaching_goal_succeeds(open_arena):
    env = fixed_env(open_arena, (0.0, 0.0, 0.0), (1.5, 0.0))
    out = drive(env, (1.0, 0.0), 20)
    first = int(torch.nonzero(out["done"][0, :, 0])[0])
    last = out[0, first]
    assert bool(last["info", "success"]) and bool(last["terminated"])
    assert float(last["reward"]) == 100.0
    assert first == 12  # 1.5 - 0.3 = 1.2 m at 0.1 m per step -> step 13 is within 0.3 m


def test_step_limit_truncates_not_terminates(open_arena):
    env = fixed_env(open_arena, (0.0, 0.0, 0.0), (20.0, 20.0), max_steps=7)
    out = drive(env, (-1.0, 0.0), 7)
    assert not out["done"][0, :6].any()
    last = out[0, 6]
    assert bool(last["truncated"]) and not bool(last["terminated"]) and bool(last["done"])
    assert bool(last["info", "timeout"])
    # shaped reward while standing still in the open: 1/2 (0 - 0 - 0) = 0
    assert float(last["reward"]) == 0.0


def test_partial_reset_leaves_others_untouched():
    env = make_env(3, seed=1)
    td = env.reset()
    for _ in range(5):
        td["action"] = torch.tensor([[0.0, 0.2]] * 3)
        td = env.step(td)["next"].clone()
    before = td.clone()
    td.set("_reset", torch.tensor([[False], [True], [False]]))
    after = env.reset(td)
    for i in (0, 2):
        torch.testing.assert_close(after["pose"][i], before["pose"][i])
        torch.testing.assert_close(after["lidar", "ranges"][i], before["lidar", "ranges"][i])
    assert not torch.allclose(after["pose"][1], before["pose"][1])
    assert env.base_env.step_count.tolist() == [5, 0, 5]


def _rollout(seed):
    env = make_env(4, seed=seed)
    gen = torch.Generator().manual_seed(0)
    td = env.reset()
    poses = []
    for _ in range(60):
        td["action"] = torch.rand(4, 2, generator=gen) * 2 - 1
        out, td = env.step_and_maybe_reset(td)
        poses.append(out["next", "observation"])
    return torch.stack(poses)


def test_seeded_rollouts_are_reproducible():
    a, b, c = _rollout(0), _rollout(0), _rollout(1)
    torch.testing.assert_close(a, b, rtol=0, atol=0)
    assert not torch.allclose(a, c)


def test_bad_actions_raise_clear_errors():
    env = LidarNavEnv(2, seed=0)
    td = env.reset()
    with pytest.raises(ValueError, match="shape"):
        env.step(td.clone().set("action", torch.zeros(2, 3)))
    with pytest.raises(ValueError, match="NaN"):
        env.step(td.clone().set("action", torch.tensor([[0.0, 0.0], [float("nan"), 0.0]])))
    with pytest.raises(ValueError, match=r"outside \[-1, 1\]"):
        env.step(td.clone().set("action", torch.full((2, 2), 1.5)))
    with pytest.raises(KeyError, match="action"):
        env.step(TensorDict({}, batch_size=[2]))
    clip = LidarNavEnv(2, EnvConfig(out_of_bounds_action="clip"), seed=0)
    clip.step(clip.reset().set("action", torch.full((2, 2), 1.5)))


@pytest.mark.parametrize("bad, match", [
    ({"robot": {"dt": 0}}, "robot.dt"),
    ({"robot": {"latency_steps": -1}}, "latency_steps"),
    ({"lidar": {"num_beams": 181}}, "multiple"),
    ({"termination": {"goal_radius": -0.3}}, "goal_radius"),
    ({"noise": {"range_std": float("nan")}}, "range_std"),
    ({"noise": {"stream": "per_robot"}}, "noise.stream"),
    ({"robot": {"wheels": 2}}, "unknown option"),
    ({"out_of_bounds_action": "wrap"}, "out_of_bounds_action"),
    ({"scenario": {"start_clearance": 0.1}}, "start_clearance"),
])
def test_invalid_config_is_rejected_by_name(bad, match):
    with pytest.raises(ConfigError, match=match):
        from_dict(EnvConfig, bad)


def test_invalid_robot_count():
    with pytest.raises(ValueError, match="num_robots"):
        LidarNavEnv(0)


def test_config_dataclasses_validate_directly():
    with pytest.raises(ValueError):
        RobotConfig(v_max=0.0)
    with pytest.raises(ValueError):
        LidarConfig(num_sectors=7)


def test_a_device_other_than_the_cpu_is_refused_by_name():
    # the env simulates on the CPU; it used to label CPU tensors with the requested device
    with pytest.raises(ValueError, match="CPU"):
        LidarNavEnv(1, device="cuda")
    with pytest.raises(ValueError, match="num_robots"):
        LidarNavEnv(True)


def test_importing_hmrl_and_its_reporting_is_cheap():
    import subprocess
    import sys

    code = ("import sys, hmrl, hmrl.reporting; "
            "print(sorted(m for m in ('torch', 'torchrl', 'pybullet') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"


def test_a_closed_env_says_so():
    from hmrl.envs import LidarNavEnv

    env = LidarNavEnv(1, seed=0)
    td = env.reset()
    env.close()
    for use in (lambda: env.rand_step(td), env.reset):
        with pytest.raises(RuntimeError, match="LidarNavEnv is closed"):
            use()
    with pytest.raises(ValueError, match="num_robots must be an int"):
        LidarNavEnv(True)


def _rewards_and_poses(env, actions):
    td = env.reset()
    rewards, poses = [], [td["pose"][0].numpy().copy()]
    for a in actions:
        td = env.step(TensorDict({"action": torch.tensor([a])}, batch_size=[1]))["next"]
        rewards.append(float(td["reward"][0, 0]))
        poses.append(td["pose"][0].numpy().copy())
    return np.array(rewards), np.array(poses)


def test_progress_term_adds_k_times_the_distance_gained(open_arena):
    from hmrl.reward import RewardConfig

    goal = np.array([6.0, 2.0])
    actions = [(1.0, 0.0)] * 5 + [(0.0, 1.0)] * 5 + [(-1.0, -0.5)] * 3  # ahead, curve, turn
    plain, poses = _rewards_and_poses(fixed_env(open_arena, (0, 0, 0), tuple(goal)), actions)
    shaped, poses2 = _rewards_and_poses(
        fixed_env(open_arena, (0, 0, 0), tuple(goal),
                  reward=RewardConfig(progress_weight=5.0)), actions)
    np.testing.assert_array_equal(poses, poses2)  # the term changes the reward only
    d = np.hypot(*(goal - poses[:, :2]).T)
    np.testing.assert_allclose(shaped - plain, 5.0 * (d[:-1] - d[1:]), atol=1e-5)
    assert (shaped - plain)[:5].min() > 0.1  # 0.1 m a step almost straight at the goal


def test_path_progress_follows_the_way_round_a_wall():
    from hmrl.reward import RewardConfig

    # a wall x in [1.9, 2.1], y in [-3, 3] between the robot at the origin and the goal at
    # (4, 0): along the free space (0.2 m clearance) the way is round an end of the wall, so
    # driving straight at the goal gains far less path distance than straight-line distance
    wall = make_arena(boxes=[(2.0, 0.0, 0.1, 3.0, 0.0)], half=8.0)
    config = RewardConfig(progress_weight=1.0, progress_distance="path")
    env = fixed_env(wall, (0.0, 0.0, 0.0), (4.0, 0.0), reward=config)
    plain = fixed_env(wall, (0.0, 0.0, 0.0), (4.0, 0.0))
    straight, _ = _rewards_and_poses(env, [(1.0, 0.0)] * 10)  # 1 m at the wall
    reference, _ = _rewards_and_poses(plain, [(1.0, 0.0)] * 10)
    gained = float((straight - reference).sum())
    # path length from (x, 0): up to (2, 3.2), then down to the goal; 1 m along x gains
    # sqrt(2^2 + 3.2^2) - sqrt(1^2 + 3.2^2) = 0.421 m (the grid's 8-connected paths are
    # within a few cm of it), against 1 m in a straight line
    assert gained == pytest.approx(math.hypot(2, 3.2) - math.hypot(1, 3.2), abs=0.06)
    state = env.get_extra_state()
    again = fixed_env(wall, (0.0, 0.0, 0.0), (4.0, 0.0), reward=config)
    again.reset()
    again.set_extra_state(state)  # the field is rebuilt from the scenario, the distance kept
    a, _ = _rewards_and_poses_from(env, [(1.0, 0.0)] * 3)
    b, _ = _rewards_and_poses_from(again, [(1.0, 0.0)] * 3)
    np.testing.assert_array_equal(a, b)


def _rewards_and_poses_from(env, actions):
    rewards, poses = [], []
    for a in actions:
        td = env.step(TensorDict({"action": torch.tensor([a])}, batch_size=[1]))["next"]
        rewards.append(float(td["reward"][0, 0]))
        poses.append(td["pose"][0].numpy().copy())
    return np.array(rewards), np.array(poses)


def _indexed_env(n, seed=0, first=0, stream="episode"):
    """n robots on the evaluation scenarios first, first + 1, ... with the given noise stream."""
    from hmrl.envs.config import NoiseConfig
    from hmrl.evaluation import EvaluationScenarios

    cfg = EnvConfig(noise=NoiseConfig(stream=stream))
    return LidarNavEnv(n, cfg, EvaluationScenarios(make_scenario_source(cfg.scenario), first),
                       seed=seed)


def test_episode_noise_follows_the_scenario_not_the_robot():
    # noise.stream=episode: scenario 1 meets the same noise whether it is robot 1 of two or
    # robot 0 of a one-robot env whose range starts at 1; with the shared stream it does not
    one, two = _indexed_env(1, first=1), _indexed_env(2)
    a, b = one.reset(), two.reset()
    torch.testing.assert_close(a["lidar", "ranges"][0], b["lidar", "ranges"][1], rtol=0, atol=0)
    for _ in range(5):
        a = one.step(a.set("action", torch.tensor([[0.2, 0.5]])))["next"]
        b = two.step(b.set("action", torch.tensor([[0.9, -0.3], [0.2, 0.5]])))["next"]
        torch.testing.assert_close(a["pose"][0], b["pose"][1], rtol=0, atol=0)
        torch.testing.assert_close(a["lidar", "ranges"][0], b["lidar", "ranges"][1],
                                   rtol=0, atol=0)
    other_seed = _indexed_env(1, seed=1, first=1).reset()
    assert not torch.equal(other_seed["lidar", "ranges"][0], one.reset()["lidar", "ranges"][0])
    shared = [_indexed_env(k, first=first, stream="shared").reset()["lidar", "ranges"][-1]
              for k, first in ((1, 1), (2, 0))]
    assert not torch.equal(*shared)


def test_episode_noise_state_survives_a_checkpoint():
    env = _indexed_env(2)
    td = env.reset()
    for _ in range(3):
        td = env.step(td.set("action", torch.full((2, 2), 0.3)))["next"]
    state = env.get_extra_state()

    def drive(e):
        return [e.step(td.clone().set("action", torch.full((2, 2), 0.3)))["next"]["lidar", "ranges"]
                for _ in range(2)]

    ahead = drive(env)
    again = _indexed_env(2, seed=5)
    again.set_extra_state(state)
    replay = drive(again)
    torch.testing.assert_close(ahead, replay, rtol=0, atol=0)
    shared = LidarNavEnv(2, seed=0)
    shared.reset()
    with pytest.raises(ValueError, match="noise.stream"):
        env.set_rng_state(shared.rng_state())
