"""Evaluate every trained run under a folder (a multirun sweep dir or docs/results) on the same
evaluation scenarios, and optionally the LTP variants on top of the H-MCDM runs.

For each ``<run>/actor.pt`` and each ``--env`` arena it writes ``<run>/eval_<arena>/`` (the
``hmrl-eval`` outputs); with ``--ltp``, runs whose folder name starts with ``hmcdm`` are also
evaluated as ``ltp_drl_on_<run>/`` and ``hmdrl_on_<run>/``. Finished evaluations are skipped
when their recorded protocol (epochs, episodes, noise seed) is the one asked for (rerun the
command after an interruption; ``--force`` redoes them); several copies of the
command may run side by side (each evaluation is claimed by one). A failing evaluation is
reported at the end and the others still run. Exit status: 0 when every evaluation is done,
1 when one failed, 3 when some were left to another copy still at work (listed: rerun once it
is done, so that none is taken for finished). Then ``python scripts/report.py --results DIR``.

Run: ``python scripts/evaluate_runs.py DIR [--env standard trap_field] [--ltp]
[--epochs 20 --episodes 50] [--seed 0] [extra Hydra overrides ...]``.
"""

from __future__ import annotations

import argparse
import sys
import traceback
from pathlib import Path


def jobs(root: Path, arenas: list[str], ltp: bool, seed: int = 0):
    """(output folder, Hydra overrides) for every evaluation to do.

    Every run is evaluated with the same env noise ``seed`` (not its training seed), so that
    all runs meet the same scenarios *and* the same noise: their episodes pair one to one.
    Each evaluation records the system it measures as its ``name`` (the run's experiment,
    or ``ltp_drl_on_<experiment>``), which ``report.py --paired`` finds runs by.
    """
    for actor in sorted(root.glob("*/actor.pt")):
        run = actor.parent
        base = [f"eval.checkpoint={quoted(actor)}", f"seed={seed}"]
        trained = _experiment_of(run)
        variants = [(run, [f"name={trained}"] if trained else [])]
        if ltp and run.name.startswith("hmcdm"):
            for system in ("ltp_drl", "hmdrl"):
                variants.append((root / f"{system}_on_{run.name}", [
                    f"experiment={system}", *([f"name={system}_on_{trained}"] if trained else [])]))
        for folder, extra in variants:
            for arena in arenas:
                yield folder / f"eval_{arena}", [f"env={arena}", *extra, *base]


def _experiment_of(run: Path) -> str | None:
    """The experiment a run was trained as (the ``name`` in its config.json), if recorded."""
    import json
    import re

    try:
        name = json.loads((run / "config.json").read_text()).get("name")
    except (OSError, ValueError, AttributeError):
        return None
    return name if isinstance(name, str) and re.fullmatch(r"[\w.-]+", name) else None


def quoted(path: Path) -> str:
    """A path as a Hydra override value: quoted, since sweep folder names hold ``=`` and
    ``,`` (``hmcdm_300k_fusion.w_m=0.25_seed0``) that the override grammar would parse."""
    return "'" + str(path).replace("'", "\\'") + "'"


CLAIM = ".evaluating.lock"


def claim(out: Path):
    """Take ``out`` for this process: an OS file lock (``filelock``) on ``out/.evaluating.lock``,
    so that two ``evaluate_runs.py`` started side by side never do the same evaluation. The
    lock dies with its process, so an interrupted run leaves nothing stale behind. Returns the
    held lock (release it when done) or None when another process holds it."""
    from filelock import FileLock, Timeout

    out.mkdir(parents=True, exist_ok=True)
    lock = FileLock(out / CLAIM)
    try:
        lock.acquire(timeout=0)
    except Timeout:
        return None
    return lock


def same_protocol(out: Path, epochs: int, episodes: int, seed: int) -> bool:
    """Whether the finished evaluation in ``out`` used this protocol (its eval_config.json:
    epochs, episodes per epoch, env noise seed)."""
    import json

    try:
        record = json.loads((out / "eval_config.json").read_text())
        return (record["eval"]["epochs"], record["eval"]["episodes_per_epoch"],
                record["seed"]) == (epochs, episodes, seed)
    except (OSError, ValueError, KeyError):
        return False


def main(argv: list[str] | None = None) -> int:
    from hmrl.experiment import compose, evaluate_run

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", type=Path)
    parser.add_argument("--env", nargs="+", default=["standard"])
    parser.add_argument("--ltp", action="store_true")
    parser.add_argument("--epochs", type=int, default=20)
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0,
                        help="env noise seed of every evaluation (the same for all runs)")
    parser.add_argument("--force", action="store_true")
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_intermixed_args(argv)
    todo = list(jobs(args.root, args.env, args.ltp, args.seed))
    if not todo:
        print(f"evaluate_runs: no */actor.pt under {args.root}", file=sys.stderr)
        return 1
    failed, elsewhere = [], []
    for out, overrides in todo:
        if (out / "summary.json").exists() and not args.force:
            if same_protocol(out, args.epochs, args.episodes, args.seed):
                print(f"skip (done): {out}")
                continue
            print(f"redo (done with another protocol): {out}")
        lock = claim(out)
        if lock is None:
            print(f"skip (another evaluate_runs.py is on it): {out}")
            elsewhere.append(out)
            continue
        overrides = [*overrides, f"eval.epochs={args.epochs}",
                     f"eval.episodes_per_epoch={args.episodes}",
                     "logger.progress_bar=false", f"eval.out_dir={quoted(out)}",
                     *args.overrides]
        print(f"evaluate: {out}  [{' '.join(overrides)}]", flush=True)
        try:
            evaluate_run(compose(overrides), out)
        except Exception as err:  # keep going; say which one failed and why
            failed.append((out, f"{type(err).__name__}: {err}"))
            traceback.print_exc()
        finally:
            lock.release()
    for out, why in failed:
        print(f"FAILED {out}: {why}", file=sys.stderr)
    if elsewhere:
        print(f"evaluate_runs: {len(elsewhere)} evaluation(s) still with another "
              f"evaluate_runs.py, not finished here (rerun when it is done): "
              f"{', '.join(str(o) for o in elsewhere)}", file=sys.stderr)
    return 1 if failed else 3 if elsewhere else 0


if __name__ == "__main__":
    sys.exit(main())
