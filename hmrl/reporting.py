"""Aggregate logged runs into tables and figures (used by ``scripts/report.py`` and
``scripts/plot.py``).

A results folder holds one sub-folder per run, named ``<label>_seed<k>`` (or any name: then it
is its own label), each with optional ``metrics.csv`` (training log) and ``eval_<arena>/``
folders written by ``hmrl-eval`` (``summary.json``, ``epochs.csv``, ``episodes.csv``).
"""

from __future__ import annotations

import csv
import json
import math
import re
import statistics
from dataclasses import dataclass, field
from pathlib import Path

__all__ = [
    "PAPER_SUCCESS",
    "EvalRecord",
    "Paired",
    "Row",
    "aggregate",
    "curve_pairs_table",
    "curve_table",
    "ema",
    "load_evaluations",
    "markdown_table",
    "mean_ci",
    "pair_labels",
    "paired_comparison",
    "paired_table",
    "read_csv",
    "resolve_labels",
    "sign_test",
    "suite_table",
    "training_table",
    "wilson_interval",
    "write_between_markers",
]

#: The paper's success rates (Figs. 10 and 13, 5,000 episodes each), for reference columns.
PAPER_SUCCESS = {"basic_drl": 77.58, "hmcdm": 83.5, "ltp_drl": 87.14, "hmdrl": 93.26,
                 "human_only": 62.2}

_SEED = re.compile(r"^(?P<label>.+)_seed(?P<seed>\d+)$")
# two-sided 95 % Student t quantiles for 1..30 degrees of freedom
_T95 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
        2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
        2.060, 2.056, 2.052, 2.048, 2.045, 2.042]


