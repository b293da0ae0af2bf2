"""Benchmark: the cost of the LTP update (``LTPGoal``) relative to the env step.

For each N it drives two envs with the same seed, collector-style (``step_and_maybe_reset``,
the committed Basic-DRL policy when present, else the scripted gap follower): the standard
stack and the standard stack with ``LTPGoal`` first. Rounds are interleaved so that a noisy
machine affects both alike; it prints the median ms per step of each and the median ratio,
and the time spent inside ``LTPGoal`` itself (wrapped timer).

``--floor`` adds a third env, the same stack with an ``LTPGoal`` whose update is replaced by
its first output (sliced to the rows asked for): the cost of the transform's wiring alone
(TorchRL's transform calls, the extra keys copied per step), a floor below which no faster
update can bring the ratio.

``--ltp tuned`` times hmrl's defaults (``conf/ltp/tuned.yaml``: engagement after a stall,
pulled-back points) instead of Table 1's settings (``paper``, the default).

Run: ``python scripts/bench_ltp.py [--robots 1 8 25] [--rounds 5] [--seconds 1.0] [--seed 0]
[--ltp paper|tuned] [--floor]``.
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
    parser.add_argument("--floor", action="store_true",
                        help="also time the stack with the update replaced by a constant")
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
    header = f"{'N':>4} {'plain ms/step':>14} {'LTP ms/step':>12} {'LTPGoal ms':>11} {'ratio':>6}"
    print(header + (f" {'floor ms/step':>14} {'floor ratio':>12}" if args.floor else ""))
    for n in args.robots:
        envs = {"plain": make_env(n, seed=args.seed), "ltp": make_env(n, seed=args.seed)}
        transform = LTPGoal(config)
        envs["ltp"].insert_transform(0, transform)
        spent = [0.0]
        inner = transform._update

        def timed(*a, _inner=inner, _spent=spent, **k):
            t0 = time.perf_counter()
            out = _inner(*a, **k)
            _spent[0] += time.perf_counter() - t0
            return out

        transform._update = timed
        if args.floor:
            envs["floor"] = make_env(n, seed=args.seed)
            constant = LTPGoal(config)
            envs["floor"].insert_transform(0, constant)
            constant._update = _constant_update(constant._update)
        states = {name: env.reset() for name, env in envs.items()}
        per_round: dict[str, list[float]] = {name: [] for name in (*envs, "inner")}
        with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
            for _ in range(args.rounds):
                for name, env in envs.items():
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

        def ratio(name: str, rounds: dict[str, list[float]] = per_round) -> float:
            return statistics.median(a / b for a, b in zip(rounds[name], rounds["plain"],
                                                           strict=True))

        line = (f"{n:>4} {statistics.median(per_round['plain']):>14.2f} "
                f"{statistics.median(per_round['ltp']):>12.2f} "
                f"{statistics.median(per_round['inner']):>11.2f} {ratio('ltp'):>6.2f}")
        if args.floor:
            line += f" {statistics.median(per_round['floor']):>14.2f} {ratio('floor'):>12.2f}"
        print(line)
        for env in envs.values():
            env.close()


def _constant_update(update):
    """``update`` computed once (on the first, full-batch call), then its outputs sliced to
    the rows each later call asks for: the transform's wiring without its work."""
    cache: dict = {}

    def constant(td, choice):
        if "out" not in cache:
            cache["out"] = update(td, choice)
        rows = td.shape[0]
        return {k: v[:rows] for k, v in cache["out"].items()}

    return constant


if __name__ == "__main__":
    main()
