"""Benchmark: the cost of the LTP update (``LTPGoal``) relative to the env step.

For each N it drives two envs with the same seed, collector-style (``step_and_maybe_reset``,
the committed Basic-DRL policy when present, else the scripted gap follower): the standard
stack and the standard stack with ``LTPGoal`` first. Rounds are interleaved so that a noisy
machine affects both alike; it prints the median ms per step of each and the median ratio,
and the time spent inside ``LTPGoal`` itself (wrapped timer).

``--ltp tuned`` times hmrl's defaults (``conf/ltp/tuned.yaml``: engagement after a stall,
pulled-back points) instead of Table 1's settings (``paper``, the default).

Run: ``python scripts/bench_ltp.py [--robots 1 8 25] [--rounds 5] [--seconds 1.0] [--seed 0]
[--ltp paper|tuned]``.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time
from pathlib import Path

import torch


def main() -> None:
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    from hmrl.envs import make_env
    from hmrl.ltp import LTPGoal

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, nargs="+", default=[1, 8, 25])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=1.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--ltp", choices=("paper", "tuned"), default="paper")
    args = parser.parse_args()
    from hmrl.experiment import compose

    config = compose([f"ltp={args.ltp}"]).ltp
    torch.set_num_threads(1)
    actor = Path(__file__).resolve().parents[1] / "docs/results/basic_drl_seed0/actor.pt"
    if actor.exists():
        from hmrl.training.policy import load_actor

        policy = load_actor(actor)
    else:
        from hmrl.policies import GapFollowerPolicy

        policy = GapFollowerPolicy()
    print(f"host: {platform.node()} ({platform.processor() or platform.machine()}), "
          f"torch threads 1, policy {'Basic-DRL' if actor.exists() else 'gap follower'}, "
          f"ltp={args.ltp}")
    print(f"{'N':>4} {'plain ms/step':>14} {'LTP ms/step':>12} {'LTPGoal ms':>11} {'ratio':>6}")
    for n in args.robots:
        plain = make_env(n, seed=args.seed)
        ltp_env = make_env(n, seed=args.seed)
        transform = LTPGoal(config)
        ltp_env.insert_transform(0, transform)
        spent = [0.0]
        inner = transform._update

        def timed(*a, _inner=inner, _spent=spent, **k):
            t0 = time.perf_counter()
            out = _inner(*a, **k)
            _spent[0] += time.perf_counter() - t0
            return out

        transform._update = timed
        states = {"plain": plain.reset(), "ltp": ltp_env.reset()}
        per_round: dict[str, list[float]] = {"plain": [], "ltp": [], "inner": []}
        with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
            for _ in range(args.rounds):
                for name, env in (("plain", plain), ("ltp", ltp_env)):
                    spent[0] = 0.0
                    steps, t0 = 0, time.perf_counter()
                    td = states[name]
                    while time.perf_counter() - t0 < args.seconds:
                        _, td = env.step_and_maybe_reset(policy(td))
                        steps += 1
                    per_round[name].append(1e3 * (time.perf_counter() - t0) / steps)
                    states[name] = td
                    if name == "ltp":
                        per_round["inner"].append(1e3 * spent[0] / steps)
        ratio = statistics.median(a / b for a, b in zip(per_round["ltp"], per_round["plain"],
                                                        strict=True))
        print(f"{n:>4} {statistics.median(per_round['plain']):>14.2f} "
              f"{statistics.median(per_round['ltp']):>12.2f} "
              f"{statistics.median(per_round['inner']):>11.2f} {ratio:>6.2f}")
        plain.close()
        ltp_env.close()


if __name__ == "__main__":
    main()