def read_csv(path: str | Path) -> list[dict]:
    """Rows of a CSV file with numbers converted (float, or int where integral text)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return [{k: _number(v) for k, v in row.items()} for row in rows]


def _number(text: str):
    if text in ("True", "False"):
        return text == "True"
    try:
        return int(text)
    except ValueError:
        try:
            return float(text)
        except ValueError:
            return text


def ema(values, alpha: float = 0.1) -> list[float]:
    """Exponential moving average (the paper's smoothing of Figs. 9, 11, 13)."""
    if not 0 < alpha <= 1:
        raise ValueError(f"EMA alpha must be in (0, 1], got {alpha}")
    out, acc = [], None
    for v in values:
        acc = v if acc is None else alpha * v + (1 - alpha) * acc
        out.append(acc)
    return out


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a binomial proportion."""
    if n <= 0:
        raise ValueError("wilson_interval needs n > 0")
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


def mean_ci(values: list[float]) -> tuple[float, float, float]:
    """Mean and 95 % Student-t interval over seeds (the interval is the mean when n = 1)."""
    n = len(values)
    if n == 0:
        raise ValueError("mean_ci needs at least one value")
    mean = statistics.fmean(values)
    if n == 1:
        return mean, mean, mean
    t = _T95[min(n - 1, len(_T95)) - 1]
    half = t * statistics.stdev(values) / math.sqrt(n)
    return mean, mean - half, mean + half


@dataclass
class EvalRecord:
    """One ``hmrl-eval`` output folder."""

    label: str
    seed: int | None
    arena: str
    path: Path
    summary: dict
    experiment: str | None = None  # the config's ``name`` (eval_config.json / config.json)


def load_evaluations(results: str | Path) -> list[EvalRecord]:
    """Every ``<run>/eval_<arena>/summary.json`` under ``results``, sorted by label, arena."""
    records = []
    for summary in sorted(Path(results).glob("*/eval_*/summary.json")):
        run, arena = summary.parent.parent.name, summary.parent.name[len("eval_"):]
        match = _SEED.match(run)
        label, seed = (match["label"], int(match["seed"])) if match else (run, None)
        try:
            data = json.loads(summary.read_text())
        except json.JSONDecodeError as err:
            raise ValueError(f"{summary}: not valid JSON ({err})") from None
        for key in ("episodes", "success_rate", "collision_rate"):
            if key not in data:
                raise ValueError(f"{summary}: missing {key!r}")
        config = _run_config(summary.parent)
        if seed is None and isinstance(config.get("seed"), int):
            seed = config["seed"]
        records.append(EvalRecord(label, seed, arena, summary.parent, data, config.get("name")))
    return records


def _run_config(eval_dir: Path) -> dict:
    """What an evaluation ran: its ``eval_config.json``, else its run's ``config.json``."""
    for path in (eval_dir / "eval_config.json", eval_dir.parent / "config.json"):
        if path.exists():
            try:
                return json.loads(path.read_text())
            except json.JSONDecodeError:
                return {}
    return {}


def resolve_labels(records: list[EvalRecord], wanted: str) -> list[str]:
    """The labels a name means: itself when it is a label, else the labels of every run
    whose experiment (the ``name`` in its config) it is — a sweep with extra overrides
    (``train=smoke``) names its folders ``<experiment>_<overrides>_seed<k>``."""
    if any(r.label == wanted for r in records):
        return [wanted]
    return sorted({r.label for r in records if r.experiment == wanted})


def pair_labels(records: list[EvalRecord], a: str, b: str) -> list[tuple[str, str]]:
    """The label pairs that ``--paired A:B`` compares: the labels themselves, or, by
    experiment name, each variant of A with the variant of B that has the same overrides
    (the same folder suffix after the experiment's name)."""
    found = {name: resolve_labels(records, name) for name in (a, b)}
    for name, labels in found.items():
        if not labels:
            raise ValueError(f"no evaluation labelled {name!r} or of experiment {name!r}")
    if len(found[a]) == len(found[b]) == 1:
        return [(found[a][0], found[b][0])]

    def suffix(label: str, name: str) -> str:
        return label[len(name):] if label.startswith(name) else label

    of_b = {suffix(label, b): label for label in found[b]}
    pairs = [(label, of_b[suffix(label, a)]) for label in found[a] if suffix(label, a) in of_b]
    if not pairs:
        raise ValueError(f"{a!r} ({', '.join(found[a])}) and {b!r} ({', '.join(found[b])}) "
                         "have no variant in common")
    return pairs


@dataclass
class Row:
    """One (label, arena) line of the comparison table."""

    label: str
    arena: str
    seeds: int
    episodes: int
    success: tuple[float, float, float]  # mean, low, high (fractions)
    ci: str  # "seeds" (Student t over seeds) or "episodes" (Wilson, one seed)
    collision: float
    local_optimum: float  # share of episodes flagged stuck at least once
    trapped_failed: float | None = None  # share flagged stuck that did not reach the goal
    extra: dict = field(default_factory=dict)


def _episodes(record: EvalRecord) -> list[dict] | None:
    """The per-episode rows of an evaluation (``episodes.csv``), None when it has none."""
    path = record.path / "episodes.csv"
    return read_csv(path) if path.exists() else None


def _trapped_failed(record: EvalRecord) -> float | None:
    """Share of episodes flagged by the local-optimum rule that then failed (collision or
    timeout): the robot was trapped and did not get out. None without ``episodes.csv``."""
    rows = _episodes(record)
    if rows is None:
        return None
    return sum(bool(r["stuck"]) and r["outcome"] != "success" for r in rows) / len(rows)


def aggregate(records: list[EvalRecord]) -> list[Row]:
    """Group evaluations by (label, arena); mean and 95 % interval over seeds (Wilson over
    episodes when there is only one)."""
    groups: dict[tuple[str, str], list[EvalRecord]] = {}
    for r in records:
        groups.setdefault((r.label, r.arena), []).append(r)
    rows = []
    for (label, arena), rs in sorted(groups.items()):
        rates = [r.summary["success_rate"] for r in rs]
        episodes = sum(int(r.summary["episodes"]) for r in rs)
        if len(rs) == 1:
            n = int(rs[0].summary["episodes"])
            low, high = wilson_interval(round(rates[0] * n), n)
            success, ci = (rates[0], low, high), "episodes"
        else:  # a proportion: the interval is clipped to [0, 1]
            mean, low, high = mean_ci(rates)
            success, ci = (mean, max(0.0, low), min(1.0, high)), "seeds"
        extra = {}
        for key in ("takeover_rate", "ltp_share", "ltp_human_share", "ltp_presses",
                    "timeout_rate", "times_trapped_per_100_episodes", "spl",
                    "mean_time_to_goal_s"):
            if all(key in r.summary for r in rs):
                extra[key] = statistics.fmean(r.summary[key] for r in rs)
        if all("circling_episodes" in r.summary for r in rs):
            extra["circling_rate"] = statistics.fmean(
                r.summary["circling_episodes"] / r.summary["episodes"] for r in rs)
        trapped = [_trapped_failed(r) for r in rs]
        rows.append(Row(
            label, arena, len(rs), episodes, success, ci,
            statistics.fmean(r.summary["collision_rate"] for r in rs),
            statistics.fmean(r.summary.get("local_optimum_episodes", 0) / r.summary["episodes"]
                             for r in rs),
            None if None in trapped else statistics.fmean(trapped),
            extra))
    return rows


def paper_reference(label: str) -> float | None:
    """The paper's success rate for a label that starts with one of its model names."""
    for name in sorted(PAPER_SUCCESS, key=len, reverse=True):
        if label == name or label.startswith(name + "_"):
            return PAPER_SUCCESS[name]
    return None


def markdown_table(rows: list[Row], arenas: list[str] | None = None) -> str:
    """The comparison table (percentages; 95 % intervals)."""
    lines = ["| model | arena | seeds | episodes | success % [95 % CI] | collisions % | "
             "local-optimum episodes % | trapped and failed % | takeover % | "
             "LTP: human in force % | paper success % |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        if arenas and row.arena not in arenas:
            continue
        mean, low, high = (100 * v for v in row.success)
        paper = paper_reference(row.label)
        take = row.extra.get("takeover_rate")
        human = row.extra.get("ltp_human_share")
        lines.append(
            f"| {row.label} | {row.arena} | {row.seeds} | {row.episodes} | "
            f"{mean:.1f} [{low:.1f}, {high:.1f}] ({row.ci}) | {100 * row.collision:.1f} | "
            f"{100 * row.local_optimum:.1f} | "
            f"{'' if row.trapped_failed is None else f'{100 * row.trapped_failed:.1f}'} | "
            f"{'' if take is None else f'{100 * take:.1f}'} | "
            f"{'' if human is None else f'{100 * human:.1f}'} | "
            f"{'' if paper is None else f'{paper:.2f}'} |")
    return "\n".join(lines) + "\n"


def suite_table(rows: list[Row]) -> str:
    """The benchmark suite's table: one line per (family, system), percentages with 95 %
    intervals (Wilson over episodes for one seed, Student t over seeds otherwise)."""
    lines = ["| family | system | seeds | episodes | success % [95 % CI] | collision % | "
             "timeout % | episodes trapped % | times trapped / 100 ep | circling % | SPL | "
             "time to goal s |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]

    def pct(key):
        v = row.extra.get(key)
        return "" if v is None else f"{100 * v:.1f}"

    def num(key, fmt):
        v = row.extra.get(key)
        return "" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, fmt)

    for row in rows:
        mean, low, high = (100 * v for v in row.success)
        lines.append(
            f"| {row.arena} | {row.label} | {row.seeds} | {row.episodes} | "
            f"{mean:.1f} [{low:.1f}, {high:.1f}] ({row.ci}) | {100 * row.collision:.1f} | "
            f"{pct('timeout_rate')} | {100 * row.local_optimum:.1f} | "
            f"{num('times_trapped_per_100_episodes', '.1f')} | {pct('circling_rate')} | "
            f"{num('spl', '.3f')} | {num('mean_time_to_goal_s', '.1f')} |")
    return "\n".join(lines) + "\n"


def sign_test(wins: int, losses: int) -> float:
    """Exact two-sided sign test: the probability, if both were equally good, of a split of the
    discordant pairs at least this uneven (ties, i.e. concordant pairs, are left out)."""
    if wins < 0 or losses < 0:
        raise ValueError("sign_test needs non-negative counts")
    n, k = wins + losses, min(wins, losses)
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2**n
    return min(1.0, 2 * tail)


@dataclass
class Paired:
    """``a`` vs ``b`` on the same evaluation episodes (scenario and noise), pooled over the
    seeds both have: episodes only ``a`` solved, only ``b`` solved, and per seed the success
    difference a - b."""

    a: str
    b: str
    arena: str
    seeds: list[int]
    episodes: int
    a_only: int
    b_only: int
    differences: list[float]
    #: episodes whose outcome, steps and return are the same in both: with
    #: ``env.noise.stream=episode`` the episodes where the two systems never acted differently
    alike: int = 0

    @property
    def p_value(self) -> float:
        return sign_test(self.a_only, self.b_only)


def _by_episode(record: EvalRecord) -> dict[int, dict]:
    rows = _episodes(record)
    if rows is None:
        raise ValueError(f"{record.path}: no episodes.csv to pair episodes with")
    return {int(r["episode"]): r for r in rows}


def _alike(a: dict, b: dict) -> bool:
    """The same episode in two evaluations ran the same way (outcome, steps, return)."""
    return all(a.get(k) == b.get(k) for k in ("outcome", "steps", "return"))


def paired_comparison(records: list[EvalRecord], a: str, b: str, arena: str) -> Paired:
    """Pair the episodes of labels ``a`` and ``b`` on ``arena`` seed by seed (episode j of both
    is evaluation scenario j under the same env noise when both ran with the same eval seed)."""
    by_seed = {(r.label, r.seed): r for r in records if r.arena == arena}
    seeds = sorted(s for (label, s) in by_seed if label == a and (b, s) in by_seed)
    if not seeds:
        raise ValueError(f"no seed with both {a!r} and {b!r} evaluated on {arena!r}")
    episodes = a_only = b_only = alike = 0
    differences = []
    for seed in seeds:
        ra, rb = _by_episode(by_seed[a, seed]), _by_episode(by_seed[b, seed])
        common = sorted(ra.keys() & rb.keys())
        if not common:
            raise ValueError(f"{a} and {b} (seed {seed}, {arena}) share no episode")
        sa = {j: ra[j]["outcome"] == "success" for j in common}
        sb = {j: rb[j]["outcome"] == "success" for j in common}
        episodes += len(common)
        a_only += sum(sa[j] and not sb[j] for j in common)
        b_only += sum(sb[j] and not sa[j] for j in common)
        alike += sum(_alike(ra[j], rb[j]) for j in common)
        differences.append(sum(sa[j] - sb[j] for j in common) / len(common))
    return Paired(a, b, arena, seeds, episodes, a_only, b_only, differences, alike)


def family_mean(pairs: list[Paired]) -> Paired:
    """One paired comparison of the same ``a`` and ``b`` on several families, averaged: per
    seed the mean over the families of the success difference (each family weighs the same,
    whatever its episode count), with the episode counts and discordant pairs pooled. The
    families must share their seeds (else the mean would mix seeds)."""
    if not pairs:
        raise ValueError("family_mean needs at least one paired comparison")
    a, b, seeds = pairs[0].a, pairs[0].b, pairs[0].seeds
    for p in pairs:
        if (p.a, p.b) != (a, b):
            raise ValueError(f"family_mean: {p.a} vs {p.b} is not {a} vs {b}")
        if p.seeds != seeds:
            raise ValueError(f"family_mean: {a} vs {b} has seeds {p.seeds} on {p.arena} but "
                             f"{seeds} on {pairs[0].arena}")
    differences = [statistics.fmean(p.differences[i] for p in pairs) for i in range(len(seeds))]
    return Paired(a, b, f"mean of {len(pairs)} families", list(seeds),
                  sum(p.episodes for p in pairs), sum(p.a_only for p in pairs),
                  sum(p.b_only for p in pairs), differences, sum(p.alike for p in pairs))


def paired_table(pairs: list[Paired], alike: bool = False) -> str:
    """Markdown table of paired comparisons (success differences in percentage points). The
    interval over seeds is the test of the training recipe (seeds vary); the sign test pools the
    episodes of the given policies and ignores that variation. ``alike``: add the count of
    episodes that ran the same way in both (meaningful with ``env.noise.stream=episode``,
    where the rest are the episodes in which the systems acted differently)."""
    extra = " episodes alike |" if alike else ""
    lines = ["| a vs b | arena | seeds | paired episodes | a - b per seed (points) | "
             "mean a - b [95 % CI over seeds] | only a solved | only b solved | "
             "sign test p (episodes pooled) |" + extra,
             "|---|---|---|---|---|---|---|---|---|" + ("---|" if alike else "")]
    for p in pairs:
        diffs = " / ".join(f"{100 * d:+.1f}" for d in p.differences)
        ci = _fmt_diff([100 * d for d in p.differences])
        lines.append(f"| {p.a} vs {p.b} | {p.arena} | {len(p.seeds)} | {p.episodes} | {diffs} | "
                     f"{ci} | {p.a_only} | {p.b_only} | {p.p_value:.3g} |"
                     + (f" {p.alike} |" if alike else ""))
    return "\n".join(lines) + "\n"


def _mean_of(rows: list[dict], key: str) -> float | None:
    values = [r[key] for r in rows
              if isinstance(r.get(key), (int, float)) and math.isfinite(r[key])]
    return statistics.fmean(values) if values else None


def training_table(results: str | Path, labels: list[str] | None = None) -> str:
    """Markdown table of the training runs under ``results`` (``<label>_seed<k>/`` with
    ``train_summary.json`` or ``summary.json`` from ``hmrl-train``, and ``metrics.csv``):
    frames, updates, episodes, wall time, the training success of the last logged window and
    the mean takeover rate (share of robot-steps with the human fusing in)."""
    lines = ["| run | seed | frames | updates | episodes | wall (min) | training success, "
             "last window | takeover % (mean of windows) |", "|---|---|---|---|---|---|---|---|"]
    runs = []
    for folder in sorted(Path(results).iterdir()):
        summary = next((folder / n for n in ("train_summary.json", "summary.json")
                        if (folder / n).exists() and (folder / "metrics.csv").exists()), None)
        match = _SEED.match(folder.name)
        if summary is None or not match or (labels and match["label"] not in labels):
            continue
        data = json.loads(summary.read_text())
        if "frames" not in data:  # an evaluation summary, not a training one
            continue
        runs.append((labels.index(match["label"]) if labels else 0, match["label"],
                     int(match["seed"]), data, read_csv(folder / "metrics.csv")))
    for _, label, seed, data, rows in sorted(runs, key=lambda r: r[:3]):
        take = _mean_of(rows, "takeover_rate")
        lines.append(f"| {label} | {seed} | {data['frames']:,} | {data['updates']:,} | "
                     f"{data['episodes']:,} | {data['wall_s'] / 60:.1f} | "
                     f"{rows[-1]['success_rate']:.2f} | "
                     f"{'' if take is None or take == 0 else f'{100 * take:.0f}'} |")
    return "\n".join(lines) + "\n"


def _fmt_ci(values: list[float], scale: float = 1.0, digits: int = 0,
            limits: tuple[float, float] = (0.0, math.inf)) -> str:
    """Mean and 95 % t-interval over seeds, the interval clipped to ``limits`` (the
    quantity's possible range, after ``scale``)."""
    if not values:
        return ""
    mean, lo, hi = (scale * v for v in mean_ci(values))
    lo, hi = max(limits[0], lo), min(limits[1], hi)
    if len(values) == 1:
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def _load_curves(results: str | Path, labels: list[str] | None = None
                 ) -> dict[str, dict[int, list[dict]]]:
    """The rows of every ``<label>_seed<k>/evals.csv`` under ``results``: label -> seed -> rows
    (only ``labels`` when given); a ValueError when there is none."""
    curves: dict[str, dict[int, list[dict]]] = {}
    for folder in sorted(Path(results).iterdir()):
        match = _SEED.match(folder.name)
        if not match or not (folder / "evals.csv").exists() or \
                (labels and match["label"] not in labels):
            continue
        rows = read_csv(folder / "evals.csv")
        if rows:
            curves.setdefault(match["label"], {})[int(match["seed"])] = rows
    if not curves:
        raise ValueError(f"no evals.csv under {results}/<label>_seed<k>/"
                         + (f" for {labels}" if labels else ""))
    return curves


def curve_table(results: str | Path, labels: list[str] | None = None,
                threshold: float = 0.8) -> str:
    """Markdown table of the learning curves under ``results`` (``<label>_seed<k>/evals.csv``
    of ``hmrl-train``): per label and evaluation budget (env frames) the success (mean over
    seeds, 95 % t-interval clipped to the possible range), the training collisions and the
    takeover share so far; then the
    env frames and human steps at each seed's first evaluation with success >= ``threshold``
    (mean over the seeds reaching it, and how many did)."""
    curves = {label: list(by_seed.values())
              for label, by_seed in _load_curves(results, labels).items()}
    order = labels or sorted(curves)
    lines = [f"| run | seeds | env frames | success % | training collisions so far | "
             f"takeover % so far | to {100 * threshold:.0f} %: frames | human steps |",
             "|---|---|---|---|---|---|---|---|"]
    for label in (lb for lb in order if lb in curves):
        runs = curves[label]
        budgets = sorted(set.intersection(*({r["frames"] for r in rows} for rows in runs)))
        reached = [next((r for r in rows if r["success_rate"] >= threshold), None)
                   for rows in runs]
        hit = [r for r in reached if r is not None]
        frames_to = (f"{statistics.fmean(r['frames'] for r in hit):,.0f} ({len(hit)} of "
                     f"{len(runs)})" if hit else f"never (0 of {len(runs)})")
        human = [r["human_steps"] for r in hit if isinstance(r.get("human_steps"), int)]
        human_to = f"{statistics.fmean(human):,.0f}" if human and any(human) else ""
        for i, frames in enumerate(budgets):
            at = [next(r for r in rows if r["frames"] == frames) for rows in runs]
            take = [r["takeover_share"] for r in at
                    if isinstance(r.get("takeover_share"), (int, float))]
            collisions = [r["training_collisions"] for r in at
                          if isinstance(r.get("training_collisions"), (int, float))]
            lines.append(
                f"| {label if i == 0 else ''} | {len(runs) if i == 0 else ''} | {frames:,} | "
                f"{_fmt_ci([r['success_rate'] for r in at], 100, limits=(0, 100))} | "
                f"{_fmt_ci(collisions)} | {_fmt_ci(take, 100, limits=(0, 100))} | "
                f"{frames_to if i == 0 else ''} | "
                f"{human_to if i == 0 else ''} |")
    return "\n".join(lines) + "\n"


def curve_pairs_table(results: str | Path, pairs: list[tuple[str, str]]) -> str:
    """Markdown table of paired differences between learning curves: for each ``(A, B)``
    and each evaluation budget (env frames) both logged, the success of A minus B in points
    and the training collisions of A minus B so far, per seed common to both (same seed, same
    evaluation scenarios) and as the mean with its 95 % t-interval over those seeds."""
    curves = _load_curves(results, sorted({label for pair in pairs for label in pair}))
    lines = ["| A - B | seeds | env frames | success, points | per seed | "
             "training collisions so far |", "|---|---|---|---|---|---|"]
    for a, b in pairs:
        for label in (a, b):
            if label not in curves:
                raise ValueError(f"no evals.csv under {results}/{label}_seed<k>/")
        seeds = sorted(set(curves[a]) & set(curves[b]))
        if not seeds:
            raise ValueError(f"{a!r} and {b!r} share no seed")
        # per common seed, the (A, B) rows by evaluation budget
        runs = [tuple({int(r["frames"]): r for r in curves[label][seed]} for label in (a, b))
                for seed in seeds]
        budgets = sorted(set.intersection(*(set(rows) for run in runs for rows in run)))
        if not budgets:
            raise ValueError(f"{a!r} and {b!r} have no evaluation budget in common")
        for i, frames in enumerate(budgets):
            at = [(of_a[frames], of_b[frames]) for of_a, of_b in runs]
            success = [100 * (ra["success_rate"] - rb["success_rate"]) for ra, rb in at]
            collisions = [ra["training_collisions"] - rb["training_collisions"] for ra, rb in at
                          if all(isinstance(r.get("training_collisions"), (int, float))
                                 for r in (ra, rb))]
            per_seed = " / ".join(f"{d:+.0f}" for d in success)
            lines.append(f"| {f'{a} - {b}' if i == 0 else ''} | {len(seeds) if i == 0 else ''} "
                         f"| {frames:,} | {_fmt_diff(success)} | {per_seed} | "
                         f"{_fmt_diff(collisions)} |")
    return "\n".join(lines) + "\n"


def _fmt_diff(values: list[float]) -> str:
    """A signed mean and its 95 % t-interval over seeds (no interval for one seed)."""
    if not values:
        return ""
    mean, lo, hi = mean_ci(values)
    return f"{mean:+.1f}" if len(values) == 1 else f"{mean:+.1f} [{lo:+.1f}, {hi:+.1f}]"


def write_between_markers(path: str | Path, text: str, name: str = "report") -> None:
    """Replace what lies between ``<!-- name:start -->`` and ``<!-- name:end -->`` in a file
    (appending both markers when they are missing)."""
    path = Path(path)
    start, end = f"<!-- {name}:start -->", f"<!-- {name}:end -->"
    old = path.read_text() if path.exists() else ""
    block = f"{start}\n{text.rstrip()}\n{end}"
    if start in old and end in old:
        head, rest = old.split(start, 1)
        _, tail = rest.split(end, 1)
        new = head + block + tail
    else:
        new = old.rstrip() + ("\n\n" if old else "") + block + "\n"
    path.write_text(new)
