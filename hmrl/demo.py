"""The main job: the committed policies compared on the standard arena, a table and figures.

``python -m hmrl.demo [--episodes 40] [--epochs 4] [--seed 0] [--env standard]
[--out demo_out] [--suite-episodes 10]`` evaluates, on the same evaluation scenarios,

* **Basic-DRL** — ``docs/results/basic_drl_300k_seed0/actor.pt``;
* **H-MCDM** — ``docs/results/hmcdm_300k_seed0/actor.pt`` (trained with the simulated operator,
  evaluated alone);
* **LTP-DRL** — the H-MCDM policy driving to local target points (``experiment=ltp_drl``);
* **HM-DRL** — LTP-DRL plus the simulated person choosing LTPs (``experiment=hmdrl``);

prints the comparison table (:func:`hmrl.reporting.markdown_table`) and writes
``<out>/<model>/eval_<env>/`` (the ``hmrl-eval`` files), ``<out>/epochs.png|svg`` (per-epoch
success box plot and counts) and ``<out>/trajectory.png|svg`` (one HM-DRL episode with its
LTPs, on ``--trajectory-env``, default ``cul_de_sac``). ``--episodes`` is the total per
model (the paper's protocol is ``hmrl-eval eval=paper``: 5,000).

Then a quick benchmark suite (``--suite-episodes`` per family, 0 to skip; the full one is
``hmrl-bench``, docs/benchmark.md): the same four systems on the families
``--suite-families``, a suite table (:func:`hmrl.reporting.suite_table`) and
``<out>/suite/suite_success.png``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

RESULTS = Path(__file__).resolve().parents[1] / "docs" / "results"
BASIC = RESULTS / "basic_drl_300k_seed0" / "actor.pt"
HMCDM = RESULTS / "hmcdm_300k_seed0" / "actor.pt"

#: label -> (checkpoint, extra Hydra overrides)
MODELS = {
    "basic_drl": (BASIC, []),
    "hmcdm": (HMCDM, []),
    "ltp_drl": (HMCDM, ["experiment=ltp_drl"]),
    "hmdrl": (HMCDM, ["experiment=hmdrl"]),
}


def main(argv: list[str] | None = None) -> None:
    from hmrl.experiment import compose, evaluate_run
    from hmrl.plots import epoch_metrics
    from hmrl.reporting import aggregate, load_evaluations, markdown_table

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=40, help="evaluation episodes per model")
    parser.add_argument("--epochs", type=int, default=4)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--env", default="standard", help="arena preset (conf/env)")
    parser.add_argument("--trajectory-env", default="cul_de_sac",
                        help="arena of the HM-DRL trajectory figure: LTPs engage only once "
                             "the policy stalls, which an open arena seldom makes it do")
    parser.add_argument("--out", type=Path, default=Path("demo_out"))
    parser.add_argument("--suite-episodes", type=int, default=10,
                        help="episodes per benchmark family (0: no suite)")
    parser.add_argument("--suite-families", nargs="+",
                        default=["cul_de_sac", "rooms", "office", "clutter", "maze"])
    args = parser.parse_args(argv)
    if args.episodes % args.epochs:
        parser.error(f"--episodes ({args.episodes}) must be a multiple of --epochs "
                     f"({args.epochs})")
    for label, (checkpoint, _) in MODELS.items():
        if not checkpoint.is_file():
            raise SystemExit(f"hmrl demo: the committed {label} policy {checkpoint} is missing")
    for label, (checkpoint, extra) in MODELS.items():
        out = args.out / label / f"eval_{args.env}"
        overrides = [f"env={args.env}", *extra, f"eval.checkpoint={checkpoint}",
                     f"seed={args.seed}", f"eval.epochs={args.epochs}",
                     f"eval.episodes_per_epoch={args.episodes // args.epochs}",
                     "logger.progress_bar=false"]
        print(f"evaluating {label} ({args.episodes} episodes) ...", flush=True)
        evaluate_run(compose(overrides), out)
    rows = aggregate(load_evaluations(args.out))
    order = list(MODELS)
    rows.sort(key=lambda r: order.index(r.label) if r.label in order else len(order))
    print()
    print(markdown_table(rows))
    figures = epoch_metrics({label: args.out / label / f"eval_{args.env}"
                             for label in MODELS}, args.out / "epochs",
                            title=f"demo, env={args.env}")
    trajectory = _trajectory(args)
    print("figures:", *figures, *trajectory)
    if args.suite_episodes:
        _suite(args)


def _suite(args) -> None:
    """The four systems on the benchmark families, ``--suite-episodes`` each."""
    from hmrl.bench import BenchConfig, run_bench
    from hmrl.plots import suite_success
    from hmrl.reporting import aggregate, load_evaluations, suite_table

    root = args.out / "suite"
    bench = BenchConfig(families=tuple(args.suite_families), episodes=args.suite_episodes,
                        epochs=1, trajectories=0)
    print(f"\nbenchmark suite, {args.suite_episodes} episodes per family "
          f"(hmrl-bench for the full one) ...", flush=True)
    for label, (checkpoint, extra) in MODELS.items():
        run_bench([*extra, f"eval.checkpoint={checkpoint}", f"seed={args.seed}",
                   "logger.progress_bar=false"], root / f"{label}_seed{args.seed}",
                  BenchConfig(**{**bench.__dict__, "label": label}), quiet=True)
    rows = aggregate(load_evaluations(root))
    order = list(MODELS)
    rows.sort(key=lambda r: (args.suite_families.index(r.arena), order.index(r.label)))
    print()
    print(suite_table(rows))
    print("figures:", *suite_success(rows, root / "suite_success"))


def _trajectory(args):
    """One HM-DRL episode (evaluation scenario ``seed``) with the LTPs it drove to."""
    from hmrl.evaluation import run_episode
    from hmrl.experiment import compose
    from hmrl.plots import trajectory
    from hmrl.training.policy import load_actor

    cfg = compose([f"env={args.trajectory_env}", "experiment=hmdrl", f"seed={args.seed}"])
    ep = run_episode(cfg, load_actor(HMCDM), args.seed)
    return trajectory(ep["arena"], ep["poses"], ep["goal"], args.out / "trajectory",
                      ltps=ep["ltps"],
                      title=f"HM-DRL on hmcdm_300k seed 0, env={args.trajectory_env} scenario "
                            f"{args.seed}: {ep['outcome']} in {ep['steps']} steps, "
                            f"{ep['presses']} LTP key presses")


if __name__ == "__main__":
    main()
