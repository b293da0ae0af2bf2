"""The paper's figures from logged runs (matplotlib, headless). Every function writes
``<out>.png`` and ``<out>.svg`` and returns the two paths.

- :func:`training_curves` — Fig. 8: training episode return, max Q and mean Q vs frames;
- :func:`episode_returns` — Figs. 9 and 11: EMA-smoothed evaluation episode returns per model;
- :func:`epoch_metrics` — Figs. 10 and 13: box plot of per-epoch success rates and per-epoch
  successes, collisions and local-optimum counts (EMA-smoothed);
- :func:`trajectory` — Fig. 12: one episode with start, goal, obstacles and the LTPs driven to;
- :func:`seed_success` — success per training seed, mean and 95 % interval, per arena.

A label may map to one folder or to a list of folders (the seeds of one variant): curves are
then the mean over seeds with the min-max band, and box plots pool the seeds' epochs.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

from hmrl.reporting import ema, read_csv  # noqa: E402

__all__ = ["epoch_metrics", "episode_returns", "learning_curves", "seed_success",
           "training_curves", "trajectory",
           "suite_success", "trajectory_grid"]

Folders = str | Path | list[str | Path]
_THOUSANDS = matplotlib.ticker.FuncFormatter(lambda x, _: f"{x / 1000:g}k" if x else "0")


def _save(fig, out: str | Path) -> tuple[Path, Path]:
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    paths = out.with_suffix(".png"), out.with_suffix(".svg")
    for p in paths:
        fig.savefig(p, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return paths


def _finite(xs, ys):
    pairs = [(x, y) for x, y in zip(xs, ys, strict=True)
             if isinstance(y, (int, float)) and math.isfinite(y)]
    return [p[0] for p in pairs], [p[1] for p in pairs]


def _folders(value: Folders) -> list[Path]:
    folders = [Path(v) for v in value] if isinstance(value, list) else [Path(value)]
    if not folders:
        raise ValueError("a label needs at least one folder")
    return folders


def _seed_curves(ax, label: str, curves: list[tuple[list, list]], band: str = "minmax",
                 limits: tuple[float, float] = (-math.inf, math.inf)) -> None:
    """One line per label: the curve itself, or the mean over seeds on the x values all seeds
    share, with the min-max band (``band="t95"``: the 95 % Student-t interval over seeds,
    clipped to ``limits``, the quantity's possible range)."""
    if len(curves) == 1:
        ax.plot(*curves[0], label=label)
        return
    common = sorted(set.intersection(*(set(x) for x, _ in curves)))
    if not common:
        raise ValueError(f"{label}: the seeds share no x value to average on")
    ys = [[dict(zip(x, y, strict=True))[c] for c in common] for x, y in curves]
    columns = list(zip(*ys, strict=True))
    mean = [sum(col) / len(col) for col in columns]
    (line,) = ax.plot(common, mean, marker=".", label=f"{label} ({len(curves)} seeds)")
    if band == "t95":
        from hmrl.reporting import mean_ci

        lows, highs = zip(*((max(limits[0], lo), min(limits[1], hi))
                            for _, lo, hi in (mean_ci(list(c)) for c in columns)), strict=True)
    else:
        lows, highs = [min(c) for c in columns], [max(c) for c in columns]
    ax.fill_between(common, lows, highs, color=line.get_color(), alpha=0.2, linewidth=0)


def training_curves(runs: dict[str, Folders], out: str | Path) -> tuple[Path, Path]:
    """Fig. 8 from ``metrics.csv`` files: ``runs`` maps a label to a run folder or CSV (or a
    list of them, one per seed)."""
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for label, paths in runs.items():
        logs = [read_csv(p / "metrics.csv" if p.is_dir() else p) for p in _folders(paths)]
        for ax, key, title in zip(axes, ("episode_return", "q_max", "q_mean"),
                                  ("training episode return", "max Q", "mean Q"), strict=True):
            _seed_curves(ax, label, [_finite([r["frames"] for r in rows], [r[key] for r in rows])
                                     for rows in logs])
            ax.set_title(title)
            ax.set_xlabel("env frames")
            ax.xaxis.set_major_formatter(_THOUSANDS)
    axes[0].legend()
    return _save(fig, out)


def learning_curves(runs: dict[str, Folders], out: str | Path, x: str = "frames",
                    target: float | None = None) -> tuple[Path, Path]:
    """Success of the periodic evaluations (``evals.csv``) against env frames (the mean over
    seeds on the frames they share, with the 95 % t-interval over seeds; beside it, when the
    logs have them, the training collisions so far) or against minutes of training time
    (``x="minutes"``: one line per seed, their evaluation times differ); ``target`` draws a
    horizontal line (e.g. 0.9)."""
    if x not in ("frames", "minutes"):
        raise ValueError(f"learning_curves: x must be 'frames' or 'minutes', got {x!r}")
    logs_of = {label: [read_csv(p / "evals.csv" if p.is_dir() else p) for p in _folders(paths)]
               for label, paths in runs.items()}
    costs = x == "frames" and all(isinstance(r.get("training_collisions"), int)
                                  for logs in logs_of.values() for rows in logs for r in rows)
    fig, axes = plt.subplots(1, 2 if costs else 1, figsize=(12 if costs else 7, 4))
    ax = axes[0] if costs else axes
    for label, logs in logs_of.items():
        if x == "frames":
            _seed_curves(ax, label, [([r["frames"] for r in rows],
                                      [r["success_rate"] for r in rows]) for rows in logs],
                         band="t95", limits=(0.0, 1.0))
            if costs:
                _seed_curves(axes[1], label, [([r["frames"] for r in rows],
                                               [r["training_collisions"] for r in rows])
                                              for rows in logs], band="t95", limits=(0, math.inf))
            continue
        color = None
        for k, rows in enumerate(logs):
            (line,) = ax.plot([r["train_s"] / 60 for r in rows], [r["success_rate"] for r in rows],
                              marker=".", color=color,
                              label=f"{label} ({len(logs)} seeds)" if k == 0 else None)
            color = line.get_color()
    if target is not None:
        ax.axhline(target, color="grey", linestyle="--", linewidth=1)
    ax.set_xlabel("env frames" if x == "frames" else "training time (min, evaluations excluded)")
    if x == "frames":
        ax.xaxis.set_major_formatter(_THOUSANDS)
    ax.set_ylabel("evaluation success rate")
    ax.set_ylim(0, 1.02)
    ax.set_title("success of the periodic evaluations" +
                 (" (mean, 95 % t-interval over seeds)" if x == "frames"
                  else " (one line per seed)"))
    ax.legend()
    if costs:
        axes[1].set_xlabel("env frames")
        axes[1].xaxis.set_major_formatter(_THOUSANDS)
        axes[1].set_ylabel("training episodes ended in a collision")
        axes[1].set_title("training collisions so far")
    return _save(fig, out)


def episode_returns(evals: dict[str, Folders], out: str | Path, alpha: float = 0.05
                    ) -> tuple[Path, Path]:
    """Figs. 9/11 from ``episodes.csv`` of ``hmrl-eval`` folders (label -> folder(s))."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for label, folders in evals.items():
        curves = []
        for folder in _folders(folders):
            rows = read_csv(folder / "episodes.csv")
            curves.append(([r["episode"] for r in rows], ema([r["return"] for r in rows], alpha)))
        _seed_curves(ax, label, curves)
    ax.set_xlabel("evaluation episode")
    ax.set_ylabel(f"return (EMA, alpha {alpha})")
    ax.legend()
    return _save(fig, out)


def epoch_metrics(evals: dict[str, Folders], out: str | Path, alpha: float = 0.3,
                  title: str | None = None, min_epochs_to_smooth: int = 10
                  ) -> tuple[Path, Path]:
    """Figs. 10/13 from ``epochs.csv``: (a) box plot of per-epoch success rate (the epochs of
    all seeds of a label pooled), (b-d) per-epoch successes, collisions and local-optimum
    episodes (mean over seeds; EMA with ``alpha`` only from ``min_epochs_to_smooth`` epochs
    on, raw below). ``title`` (e.g. the arena) heads the figure with the protocol."""
    data = {label: [read_csv(f / "epochs.csv") for f in _folders(folders)]
            for label, folders in evals.items()}
    first = next(rows for runs in data.values() for rows in runs)
    epochs, per_epoch = len(first), int(first[0]["episodes"])
    smooth = epochs >= min_epochs_to_smooth
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.2))
    axes[0].boxplot([[r["success_rate"] for rows in runs for r in rows]
                     for runs in data.values()])
    axes[0].set_xticks(range(1, len(data) + 1), list(data), rotation=30, ha="right")
    axes[0].set_title("(a) success rate per epoch")
    axes[0].set_ylabel("success rate (fraction of an epoch)")
    for ax, key, name in zip(axes[1:], ("successes", "collisions", "local_optima"),
                             ("(b) successes", "(c) collisions", "(d) local optima"),
                             strict=True):
        for label, runs in data.items():
            _seed_curves(ax, label, [([r["epoch"] for r in rows],
                                      ema([r[key] for r in rows], alpha) if smooth
                                      else [r[key] for r in rows]) for rows in runs])
        ax.set_title(f"{name} per epoch" + (f" (EMA {alpha})" if smooth else ""))
        ax.set_xlabel("epoch")
        ax.set_ylabel(f"episodes (of {per_epoch})")
    fig.suptitle(f"{title + ': ' if title else ''}{epochs} epochs x {per_epoch} episodes, "
                 "mean over seeds")
    fig.tight_layout()
    axes[1].legend()
    return _save(fig, out)


def seed_success(results: str | Path, labels: list[str], out: str | Path,
                 arenas: list[str] | None = None) -> tuple[Path, Path]:
    """Success rate of every training seed (dots) with the mean and its 95 % interval (bar),
    one panel per arena, from the ``<label>_seed<k>/eval_<arena>/`` folders of ``results``."""
    from hmrl.reporting import aggregate, load_evaluations, resolve_labels

    records = load_evaluations(results)
    # labels, or experiment names (config.json) standing for their runs' labels
    labels = [label for name in labels for label in resolve_labels(records, name)] or labels
    records = [r for r in records if r.label in labels]
    arenas = arenas or sorted({r.arena for r in records})
    if not records:
        raise ValueError(f"no evaluations of {labels} under {results}")
    fig, axes = plt.subplots(1, len(arenas), figsize=(5 * len(arenas), 3.8), squeeze=False)
    rows = {(row.label, row.arena): row for row in aggregate(records)}
    for ax, arena in zip(axes[0], arenas, strict=True):
        for i, label in enumerate(labels):
            rates = [100 * r.summary["success_rate"] for r in records
                     if r.label == label and r.arena == arena]
            if not rates:
                continue
            mean, low, high = (100 * v for v in rows[label, arena].success)
            ax.errorbar(i, mean, yerr=[[mean - low], [high - mean]], fmt="_", markersize=18,
                        capsize=6, color="black")
            ax.scatter([i] * len(rates), rates, zorder=3)
        ax.set_xticks(range(len(labels)), labels, rotation=30, ha="right")
        ax.set_title(arena)
        ax.set_ylabel("success % (dots: seeds; bar: mean, 95 % CI)")
    return _save(fig, out)


def trajectory(arena, poses, goal, out: str | Path, ltps=None, candidates=None,
               robot_radius: float = 0.2, title: str | None = None) -> tuple[Path, Path]:
    """Fig. 12: obstacles, the path (``poses`` [T, 3] world frame), start, goal, the LTPs
    driven to (``ltps`` [K, 2]) and optionally all candidates ever stored ([M, 2])."""
    import numpy as np
    from matplotlib.patches import Circle, Polygon

    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    for cx, cy, hx, hy, yaw in arena.boxes:
        c, s = math.cos(yaw), math.sin(yaw)
        corners = [(cx + c * dx - s * dy, cy + s * dx + c * dy)
                   for dx, dy in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))]
        ax.add_patch(Polygon(corners, color="0.25"))
    for cx, cy, r in arena.cylinders:
        ax.add_patch(Circle((cx, cy), r, color="0.25"))
    poses = np.asarray(poses)
    if candidates is not None and len(candidates):
        cand = np.asarray(candidates)
        ax.scatter(cand[:, 0], cand[:, 1], s=8, color="0.7", label="SLTP candidates")
    ax.plot(poses[:, 0], poses[:, 1], color="tab:blue", label="path")
    if ltps is not None and len(ltps):
        pts = np.asarray(ltps)
        ax.scatter(pts[:, 0], pts[:, 1], marker="D", s=28, color="tab:purple",
                   label="LTPs driven to")
    ax.scatter(*poses[0, :2], s=60, color="tab:green", label="start", zorder=3)
    ax.scatter(*goal, marker="*", s=200, color="tab:red", label="goal", zorder=3)
    ax.add_patch(Circle(tuple(poses[-1, :2]), robot_radius, fill=False, color="tab:blue"))
    xmin, ymin, xmax, ymax = arena.bounds
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if title:
        ax.set_title(title)
    ax.legend(loc="upper right", fontsize=7)
    return _save(fig, out)


def trajectory_grid(cells: dict[tuple[str, str], list[dict]], out: str | Path,
                    robot_radius: float = 0.2) -> tuple[Path, Path]:
    """A grid of panels, rows x columns by the keys' two labels (e.g. family x system), each
    panel one arena with the episodes drawn on it: ``{"arena", "goal", "poses" [T, 3] or None,
    "outcome"}`` (None poses: the scenario alone, start pose in ``"start"``). The first
    episode's arena is drawn; paths are coloured by outcome."""
    import numpy as np
    from matplotlib.patches import Circle

    from hmrl.render import draw_arena

    rows = list(dict.fromkeys(r for r, _ in cells))
    cols = list(dict.fromkeys(c for _, c in cells))
    fig, axes = plt.subplots(len(rows), len(cols), figsize=(2.6 * len(cols), 2.6 * len(rows)),
                             squeeze=False)
    colour = {"success": "tab:blue", "collision": "tab:red", "timeout": "tab:orange"}
    for i, r in enumerate(rows):
        for j, c in enumerate(cols):
            ax = axes[i][j]
            ax.set_xticks([])
            ax.set_yticks([])
            episodes = cells.get((r, c), [])
            if not episodes:
                ax.axis("off")
                continue
            first = episodes[0]
            draw_arena(ax, first["arena"])
            for ep in episodes:
                if ep.get("poses") is not None:
                    poses = np.asarray(ep["poses"])
                    ax.plot(poses[:, 0], poses[:, 1], lw=1.0,
                            color=colour.get(ep.get("outcome"), "tab:gray"))
                    ax.add_patch(Circle(tuple(poses[-1, :2]), robot_radius, fill=False,
                                        color=colour.get(ep.get("outcome"), "tab:gray")))
                    start = poses[0, :2]
                else:
                    start = ep["start"][:2]
                ax.scatter(*start, s=18, color="tab:green", zorder=3)
                ax.scatter(*ep["goal"], marker="*", s=70, color="tab:red", zorder=3)
            xmin, ymin, xmax, ymax = first["arena"].bounds
            pad = 0.3
            ax.set_xlim(xmin - pad, xmax + pad)
            ax.set_ylim(ymin - pad, ymax + pad)
            ax.set_aspect("equal")
            if i == 0:
                ax.set_title(c, fontsize=9)
            if j == 0:
                ax.set_ylabel(r, fontsize=9)
    fig.suptitle("start (green), goal (red star); paths: success blue, collision red, "
                 "timeout orange", fontsize=8, y=1.0)
    fig.tight_layout()
    return _save(fig, out)


def suite_success(rows, out: str | Path) -> tuple[Path, Path]:
    """Grouped bars: success per family (x) and system (bars), with the rows' 95 % intervals
    (:class:`~hmrl.reporting.Row`: Wilson over episodes, or Student t over seeds)."""
    import numpy as np

    families = list(dict.fromkeys(r.arena for r in rows))
    systems = list(dict.fromkeys(r.label for r in rows))
    width = 0.8 / max(1, len(systems))
    fig, ax = plt.subplots(figsize=(max(5.0, 0.35 * len(families) * len(systems) + 1.5), 3.6))
    for k, system in enumerate(systems):
        xs, means, errs = [], [], [[], []]
        for i, family in enumerate(families):
            row = next((r for r in rows if r.arena == family and r.label == system), None)
            if row is None:
                continue
            mean, low, high = (100 * v for v in row.success)
            xs.append(i + (k - (len(systems) - 1) / 2) * width)
            means.append(mean)
            # a Wilson bound at 0 or 100 % can round past the mean: bars take no negative error
            errs[0].append(max(0.0, mean - low))
            errs[1].append(max(0.0, high - mean))
        ax.bar(xs, means, width, yerr=np.array(errs), capsize=2, label=system)
    ax.set_xticks(range(len(families)))
    ax.set_xticklabels(families, rotation=20)
    ax.set_ylabel("success % (95 % CI)")
    ax.set_ylim(0, 105)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7, ncol=min(3, len(systems)), loc="upper center",
              bbox_to_anchor=(0.5, -0.22), frameon=False)
    return _save(fig, out)


