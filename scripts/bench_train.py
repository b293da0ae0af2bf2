"""Benchmark: time-to-policy. Trains an experiment from scratch (Basic-DRL by default) for each
seed, evaluates it on fixed scenarios every minute of training time, and reports the training
wall time until the evaluation success first reaches 80 % and 90 %.

The clock is training time: the periodic evaluations (``train.eval_every_minutes``) are timed
apart and excluded. They use the evaluation scenarios ``--first-scenario`` + 0, 1, ... of the
experiment's arena: fixed, disjoint from the training streams, and (default 100000) from the
range 0, 1, ... that hmrl's reported evaluations use, so choosing a recipe by this benchmark
does not tune it on reported scenarios. Each run stops at ``--minutes`` of training time, or
earlier once an evaluation reaches ``--stop-at``. Runs go one after another (a time benchmark
must not share the cores); each keeps its folder (``evals.csv``, ``metrics.csv``,
``actor.pt``) under ``--out``; a seed whose folder already holds ``evals.csv`` and
``summary.json`` is read, not retrained (delete the folder to rerun it).

Run: ``python scripts/bench_train.py [--experiment basic_drl_fast] [--seeds 0 1 2]
[--minutes 12] [--stop-at 0.9] [--eval-episodes 50] [--first-scenario 100000] [--out DIR]
[override ...]`` (extra arguments are Hydra overrides, e.g. ``algo.utd_ratio=0.5``).
"""

from __future__ import annotations

import argparse
import csv
import json
import logging
import os
import platform
import statistics
from pathlib import Path

import torch

from hmrl.experiment import compose
from hmrl.training import train

THRESHOLDS = (0.8, 0.9)


def time_to(rows: list[dict], threshold: float) -> float | None:
    """Training seconds at the first evaluation with success >= ``threshold`` (None: never)."""
    for row in rows:
        if float(row["success_rate"]) >= threshold:
            return float(row["train_s"])
    return None


def run_seed(experiment: str, seed: int, args, overrides: list[str]) -> list[dict]:
    run_dir = Path(args.out) / f"{experiment}_seed{seed}"
    evals = run_dir / "evals.csv"
    if not (evals.exists() and (run_dir / "summary.json").exists()):
        cfg = compose([
            f"experiment={experiment}", f"seed={seed}", "logger.progress_bar=false",
            f"train.eval_every_minutes={args.eval_every}", "train.eval_every_frames=0",
            f"train.eval_episodes={args.eval_episodes}", f"train.eval_seed={args.eval_seed}",
            f"train.eval_first_scenario={args.first_scenario}",
            f"train.max_wall_minutes={args.minutes}", f"train.stop_at_eval_success={args.stop_at}",
            "train.total_frames=100000000", *overrides,
        ])
        train(cfg, run_dir)
    with open(evals, newline="") as f:
        return list(csv.DictReader(f))


def fmt(seconds: float | None) -> str:
    return "never" if seconds is None else f"{seconds / 60:.1f} min"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiment", default="basic_drl_fast")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--minutes", type=float, default=12.0, help="training time per seed")
    parser.add_argument("--stop-at", type=float, default=0.9,
                        help="stop a seed at the first evaluation reaching this (0: never)")
    parser.add_argument("--eval-every", type=float, default=1.0, help="minutes of training")
    parser.add_argument("--eval-episodes", type=int, default=50)
    parser.add_argument("--eval-seed", type=int, default=1000, help="the evaluations' noise")
    parser.add_argument("--first-scenario", type=int, default=100_000)
    parser.add_argument("--out", default="outputs/bench_train")
    args, overrides = parser.parse_known_args()
    logging.getLogger("torchrl").setLevel(logging.WARNING)  # its INFO lines: noise here
    # (torchrl is imported above, with hmrl, so its own level setting came first)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__}; "
          f"{args.experiment} {' '.join(overrides)}; eval every {args.eval_every} min of "
          f"training, {args.eval_episodes} episodes from scenario {args.first_scenario}, "
          f"noise seed {args.eval_seed}")
    print(f"{'seed':>4} {'to 80 %':>9} {'to 90 %':>9} {'best':>5} {'frames':>9} "
          f"{'updates':>8}  success at each evaluation")
    reached: dict[float, list[float | None]] = {t: [] for t in THRESHOLDS}
    for seed in args.seeds:
        rows = run_seed(args.experiment, seed, args, overrides)
        for t in THRESHOLDS:
            reached[t].append(time_to(rows, t))
        best = max(float(r["success_rate"]) for r in rows)
        curve = " ".join(f"{float(r['success_rate']):.2f}" for r in rows)
        summary = json.loads((Path(args.out) / f"{args.experiment}_seed{seed}" /
                              "summary.json").read_text())
        print(f"{seed:>4} {fmt(reached[0.8][-1]):>9} {fmt(reached[0.9][-1]):>9} {best:>5.2f} "
              f"{summary['frames']:>9} {summary['updates']:>8}  {curve}", flush=True)
    for t in THRESHOLDS:
        times = [x for x in reached[t] if x is not None]
        median = fmt(statistics.median(times)) if len(times) == len(reached[t]) else "n/a"
        print(f"time to {100 * t:.0f} %: median {median}, reached by {len(times)} of "
              f"{len(reached[t])} seeds, worst {fmt(max(times)) if times else 'never'}"
              f"{'' if len(times) == len(reached[t]) else ' (of those reaching it)'}")


if __name__ == "__main__":
    main()
