import gymnasium
import numpy as np
from gymnasium.utils.env_checker import check_env

import hmrl  # noqa: F401  (registers hmrl/LidarNav-v0)


def test_gymnasium_env_passes_checker_and_is_seeded():
    env = gymnasium.make("hmrl/LidarNav-v0")
    check_env(env.unwrapped, skip_render_check=True)
    obs_a, info = env.reset(seed=5)
    assert obs_a.shape == (24,) and obs_a.dtype == np.float32
    assert env.observation_space.contains(obs_a)
    steps_a = [env.step(np.array([0.5, 0.1], dtype=np.float32)) for _ in range(5)]
    obs_b, _ = env.reset(seed=5)
    steps_b = [env.step(np.array([0.5, 0.1], dtype=np.float32)) for _ in range(5)]
    np.testing.assert_array_equal(obs_a, obs_b)
    for a, b in zip(steps_a, steps_b, strict=True):
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:4] == b[1:4]
    assert set(info) >= {"success", "collision", "timeout", "pose", "goal_xy"}
    env.close()
