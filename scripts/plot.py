"""The paper's figures from logged runs, as PNG and SVG.

    python scripts/plot.py training LABEL=RUN_DIR ... --out FIG      # Fig. 8
    python scripts/plot.py returns LABEL=EVAL_DIR ... --out FIG      # Figs. 9 / 11
    python scripts/plot.py epochs LABEL=EVAL_DIR ... --out FIG       # Figs. 10 / 13
    python scripts/plot.py trajectory --checkpoint ACTOR --out FIG \\
        [--scenario 0] [overrides: env=trap_field experiment=ltp_drl ...]   # Fig. 12

RUN_DIR holds a training ``metrics.csv``; EVAL_DIR is an ``hmrl-eval`` output folder. The
trajectory runs one evaluation scenario (index ``--scenario``, the same scenarios as
``hmrl-eval``) with the checkpoint and the composed config, and marks the LTPs driven to.
"""

from __future__ import annotations

import argparse
import sys


def _pairs(items: list[str]) -> dict[str, str]:
    out = {}
    for item in items:
        label, sep, path = item.partition("=")
        if not sep:
            raise SystemExit(f"plot: expected LABEL=PATH, got {item!r}")
        out[label] = path
    return out


def _trajectory(args) -> None:
    import numpy as np
    import torch
    from hydra import compose, initialize_config_dir
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    from hmrl.cli import _conf_dir, run_config
    from hmrl.envs import make_env, make_scenario_source
    from hmrl.evaluation import EvaluationScenarios
    from hmrl.ltp import add_ltp
    from hmrl.plots import trajectory
    from hmrl.training.policy import load_actor

    with initialize_config_dir(version_base="1.3", config_dir=_conf_dir()):
        cfg = run_config(compose("config", overrides=args.overrides))
    scenarios = EvaluationScenarios(make_scenario_source(cfg.env.scenario),
                                    first_index=args.scenario)
    env = make_env(1, cfg.env, seed=cfg.seed, scenario_source=scenarios)
    add_ltp(env, cfg.ltp)
    actor = load_actor(args.checkpoint)
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        out = env.rollout(cfg.env.termination.max_steps, actor, break_when_any_done=True)
    base = env.base_env
    scenario = base.scenarios[0]
    poses = torch.cat((out["pose"][0, :1], out["next", "pose"][0])).numpy()
    ltps = None
    if cfg.ltp.enabled:
        engaged = out["next", "ltp", "engaged"][0, :, 0]
        ltps = np.unique(out["next", "ltp", "selected"][0][engaged].numpy().round(3), axis=0)
    info = out["next", "info"][0, -1]
    outcome = next((k for k in ("success", "collision", "timeout") if bool(info[k])), "running")
    title = f"scenario {args.scenario}: {outcome} in {out.shape[-1]} steps"
    paths = trajectory(scenario.arena, poses, scenario.goal, args.out, ltps=ltps, title=title)
    print(*paths)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="figure", required=True)
    for name in ("training", "returns", "epochs"):
        p = sub.add_parser(name)
        p.add_argument("runs", nargs="+", help="LABEL=PATH")
        p.add_argument("--out", required=True, help="output path without extension")
    p = sub.add_parser("trajectory")
    p.add_argument("--checkpoint", required=True)
    p.add_argument("--scenario", type=int, default=0)
    p.add_argument("--out", required=True)
    p.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. env=trap_field")
    args, extra = parser.parse_known_args(argv)
    if args.figure == "trajectory":
        args.overrides = [*args.overrides, *extra]
    elif extra:
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    if args.figure == "trajectory":
        _trajectory(args)
        return 0
    from hmrl import plots

    fn = {"training": plots.training_curves, "returns": plots.episode_returns,
          "epochs": plots.epoch_metrics}[args.figure]
    print(*fn(_pairs(args.runs), args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
