"""The main job until trained policies exist: a scripted rollout in the default arena.

``python -m hmrl.demo [--seed 0] [--out demo_out]`` rolls out :class:`GapFollowerPolicy` for one
episode in the standard procedural arena, writes a top-down PNG of it and prints a one-line
summary; then runs a batch of episodes to report the scripted policy's outcome rates.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch


def main(argv: list[str] | None = None) -> None:
    from hmrl.envs import make_env
    from hmrl.policies import GapFollowerPolicy
    from hmrl.render import render_episode

    parser = argparse.ArgumentParser(description="hmrl demo: scripted rollout + PNG")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("demo_out"))
    parser.add_argument("--episodes", type=int, default=32,
                        help="episodes for the outcome summary (batched over 16 robots)")
    args = parser.parse_args(argv)

    policy = GapFollowerPolicy()
    env = make_env(1, seed=args.seed)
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
        title=f"GapFollowerPolicy, seed {args.seed}: {outcome} after {steps} steps",
    )
    print(f"episode seed={args.seed}: outcome={outcome} steps={steps} return={ret:.1f} "
          f"path={path_length:.2f} m -> {png}")
    env.close()

    counts = _batch_outcomes(policy, args.episodes, args.seed)
    total = sum(counts.values())
    rates = ", ".join(f"{k} {100 * v / total:.1f}%" for k, v in counts.items())
    print(f"GapFollowerPolicy over {total} episodes (seed {args.seed}, 16 robots): {rates}")


def _batch_outcomes(policy, episodes: int, seed: int) -> dict[str, int]:
    from hmrl.envs import make_env

    env = make_env(16, seed=seed + 1)
    counts = {"success": 0, "collision": 0, "timeout": 0}
    td = env.reset()
    with torch.no_grad():
        while sum(counts.values()) < episodes:
            td = policy(td)
            out, td = env.step_and_maybe_reset(td)
            for k in counts:
                counts[k] += int(out["next", "info", k].sum())
    env.close()
    return counts


if __name__ == "__main__":
    main()
