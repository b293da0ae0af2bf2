"""Benchmark: robot-steps per second of LidarNavEnv against bare ray casting.

For each N, in one process, interleaved in short rounds (so that a noisy machine affects all
three alike), it measures:

* ``cast``: scans/s of ``rayTestBatch`` alone on the env's own geometry and poses (the limit);
* ``env``: robot-steps/s of ``LidarNavEnv`` driven like a collector drives it
  (``step_and_maybe_reset`` with uniform random actions, partial resets included);
* ``env+obs``: the same through the standard transforms (24-dim observation, stuck flag).

It prints the medians over rounds and the median per-round ratio to ``cast``.

Run: ``python scripts/bench_env.py [--robots 1 16 64] [--rounds 7] [--seconds 0.5] [--seed 0]
[--breakdown] [--transforms]``.

``--transforms`` also prints, at each N, the cost of each standard transform: the base env,
then ``TransformedEnv`` with an empty ``Compose``, with ``nav_observation``, with the
``LocalOptimumDetector``, and with both (the standard stack), ms per step, interleaved rounds;
with ``--against DIR`` also the standard stack built from the transforms module of another
checkout (``DIR/hmrl/envs/transforms.py``, e.g. a git worktree of an older commit), in the same
rounds, so a change to the transforms is timed against its predecessor in one process.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np
import torch

from hmrl.envs.world import pybullet  # imported quietly (no build banner)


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


class Stepper:
    """Drives an env collector-style with random actions; keeps its state across rounds."""

    def __init__(self, env, seed: int) -> None:
        self.env = env
        self.gen = torch.Generator().manual_seed(seed)
        self.td = env.reset()
        self.episodes = 0

    def rate(self, seconds: float) -> float:
        shape, n = self.env.action_spec.shape, self.env.batch_size.numel()
        steps, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            self.td["action"] = torch.rand(shape, generator=self.gen) * 2 - 1
            out, self.td = self.env.step_and_maybe_reset(self.td)
            self.episodes += int(out["next", "done"].sum())
            steps += 1
        return steps * n / (time.perf_counter() - t0)


def breakdown(n: int, config, seed: int, seconds: float) -> str:
    """Where a collector-style step of the base env spends its time (ms per step)."""
    from collections import defaultdict

    from hmrl.envs import LidarNavEnv
    from hmrl.envs.scenarios import ProceduralArena
    from hmrl.envs.world import ArenaWorld

    totals: dict[str, float] = defaultdict(float)
    patched = []

    def timed(owner, name, label):
        original = getattr(owner, name)

        def wrapper(*a, **k):
            t = time.perf_counter()
            try:
                return original(*a, **k)
            finally:
                totals[label] += time.perf_counter() - t

        setattr(owner, name, wrapper)
        patched.append((owner, name, original))

    timed(ArenaWorld, "cast", "ray casting (steps + resets)")
    timed(ProceduralArena, "sample", "scenario sampling")
    timed(ArenaWorld, "set_arena", "mesh building")
    timed(LidarNavEnv, "_step", "_step")
    timed(LidarNavEnv, "_reset", "_reset")
    try:
        stepper = Stepper(LidarNavEnv(n, config, seed=seed), seed)
        totals.clear()
        t0, steps0 = time.perf_counter(), 0
        shape = stepper.env.action_spec.shape
        while time.perf_counter() - t0 < seconds:
            stepper.td["action"] = torch.rand(shape, generator=stepper.gen) * 2 - 1
            _, stepper.td = stepper.env.step_and_maybe_reset(stepper.td)
            steps0 += 1
        wall = time.perf_counter() - t0
    finally:
        for owner, name, original in patched:
            setattr(owner, name, original)
    cast = totals["ray casting (steps + resets)"]
    parts = {
        "ray casting": cast,
        "scenario sampling": totals["scenario sampling"],
        "mesh building": totals["mesh building"],
        "other env code": totals["_step"] + totals["_reset"] - cast
        - totals["scenario sampling"] - totals["mesh building"],
        "TorchRL (step_and_maybe_reset)": wall - totals["_step"] - totals["_reset"],
    }
    cells = ", ".join(f"{k} {1e3 * v / steps0:.2f} ({100 * v / wall:.0f}%)"
                      for k, v in parts.items())
    return f"N={n}: {1e3 * wall / steps0:.2f} ms/step = {cells}"


def _transforms_module(checkout: str):
    """``hmrl/envs/transforms.py`` of another checkout, loaded under a private name."""
    import importlib.util
    from pathlib import Path

    path = Path(checkout) / "hmrl" / "envs" / "transforms.py"
    if not path.is_file():
        raise SystemExit(f"--against: no {path}")
    spec = importlib.util.spec_from_file_location("_against_transforms", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def transform_costs(n: int, config, seed: int, rounds: int, seconds: float,
                    against: str | None = None) -> str:
    """Median ms per step of the base env and of TransformedEnv with each standard part."""
    from torchrl.envs import Compose, TransformedEnv

    from hmrl.envs import LidarNavEnv, LocalOptimumDetector, nav_observation

    lo = config.local_optimum
    parts = {
        "base": lambda: [],
        "empty Compose": lambda: [],
        "+ nav_observation": lambda: [nav_observation()],
        "+ LocalOptimumDetector": lambda: [LocalOptimumDetector(lo.window, lo.min_displacement)],
        "standard stack": lambda: [nav_observation(),
                                   LocalOptimumDetector(lo.window, lo.min_displacement)],
    }
    if against:
        other = _transforms_module(against)
        parts["standard stack of --against"] = lambda: [
            other.nav_observation(), other.LocalOptimumDetector(lo.window, lo.min_displacement)]
    steppers = {}
    for name, make in parts.items():
        env = LidarNavEnv(n, config, seed=seed)
        if name != "base":
            env = TransformedEnv(env, Compose(*make()))
        steppers[name] = Stepper(env, seed)
    times: dict[str, list[float]] = {name: [] for name in parts}
    for _ in range(rounds):
        for name, stepper in steppers.items():
            times[name].append(1e3 * n / stepper.rate(seconds))
    for stepper in steppers.values():
        stepper.env.close()
    base = statistics.median(times["base"])
    cells = ", ".join(f"{name} {statistics.median(t):.3f}" + ("" if name == "base" else
                      f" (+{statistics.median(t) - base:.3f})") for name, t in times.items())
    return f"N={n} (ms/step): {cells}"


def main() -> None:
    from hmrl.envs import EnvConfig, LidarConfig, LidarNavEnv, make_env

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, nargs="+", default=[1, 16, 64])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--seconds", type=float, default=0.5, help="per measurement and round")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--beams", type=int, default=180)
    parser.add_argument("--breakdown", action="store_true",
                        help="also print where a step's time goes (instrumented run)")
    parser.add_argument("--transforms", action="store_true",
                        help="also print the cost of each standard transform")
    parser.add_argument("--against", metavar="DIR", default=None,
                        help="with --transforms: also the standard stack of another checkout")
    args = parser.parse_args()
    config = EnvConfig(lidar=LidarConfig(num_beams=args.beams))

    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, torch threads "
          f"{torch.get_num_threads()}, pybullet threads {config.lidar.num_threads or 'all'}, "
          f"beams {config.lidar.num_beams}, seed {args.seed}, {args.rounds} rounds x "
          f"{args.seconds} s (medians)")
    print(f"{'N':>4} {'cast scans/s':>13} {'env steps/s':>12} {'ratio':>6} "
          f"{'env+obs steps/s':>16} {'ratio':>6} {'episodes':>9}")
    for n in args.robots:
        base = Stepper(LidarNavEnv(n, config, seed=args.seed), args.seed)
        full = Stepper(make_env(n, config, seed=args.seed), args.seed)
        rows = []
        for _ in range(args.rounds):
            cast = bare_cast_rate(base.env, args.seconds)
            rows.append((cast, base.rate(args.seconds), full.rate(args.seconds)))
        cast, env, env_obs = (statistics.median(col) for col in zip(*rows, strict=True))
        ratio = statistics.median(r[1] / r[0] for r in rows)
        ratio_obs = statistics.median(r[2] / r[0] for r in rows)
        print(f"{n:>4} {cast:>13.0f} {env:>12.0f} {ratio:>6.2f} {env_obs:>16.0f} "
              f"{ratio_obs:>6.2f} {base.episodes:>9}")
        base.env.close()
        full.env.close()
    if args.transforms:
        print("time per step, each standard transform added (interleaved rounds, medians):")
        for n in args.robots:
            print("  " + transform_costs(n, config, args.seed, args.rounds, args.seconds,
                                         args.against))
    if args.breakdown:
        print("time per step, base env, random actions (instrumented, 3 s):")
        for n in args.robots:
            print("  " + breakdown(n, config, args.seed, 3.0))


if __name__ == "__main__":
    main()
