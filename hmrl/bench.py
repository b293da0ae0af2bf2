"""``hmrl-bench``: one system evaluated on every family of the benchmark suite.

For each family it runs the ``hmrl-eval`` protocol on the family's fixed evaluation scenarios
and writes ``<out>/eval_<family>/`` (``episodes.csv``, ``epochs.csv``, ``summary.json``,
``eval_config.json``: the layout ``scripts/report.py`` and ``scripts/evaluate_runs.py`` use,
so ``report.py --paired`` pairs systems per family), then ``suite.md`` / ``suite.json`` (the
suite table) and the figures ``suite_success.png`` (success per family with 95 % Wilson
intervals) and ``suite_trajectories.png`` (a few episodes per family).

A family is a ``conf/env`` option (``standard``, ``trap_field``, ``cul_de_sac``, ``rooms``,
``office``, ``clutter``, ``maze``, or any other) or ``maps:<folder>`` (the user's map files).
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = ["DEFAULT_FAMILIES", "BenchConfig", "family_overrides", "run_bench"]

DEFAULT_FAMILIES = ("standard", "trap_field", "cul_de_sac", "rooms", "office", "clutter",
                    "maze")


@dataclass(frozen=True)
class BenchConfig:
    """``families`` to run, ``episodes`` per family split in ``epochs``, ``trajectories``
    per family for the grid figure, ``label`` of the system (default: the run's name)."""

    families: tuple[str, ...] = DEFAULT_FAMILIES
    episodes: int = 200
    epochs: int = 4
    trajectories: int = 3
    label: str | None = None

    def __post_init__(self) -> None:
        if not self.families:
            raise ValueError("bench.families must name at least one family")
        if self.episodes < 1 or self.epochs < 1 or self.episodes % self.epochs:
            raise ValueError(f"bench.episodes ({self.episodes}) must be a positive multiple "
                             f"of bench.epochs ({self.epochs})")
        if self.trajectories < 0:
            raise ValueError("bench.trajectories must be >= 0")


def family_overrides(family: str) -> tuple[str, list[str]]:
    """The folder name and the Hydra overrides of a family entry."""
    if family.startswith("maps:"):
        folder = family[len("maps:"):]
        if not Path(folder).is_dir():
            raise FileNotFoundError(f"bench: maps folder {folder!r} does not exist")
        name = "maps_" + Path(folder).resolve().name
        return name, ["env=standard", "env.scenario.family=maps",
                      f"env.scenario.maps_dir='{folder}'"]
    return family, [f"env={family}", "env.scenario.check_solvable=true"]


def run_bench(overrides: Sequence[str], out_dir: str | Path, bench: BenchConfig | None = None,
              progress: bool = False, quiet: bool = False) -> dict:
    """Evaluate the system of ``overrides`` (``hmrl-eval`` overrides) on every family of
    ``bench``; write everything under ``out_dir``; return the suite summary (``quiet``: print
    only one line per family)."""
    from hmrl.evaluation import run_episode
    from hmrl.experiment import compose, evaluate_run, load_policy
    from hmrl.plots import suite_success, trajectory_grid
    from hmrl.reporting import aggregate, load_evaluations, suite_table

    bench = bench or BenchConfig()
    out = Path(out_dir)
    per_epoch = bench.episodes // bench.epochs
    keep = [o for o in overrides if not o.startswith(("env=", "eval.out_dir=", "bench."))]
    timings, cells, label = {}, {}, bench.label
    for family in bench.families:
        name, extra = family_overrides(family)
        cfg = compose([*keep, *extra, f"eval.epochs={bench.epochs}",
                       f"eval.episodes_per_epoch={per_epoch}", "eval.out_dir=null"],
                      config_name="bench")
        label = label or cfg.name
        t0 = time.perf_counter()
        summary = evaluate_run(cfg, out / f"eval_{name}", progress=progress)
        timings[name] = round(time.perf_counter() - t0, 1)
        print(f"bench {label} {name}: success {100 * summary['success_rate']:.1f} % "
              f"({bench.episodes} episodes, {timings[name]} s)", flush=True)
        if bench.trajectories:  # one episode (its own arena) per panel
            policy = load_policy(cfg)
            first = cfg.eval.first_scenario
            for j in range(first, first + bench.trajectories):
                cells[(name, f"{label}, scenario {j}")] = [run_episode(cfg, policy, j)]
    records = [r for r in load_evaluations(out.parent) if r.path.parent == out]
    for r in records:
        r.label = label
    rows = aggregate(records)
    order = [family_overrides(f)[0] for f in bench.families]
    rows.sort(key=lambda r: order.index(r.arena) if r.arena in order else len(order))
    table = suite_table(rows)
    (out / "suite.md").write_text(table)
    result = {"system": label, "episodes_per_family": bench.episodes, "seconds": timings,
              "families": {r.arena: _row_summary(r) for r in rows}}
    (out / "suite.json").write_text(json.dumps(result, indent=2) + "\n")
    figures = [*suite_success(rows, out / "suite_success")]
    if cells:
        figures += trajectory_grid(cells, out / "suite_trajectories")
    if not quiet:
        print(table)
        print("figures:", *figures)
    return result


def _row_summary(row) -> dict:
    mean, low, high = row.success
    return {"success_rate": mean, "success_ci95": [low, high], "collision_rate": row.collision,
            "local_optimum_episodes": row.local_optimum, **row.extra}
