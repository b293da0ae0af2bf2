"""Benchmark: would overlapping env sampling and TD3 updates pay on this machine?

Issue 16 asks for collection and learning to overlap "where it pays". Two ways exist: a
learner thread beside the collecting thread (one process), or the env in a second process
(TorchRL's multi-process collectors). This measures, in one process, what decides between
them and doing neither:

* ``env``: robot-steps/s of the standard stack (``make_env``), the actor choosing the
  actions, collector-style: with pybullet's ray threads at ``all`` and 2 torch threads (as
  ``basic_drl_fast`` trains), at ``all`` and 1 torch thread, and at 1 and 1;
* ``learner``: hmrl's TD3 updates/s (``td3_update``) at 2 and 1 torch threads;
* ``threads``: the env stepping in a second thread while the main thread updates, against
  the same work one after the other: a ratio near 1 means the two hold the GIL in turn (no
  overlap in one process).

and prints the wall time per env frame of today's loop (serial, 2 torch threads) and the best
case of a two-process overlap (env on one core with one ray thread, learner on the other with
one torch thread, no communication cost): ``max(env, learner)``.

Run: ``python scripts/bench_overlap.py [--robots 16] [--batch 128] [--widths 256 256]
[--utd 0.25] [--rounds 5] [--seconds 1.0] [--seed 0]`` (defaults: ``basic_drl_fast``).
"""

from __future__ import annotations

import argparse
import os
import statistics
import threading
import time

import torch
from torchrl.data import Bounded


def main() -> None:
    from bench_learner import random_batch

    from hmrl.envs import make_env
    from hmrl.training.config import AlgoConfig, ModelConfig
    from hmrl.training.td3 import make_td3, td3_update

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=16)
    parser.add_argument("--batch", type=int, default=128)
    parser.add_argument("--widths", type=int, nargs=2, default=[256, 256])
    parser.add_argument("--utd", type=float, default=0.25, help="updates per env frame")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=1.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.manual_seed(args.seed)
    gen = torch.Generator().manual_seed(args.seed)
    widths = tuple(args.widths)
    td3 = make_td3(Bounded(-1.0, 1.0, shape=(2,)), ModelConfig(widths, widths),
                   AlgoConfig(batch_size=args.batch))
    batches = [random_batch(args.batch, gen) for _ in range(16)]
    env = make_env(args.robots, seed=args.seed)
    world = env.base_env.world
    state = {"td": env.reset()}

    def env_steps(count: int) -> None:
        """``count`` collector-style steps, the actor choosing the actions."""
        with torch.no_grad():
            for _ in range(count):
                _, state["td"] = env.step_and_maybe_reset(td3.actor(state["td"]))

    def update_steps(count: int) -> None:
        for i in range(count):
            td3_update(td3, batches[i % len(batches)], 2)

    def rate(work, count: int) -> float:
        """Items/s of ``work(count)``."""
        t0 = time.perf_counter()
        work(count)
        return count / (time.perf_counter() - t0)

    def calibrated(work, seconds: float) -> int:
        """How many items of ``work`` take about ``seconds``."""
        return max(1, int(rate(work, 5) * seconds))

    def overlap_ratio(seconds: float) -> float:
        """(env time + learner time, one after the other) / (the same two in two threads):
        1.0 is no overlap, 2.0 a perfect one."""
        k, m = calibrated(env_steps, seconds / 2), calibrated(update_steps, seconds / 2)
        t_env, t_learn = k / rate(env_steps, k), m / rate(update_steps, m)
        worker = threading.Thread(target=env_steps, args=(k,))
        t0 = time.perf_counter()
        worker.start()
        update_steps(m)
        worker.join()
        return (t_env + t_learn) / (time.perf_counter() - t0)

    results: dict[str, list[float]] = {k: [] for k in (
        "env_all", "env_all_t1", "env_1", "learn_2", "learn_1", "threads")}
    for _ in range(args.rounds):
        world.num_threads = 0
        torch.set_num_threads(2)
        steps = calibrated(env_steps, args.seconds)
        results["env_all"].append(args.robots * rate(env_steps, steps))
        results["learn_2"].append(rate(update_steps, calibrated(update_steps, args.seconds)))
        results["threads"].append(overlap_ratio(args.seconds))
        torch.set_num_threads(1)
        results["env_all_t1"].append(args.robots * rate(env_steps, steps))
        world.num_threads = 1
        results["env_1"].append(args.robots * rate(env_steps, steps))
        results["learn_1"].append(rate(update_steps, calibrated(update_steps, args.seconds)))
    med = {k: statistics.median(v) for k, v in results.items()}
    env.close()
    serial = 1 / med["env_all"] + args.utd / med["learn_2"]  # s per env frame
    overlap = max(1 / med["env_1"], args.utd / med["learn_1"])
    print(f"{os.cpu_count()} cores, {args.robots} robots, batch {args.batch}, widths {widths}, "
          f"utd {args.utd}, median of {args.rounds} rounds of {args.seconds} s")
    print(f"env: {med['env_all']:.0f} robot-steps/s (ray threads all, 2 torch threads), "
          f"{med['env_all_t1']:.0f} (all, 1), {med['env_1']:.0f} (1 ray thread, 1 torch thread)")
    print(f"learner: {med['learn_2']:.1f} updates/s (2 torch threads), "
          f"{med['learn_1']:.1f} (1 thread)")
    print(f"env in a second thread beside the updates: {med['threads']:.2f}x the serial "
          f"throughput (1.00: no overlap in one process, 2.00: perfect)")
    env_share = 100 / med["env_all"] / serial
    print(f"per env frame: serial loop {1e3 * serial:.3f} ms (env {env_share:.0f} %), best "
          f"two-process overlap {1e3 * overlap:.3f} ms: {serial / overlap:.2f}x")


if __name__ == "__main__":
    main()