def ltp_episodes(panels: list[dict], out: str | Path, columns: int = 4,
                 robot_radius: float = 0.2) -> tuple[Path, Path]:
    """LTP episodes over time, one panel each: ``{"arena", "goal", "trace"`` (the LTP run's
    :data:`~hmrl.evaluation.TRACE_KEYS` arrays), ``"title"``, optionally ``"plain"`` (the plain
    policy's poses [T, 3] on the same scenario)}``. The path is purple where an LTP drove and
    blue where the goal did; every target in force is a diamond, joined by a thin line to
    where the robot was when it took over; the last pose is a circle."""
    import numpy as np
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    from hmrl.render import draw_arena

    rows = max(1, math.ceil(len(panels) / columns))
    cols = min(columns, max(1, len(panels)))
    fig, axes = plt.subplots(rows, cols, figsize=(3.0 * cols, 3.0 * rows), squeeze=False)
    for k, ax in enumerate(axes.flat):
        ax.set_xticks([])
        ax.set_yticks([])
        if k >= len(panels):
            ax.axis("off")
            continue
        panel = panels[k]
        draw_arena(ax, panel["arena"])
        if panel.get("plain") is not None:
            plain = np.asarray(panel["plain"])
            ax.plot(plain[:, 0], plain[:, 1], lw=0.8, ls="--", color="0.55")
        trace = panel["trace"]
        pose, target = np.asarray(trace["pose"]), np.asarray(trace["target"])
        engaged = np.asarray(trace["engaged"], bool)
        for t in range(1, len(pose)):
            ax.plot(pose[t - 1:t + 1, 0], pose[t - 1:t + 1, 1], lw=1.2,
                    color="tab:purple" if engaged[t] else "tab:blue")
        switches = [0, *np.flatnonzero(np.linalg.norm(np.diff(target, axis=0), axis=-1)
                                       > 1e-3) + 1]
        for t in switches:
            if engaged[t]:
                ax.plot([pose[t, 0], target[t, 0]], [pose[t, 1], target[t, 1]], lw=0.4,
                        color="tab:purple", alpha=0.5)
                ax.scatter(*target[t], marker="D", s=12, color="tab:purple", zorder=3)
        ax.add_patch(Circle(tuple(pose[-1, :2]), robot_radius, fill=False, color="tab:red"))
        ax.scatter(*pose[0, :2], s=18, color="tab:green", zorder=4)
        ax.scatter(*panel["goal"], marker="*", s=70, color="tab:red", zorder=4)
        xmin, ymin, xmax, ymax = panel["arena"].bounds
        ax.set_xlim(xmin - 0.3, xmax + 0.3)
        ax.set_ylim(ymin - 0.3, ymax + 0.3)
        ax.set_aspect("equal")
        ax.set_title(panel.get("title", ""), fontsize=7)
    handles = [Line2D([], [], color="tab:blue", label="goal drives"),
               Line2D([], [], color="tab:purple", label="LTP drives"),
               Line2D([], [], color="tab:purple", marker="D", ls="", label="LTP in force"),
               Line2D([], [], color="0.55", ls="--", label="plain policy, same scenario")]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    return _save(fig, out)
