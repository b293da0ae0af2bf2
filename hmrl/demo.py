"""The main job: one episode in the standard arena as a PNG, and outcome rates.

``python -m hmrl.demo [--seed 0] [--out demo_out] [--policy PATH|scripted]`` rolls out the
committed Basic-DRL policy (``docs/results/basic_drl_seed0/actor.pt``; the scripted
:class:`GapFollowerPolicy` if it is missing or with ``--policy scripted``) for one episode of
the evaluation scenarios, writes a top-down PNG of it and prints a one-line summary, then the
outcome rates of the policy and of the scripted controller over a short batch of episodes.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch

DEFAULT_POLICY = (Path(__file__).resolve().parents[1] / "docs" / "results" / "basic_drl_seed0"
                  / "actor.pt")


def main(argv: list[str] | None = None) -> None:
    from hmrl.envs import make_env
    from hmrl.policies import GapFollowerPolicy
    from hmrl.render import render_episode

    parser = argparse.ArgumentParser(description="hmrl demo: scripted rollout + PNG")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("demo_out"))
    parser.add_argument("--episodes", type=int, default=50,
                        help="evaluation episodes for the outcome summary")
    parser.add_argument("--policy", default=str(DEFAULT_POLICY),
                        help="a policy file (actor.pt) or 'scripted'")
    args = parser.parse_args(argv)

    policies = {"GapFollowerPolicy": GapFollowerPolicy()}
    name = "GapFollowerPolicy"
    if args.policy != "scripted" and Path(args.policy).is_file():
        from hmrl.training.policy import load_actor

        name = Path(args.policy).name
        policies = {name: load_actor(args.policy), **policies}
    policy = policies[name]
    from hmrl.envs import ProceduralArena
    from hmrl.evaluation import EvaluationScenarios

    env = make_env(1, seed=args.seed,
                   scenario_source=EvaluationScenarios(ProceduralArena(), args.seed))
    with torch.no_grad():
        rollout = env.rollout(env.base_env.config.termination.max_steps, policy,
                              break_when_any_done=True)
    last = rollout[0, -1]["next"]
    outcome = next(k for k in ("success", "collision", "timeout") if bool(last["info", k]))
    poses = torch.cat((rollout["pose"][0], last["pose"].unsqueeze(0))).numpy()
    steps = rollout.shape[-1]
    ret = float(rollout["next", "reward"].sum())
    path_length = float(np.linalg.norm(np.diff(poses[:, :2], axis=0), axis=-1).sum())
    scenario = env.base_env.scenarios[0]
    png = render_episode(
        args.out / "episode.png", scenario.arena, poses, scenario.goal,
        ranges=last["lidar", "ranges"].numpy(), beam_angles=env.base_env.beam_angles,
        title=f"{name}, evaluation scenario {args.seed}: {outcome} after {steps} steps",
    )
    print(f"episode {args.seed} ({name}): outcome={outcome} steps={steps} return={ret:.1f} "
          f"path={path_length:.2f} m -> {png}")
    env.close()

    from hmrl.evaluation import evaluate

    for label, candidate in policies.items():
        s = evaluate(candidate, epochs=1, episodes_per_epoch=args.episodes,
                     num_robots=min(25, args.episodes), seed=args.seed).summary
        print(f"{label:>22} over {s['episodes']} evaluation episodes: success "
              f"{100 * s['success_rate']:.1f}%, collision {100 * s['collision_rate']:.1f}%, "
              f"timeout {100 * s['timeout_rate']:.1f}%, local optima {s['local_optimum_episodes']}")


if __name__ == "__main__":
    main()
