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
    from hydra import compose, initialize_config_dir

    from hmrl.cli import _conf_dir, run_config
    from hmrl.evaluation import run_episode
    from hmrl.plots import trajectory
    from hmrl.training.policy import load_actor

    with initialize_config_dir(version_base="1.3", config_dir=_conf_dir()):
        cfg = run_config(compose("config", overrides=args.overrides))
    ep = run_episode(cfg, load_actor(args.checkpoint), args.scenario)
    title = f"scenario {args.scenario}: {ep['outcome']} in {ep['steps']} steps"
    print(*trajectory(ep["arena"], ep["poses"], ep["goal"], args.out, ltps=ep["ltps"],
                      title=title))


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
