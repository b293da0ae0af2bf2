"""The paper's figures from logged runs, as PNG and SVG.

    python scripts/plot.py training LABEL=RUN_DIR ... --out FIG      # Fig. 8
    python scripts/plot.py returns LABEL=EVAL_DIR ... --out FIG      # Figs. 9 / 11
    python scripts/plot.py epochs LABEL=EVAL_DIR ... --out FIG       # Figs. 10 / 13
    python scripts/plot.py trajectory --checkpoint ACTOR --out FIG \\
        [--scenario 0] [overrides: env=trap_field experiment=ltp_drl ...]   # Fig. 12
    python scripts/plot.py seeds --results docs/results --label A B ... --out FIG [--arena ...]
    python scripts/plot.py curves LABEL=RUN_DIR ... --out FIG [--x frames|minutes] [--target 0.9]
    python scripts/plot.py suite --results DIR --label A B ... --arena F1 F2 ... --out FIG

RUN_DIR holds a training ``metrics.csv``; EVAL_DIR is an ``hmrl-eval`` output folder. Several
folders per label (the seeds of a variant): ``LABEL=DIR1,DIR2`` or a quoted glob
``'LABEL=docs/results/hmcdm_300k_seed*/eval_trap_field'``; curves become the mean with the
min-max band over seeds. The
trajectory runs one evaluation scenario (index ``--scenario``, the same scenarios as
``hmrl-eval``) with the checkpoint and the composed config, and marks the LTPs driven to.
"""

from __future__ import annotations

import argparse
import glob
import sys
from pathlib import Path


def _pairs(items: list[str]) -> dict[str, list[Path]]:
    out = {}
    for item in items:
        label, sep, paths = item.partition("=")
        if not sep:
            raise SystemExit(f"plot: expected LABEL=PATH, got {item!r}")
        folders = []
        for pattern in paths.split(","):
            matches = sorted(glob.glob(pattern)) if glob.has_magic(pattern) else [pattern]
            if not matches or not all(Path(m).exists() for m in matches):
                raise SystemExit(f"plot: {label}: no such folder {pattern!r}")
            if any(Path(m).is_dir() for m in matches):  # run_seed* also matches run_seed0.log
                matches = [m for m in matches if Path(m).is_dir()]
            folders += [Path(m) for m in matches]
        out[label] = folders
    return out


def _trajectory(args) -> None:
    from hmrl.evaluation import run_episode
    from hmrl.experiment import compose
    from hmrl.plots import trajectory
    from hmrl.training.policy import load_actor

    cfg = compose(args.overrides)
    ep = run_episode(cfg, load_actor(args.checkpoint), args.scenario)
    policy = Path(args.checkpoint).parent.name or args.checkpoint
    title = (f"{cfg.name} ({policy}), {ep['arena'].name} scenario {args.scenario}: "
             f"{ep['outcome']} in {ep['steps']} steps")
    print(*trajectory(ep["arena"], ep["poses"], ep["goal"], args.out, ltps=ep["ltps"],
                      title=title))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="figure", required=True)
    for name in ("training", "returns", "epochs"):
        p = sub.add_parser(name)
        p.add_argument("runs", nargs="+", help="LABEL=PATH")
        p.add_argument("--out", required=True, help="output path without extension")
        if name == "epochs":
            p.add_argument("--title", default=None, help="e.g. the arena")
    p = sub.add_parser("curves")
    p.add_argument("runs", nargs="+", help="LABEL=PATH (run folders with evals.csv)")
    p.add_argument("--out", required=True, help="output path without extension")
    p.add_argument("--x", choices=("frames", "minutes"), default="frames")
    p.add_argument("--target", type=float, default=None, help="e.g. 0.9")
    p = sub.add_parser("trajectory")
    p.add_argument("--checkpoint", required=True)
    p.add_argument("--scenario", type=int, default=0)
    p.add_argument("--out", required=True)
    p.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. env=trap_field")
    p = sub.add_parser("seeds")
    p.add_argument("--results", default="docs/results")
    p.add_argument("--label", nargs="+", required=True)
    p.add_argument("--arena", nargs="*", default=None)
    p.add_argument("--out", required=True)
    p = sub.add_parser("suite")
    p.add_argument("--results", default="docs/results/suite")
    p.add_argument("--label", nargs="+", required=True)
    p.add_argument("--arena", nargs="+", required=True)
    p.add_argument("--out", required=True)
    args, extra = parser.parse_known_args(argv)
    if args.figure == "trajectory":
        args.overrides = [*args.overrides, *extra]
    elif extra:
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    if args.figure == "trajectory":
        _trajectory(args)
        return 0
    from hmrl import plots

    if args.figure == "seeds":
        try:
            print(*plots.seed_success(args.results, args.label, args.out, args.arena))
        except ValueError as err:  # nothing to draw: one line, not a traceback
            parser.error(str(err))
        return 0
    if args.figure == "suite":
        from hmrl.reporting import aggregate, load_evaluations

        records = [r for r in load_evaluations(args.results)
                   if r.label in args.label and r.arena in args.arena]
        rows = sorted(aggregate(records), key=lambda r: (args.arena.index(r.arena),
                                                          args.label.index(r.label)))
        if not rows:
            parser.error(f"no evaluation of {args.label} on {args.arena} in {args.results}")
        print(*plots.suite_success(rows, args.out))
        return 0
    if args.figure == "curves":
        print(*plots.learning_curves(_pairs(args.runs), args.out, args.x, args.target))
        return 0
    if args.figure == "epochs":
        print(*plots.epoch_metrics(_pairs(args.runs), args.out, title=args.title))
        return 0
    fn = {"training": plots.training_curves, "returns": plots.episode_returns}[args.figure]
    print(*fn(_pairs(args.runs), args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
