"""Benchmark: robot-steps per second of LidarNavEnv against bare ray casting.

For each N it measures, in one process:

* ``cast``: scans/s of ``rayTestBatch`` alone on the env's own geometry and poses (the limit);
* ``env``: robot-steps/s of ``LidarNavEnv`` driven like a collector drives it
  (``step_and_maybe_reset`` with uniform random actions, partial resets included);
* ``env+obs``: the same through the standard transforms (24-dim observation, stuck flag).

Run: ``python scripts/bench_env.py [--robots 1 16 64] [--seconds 3] [--seed 0]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np
import pybullet
import torch


def bare_cast_rate(env, seconds: float) -> float:
    """Scans/s of rayTestBatch alone, on the env's current poses and arenas."""
    world, n = env.world, env.num_robots
    pose = env._pose
    angles = pose[:, 2:3] + env._beam_angles
    start = np.empty((n, angles.shape[1], 3))
    start[..., :2] = (pose[:, :2] + world.offsets)[:, None]
    start[..., 2] = world.lidar_height
    end = start.copy()
    end[..., 0] += world.max_range * np.cos(angles)
    end[..., 1] += world.max_range * np.sin(angles)
    start, end = start.reshape(-1, 3), end.reshape(-1, 3)
    chunks = [(lo, min(lo + 16_383, len(start))) for lo in range(0, len(start), 16_383)]
    calls, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for lo, hi in chunks:
            pybullet.rayTestBatch(start[lo:hi], end[lo:hi], numThreads=world.num_threads,
                                  physicsClientId=world.client)
        calls += 1
    return calls * n / (time.perf_counter() - t0)


def env_step_rate(env, seconds: float, seed: int) -> tuple[float, int]:
    """Robot-steps/s and episodes ended, collector-style with random actions."""
    gen = torch.Generator().manual_seed(seed)
    shape = env.action_spec.shape
    td = env.reset()
    steps = episodes = 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        td["action"] = torch.rand(shape, generator=gen) * 2 - 1
        out, td = env.step_and_maybe_reset(td)
        episodes += int(out["next", "done"].sum())
        steps += 1
    return steps * env.batch_size.numel() / (time.perf_counter() - t0), episodes


def main() -> None:
    from hmrl.envs import EnvConfig, LidarConfig, LidarNavEnv, make_env

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, nargs="+", default=[1, 16, 64])
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--beams", type=int, default=180)
    args = parser.parse_args()
    config = EnvConfig(lidar=LidarConfig(num_beams=args.beams))

    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"torch threads {torch.get_num_threads()}, beams {config.lidar.num_beams}, "
          f"seed {args.seed}")
    header = f"{'N':>4} {'cast scans/s':>13} {'env steps/s':>12} {'ratio':>6} " \
             f"{'env+obs steps/s':>16} {'ratio':>6} {'episodes':>9}"
    print(header)
    for n in args.robots:
        base = LidarNavEnv(n, config, seed=args.seed)
        base.reset()
        cast = bare_cast_rate(base, args.seconds)
        rate, episodes = env_step_rate(base, args.seconds, args.seed)
        full = make_env(n, config, seed=args.seed)
        rate_full, _ = env_step_rate(full, args.seconds, args.seed)
        print(f"{n:>4} {cast:>13.0f} {rate:>12.0f} {rate / cast:>6.2f} {rate_full:>16.0f} "
              f"{rate_full / cast:>6.2f} {episodes:>9}")
        base.close()
        full.close()


if __name__ == "__main__":
    main()
