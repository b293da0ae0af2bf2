"""Benchmark: hmrl's TD3 update (TorchRL TD3Loss + TFC/CFC critic) against a plain PyTorch TD3
update of the same networks, in one process.

One update = critic step on both critics; every 2nd update also an actor step and a soft
target update (tau 0.005). Plain variants: default Adam and ``Adam(fused=True)``.

Run: ``python scripts/bench_learner.py [--batch 40 128 256] [--widths 800 600] [--rounds 5]
[--seconds 1] [--threads 2] [--profile]``.
"""

from __future__ import annotations

import argparse
import copy
import statistics
import time

import torch
from tensordict import TensorDict
from torchrl.data import Bounded

from hmrl.models.networks import Actor, TFCCritic
from hmrl.training.config import AlgoConfig, ModelConfig
from hmrl.training.td3 import make_td3, td3_update


def random_batch(batch: int, gen: torch.Generator) -> TensorDict:
    return TensorDict({
        "observation": torch.rand(batch, 24, generator=gen) * 5,
        "action": torch.rand(batch, 2, generator=gen) * 2 - 1,
        "next": {
            "observation": torch.rand(batch, 24, generator=gen) * 5,
            "reward": torch.randn(batch, 1, generator=gen),
            "done": torch.zeros(batch, 1, dtype=torch.bool),
            "terminated": torch.zeros(batch, 1, dtype=torch.bool),
        },
    }, [batch])


class PlainTD3:
    """A hand-written TD3 update on the same modules, for reference."""

    def __init__(self, widths, fused: bool) -> None:
        self.actor = Actor(24, 2, widths)
        self.critics = torch.nn.ModuleList([TFCCritic(24, 2, widths) for _ in range(2)])
        self.actor_t = copy.deepcopy(self.actor)
        self.critics_t = copy.deepcopy(self.critics)
        kw = {"fused": True} if fused else {}
        self.opt_a = torch.optim.Adam(self.actor.parameters(), lr=1e-3, **kw)
        self.opt_c = torch.optim.Adam(self.critics.parameters(), lr=1e-3, **kw)
        self.n = 0

    def update(self, b: TensorDict) -> None:
        s, a = b["observation"], b["action"]
        s2, r = b["next", "observation"], b["next", "reward"]
        notdone = 1.0 - b["next", "terminated"].float()
        with torch.no_grad():
            noise = (torch.randn_like(a) * 0.2).clamp(-0.5, 0.5)
            a2 = (self.actor_t(s2) + noise).clamp(-1, 1)
            q_t = torch.min(self.critics_t[0](s2, a2), self.critics_t[1](s2, a2))
            y = r + 0.99 * notdone * q_t
        loss = sum(((c(s, a) - y) ** 2).mean() for c in self.critics)
        self.opt_c.zero_grad(set_to_none=True)
        loss.backward()
        self.opt_c.step()
        self.n += 1
        if self.n % 2 == 0:
            actor_loss = -self.critics[0](s, self.actor(s)).mean()
            self.opt_a.zero_grad(set_to_none=True)
            actor_loss.backward()
            self.opt_a.step()
            with torch.no_grad():
                for net, tgt in ((self.actor, self.actor_t), (self.critics, self.critics_t)):
                    for p, pt in zip(net.parameters(), tgt.parameters(), strict=True):
                        pt.lerp_(p, 0.005)


def rates(updates: dict, batches, rounds: int, seconds: float) -> dict[str, float]:
    """Median updates/s of each variant over ``rounds`` interleaved rounds of ``seconds``
    (the host is noisy: interleaving exposes every variant to the same load)."""
    for update in updates.values():
        for b in batches[:5]:
            update(b)
    runs: dict[str, list[float]] = {name: [] for name in updates}
    for _ in range(rounds):
        for name, update in updates.items():
            n, t0 = 0, time.perf_counter()
            while time.perf_counter() - t0 < seconds:
                update(batches[n % len(batches)])
                n += 1
            runs[name].append(n / (time.perf_counter() - t0))
    return {name: statistics.median(r) for name, r in runs.items()}


def profile(td3, batches, updates: int = 300) -> None:
    """cProfile of hmrl's update, the 15 largest own times."""
    import cProfile
    import pstats

    prof = cProfile.Profile()
    prof.enable()
    for i in range(updates):
        td3_update(td3, batches[i % len(batches)], 2)
    prof.disable()
    pstats.Stats(prof).sort_stats("tottime").print_stats(15)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, nargs="+", default=[40, 128, 256])
    parser.add_argument("--widths", type=int, nargs=2, default=[800, 600])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=1.0, help="per round and variant")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--profile", action="store_true",
                        help="also print a cProfile of hmrl's update at each batch size")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    gen = torch.Generator().manual_seed(0)
    widths = tuple(args.widths)
    print(f"torch {torch.__version__}, {args.threads} threads, widths {widths}, "
          f"median of {args.rounds} interleaved rounds of {args.seconds} s (updates/s)")
    print(f"{'batch':>6} {'plain':>8} {'plain fused':>12} {'hmrl':>8} {'hmrl/fused':>11}")
    for batch in args.batch:
        batches = [random_batch(batch, gen) for _ in range(16)]
        td3 = make_td3(Bounded(-1.0, 1.0, shape=(2,)), ModelConfig(widths, widths),
                       AlgoConfig(batch_size=batch))
        r = rates({"plain": PlainTD3(widths, fused=False).update,
                   "fused": PlainTD3(widths, fused=True).update,
                   "hmrl": lambda b, td3=td3: td3_update(td3, b, 2)},
                  batches, args.rounds, args.seconds)
        print(f"{batch:>6} {r['plain']:>8.1f} {r['fused']:>12.1f} {r['hmrl']:>8.1f} "
              f"{r['hmrl'] / r['fused']:>11.2f}", flush=True)
        if args.profile:
            profile(td3, batches)


if __name__ == "__main__":
    main()
