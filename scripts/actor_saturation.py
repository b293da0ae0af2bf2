"""Is a policy stuck in tanh saturation? Pre-tanh outputs of actors on env observations.

For each ``actor.pt`` it runs the standard stack of ``standard`` with uniform random actions
(``--robots`` robots, ``--steps`` steps, seed ``--seed``), feeds the observations seen to the
actor and prints, per action dimension, the median |pre-tanh output| and the share of actions
within 0.01 of +-1. A TD3 actor with |pre-tanh| in the tens gets no gradient from its critic
(tanh' ~ 1e-9 and less) and keeps its action whatever it sees: the runs of docs/results.md,
"Sample efficiency", that stood still for the rest of training (v = 0, |omega| = 1).

Run: ``python scripts/actor_saturation.py RUN/actor.pt [...] [--steps 60] [--robots 16]
[--seed 5]`` (globs welcome: ``docs/results/curves/*/actor.pt``).
"""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> None:
    import torch

    from hmrl.envs import make_env
    from hmrl.training.policy import load_actor

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("actors", nargs="+")
    parser.add_argument("--steps", type=int, default=60)
    parser.add_argument("--robots", type=int, default=16)
    parser.add_argument("--seed", type=int, default=5)
    args = parser.parse_args(argv)
    env = make_env(args.robots, seed=args.seed)
    gen = torch.Generator().manual_seed(args.seed)
    td, seen = env.reset(), []
    for _ in range(args.steps):
        td["action"] = torch.rand(env.action_spec.shape, generator=gen) * 2 - 1
        _, td = env.step_and_maybe_reset(td)
        seen.append(td["observation"].clone())
    observations = torch.cat(seen)
    print("| actor | median abs pre-tanh (v, omega) | share saturated (v, omega) | mean action |")
    print("|---|---|---|---|")
    for path in args.actors:
        module = load_actor(path).module
        with torch.no_grad():
            pre = module.preactivation(observations)
        action = torch.tanh(pre)
        median = pre.abs().median(0).values.tolist()
        saturated = (action.abs() > 0.99).float().mean(0).tolist()
        mean = action.mean(0).tolist()
        print(f"| {path} | {median[0]:.1f}, {median[1]:.1f} | {saturated[0]:.2f}, "
              f"{saturated[1]:.2f} | {mean[0]:+.2f}, {mean[1]:+.2f} |")
    env.close()


if __name__ == "__main__":
    sys.exit(main())
