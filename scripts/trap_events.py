"""What the robot does when it gets trapped: each local-optimum event, by kind, per family.

Reads ``hmrl-bench`` output folders evaluated with ``eval.trace=true`` and, for every family
and system, counts the times trapped (runs of the local-optimum flag: >= 50 steps with
< 0.2 m displacement) and what the robot did in the 50 steps before each
(:func:`hmrl.ltp.diagnosis.trap_events`): ``frozen`` (stayed put, heading within 1 rad),
``turning`` (stayed put, turned more), ``back_and_forth`` (left and came back); how many of
them had an LTP driving for at least half the window; the median |bearing| of the target
in force; and how many the robot escaped (it got 1 m away from where it was flagged within
the next 50 steps, 5 s: a slow turn-round, not a robot held in a local optimum). Prints a
markdown table (``--write FILE --block NAME`` puts it between ``<!-- NAME:start -->`` and
``<!-- NAME:end -->``).

``--collisions`` prints another table instead: per family and system, the episodes that
ended in a collision and how many of them ended turning in place
(:func:`hmrl.ltp.diagnosis.ends_turning_in_place`: < 0.1 m moved, > 0.3 rad turned over the
last 5 steps).

``--engagement`` prints another table instead: per family and system, the episodes in
which an LTP drove, how many of them it first did before the robot had got 0.3 m from its
start (:func:`hmrl.ltp.diagnosis.first_engagement`: taking over during the turn-round at
the start), and the median step of the first engagement; folders evaluated without traces
give only the first of these (from ``episodes.csv``) and leave the others blank.

``--anatomy`` prints another table instead: per family and system, the times trapped, the
median (and upper quartile) of each event's excursion (the farthest the robot got from where
the 50-step window began, m), the median share of the window it moved less than 0.01 m a
step (standing or turning in place), the share in which the robot turned round (its
heading swept more than 2.5 rad over the window and the 50 steps after) and the share it
escaped: a turn-round in a dead end has an excursion near 0.2 m, a mostly still window, a
reversal and an escape.

``--figure OUT`` (with the trap tables) also draws, for every family and system, the
episodes of the first ``--examples`` events (default 2), each up to 30 steps after it was
flagged, on the true arena (:func:`hmrl.plots.ltp_episodes`; the evaluation's scenarios are
regenerated from its ``eval_config.json``).

Run: ``python scripts/trap_events.py LABEL=DIR[,DIR...] [LABEL=DIR ...]
[--families cul_de_sac rooms ...] [--collisions | --engagement | --anatomy]
[--figure docs/figures/trap_events] [--examples 2] [--write docs/ltp.md --block trap_events]``
(several folders per label: one per training seed, pooled).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np


def _events(family: str, folders: list[Path]) -> tuple[list[dict], int]:
    """Every trap event of one family's traced episodes over ``folders``, and the episodes."""
    from hmrl.evaluation import read_traces
    from hmrl.ltp.diagnosis import trap_events

    events, episodes = [], 0
    for folder in folders:
        path = folder / f"eval_{family}" / "traces.npz"
        if not path.exists():
            raise SystemExit(f"error: {path} missing: evaluate with eval.trace=true")
        for trace in read_traces(path):
            events += trap_events(trace)
            episodes += 1
    return events, episodes


def _panels(label: str, family: str, folders: list[Path], examples: int,
            after: int = 30) -> list[dict]:
    """Figure panels of the first ``examples`` trap events of one family and system: each
    event's episode up to ``after`` steps past the step it was flagged."""
    from hmrl.evaluation import evaluated_scenarios, read_traces
    from hmrl.ltp.diagnosis import trap_events

    panels = []
    for folder in folders:
        eval_dir = folder / f"eval_{family}"
        traces = read_traces(eval_dir / "traces.npz")
        scenarios = None
        for j, trace in enumerate(traces):
            events = trap_events(trace)
            if not events:
                continue
            if scenarios is None:
                scenarios = evaluated_scenarios(eval_dir, len(traces))
            event = events[0]
            cut = {k: v[:event["step"] + after + 1] for k, v in trace.items()}
            panels.append({"arena": scenarios[j].arena, "goal": scenarios[j].goal,
                           "trace": cut, "title": f"{family}, {label} ({folder.name}),\n"
                           f"ep {j}: {event['kind'].replace('_', ' ')} at step {event['step']}"})
            if len(panels) >= examples:
                return panels
    return panels


def _row(label: str, family: str, folders: list[Path]) -> str | None:
    from hmrl.ltp.diagnosis import TRAP_KINDS

    events, episodes = _events(family, folders)
    if not episodes:
        return None
    n = len(events)

    def share(test) -> str:
        return f"{100 * sum(map(test, events)) / n:.0f}" if n else ""

    kinds = " | ".join(share(lambda e, k=k: e["kind"] == k) for k in TRAP_KINDS)
    ltp = share(lambda e: e["ltp_share"] >= 0.5)
    bearing = f"{np.median([e['bearing'] for e in events]):.2f}" if n else ""
    escaped = share(lambda e: e["escaped"])
    return (f"| {family} | {label} | {episodes} | {100 * n / episodes:.1f} | {kinds} | {ltp} | "
            f"{bearing} | {escaped} |")


def _anatomy_row(label: str, family: str, folders: list[Path]) -> str | None:
    events, episodes = _events(family, folders)
    if not episodes:
        return None
    n = len(events)
    if not n:
        return f"| {family} | {label} | {episodes} | 0.0 |  |  |  |  |  |"
    excursion = [e["excursion"] for e in events]
    still = np.median([e["still"] for e in events])
    turned = 100 * sum(e["turned_round"] for e in events) / n
    escaped = 100 * sum(e["escaped"] for e in events) / n
    return (f"| {family} | {label} | {episodes} | {100 * n / episodes:.1f} | "
            f"{np.median(excursion):.2f} | {np.percentile(excursion, 75):.2f} | "
            f"{100 * still:.0f} | {turned:.0f} | {escaped:.0f} |")


def _collision_row(label: str, family: str, folders: list[Path]) -> str | None:
    from hmrl.evaluation import read_traces
    from hmrl.ltp.diagnosis import ends_turning_in_place
    from hmrl.reporting import read_csv

    episodes = collisions = turning = 0
    for folder in folders:
        path = folder / f"eval_{family}" / "traces.npz"
        if not path.exists():
            raise SystemExit(f"error: {path} missing: evaluate with eval.trace=true")
        rows = read_csv(folder / f"eval_{family}" / "episodes.csv")
        for row, trace in zip(rows, read_traces(path), strict=True):
            episodes += 1
            if row["outcome"] == "collision":
                collisions += 1
                turning += ends_turning_in_place(trace)
    if not episodes:
        return None
    return f"| {family} | {label} | {episodes} | {collisions} | {turning} |"


def _engagement_row(label: str, family: str, folders: list[Path]) -> str | None:
    from hmrl.evaluation import read_traces
    from hmrl.ltp.diagnosis import first_engagement
    from hmrl.reporting import read_csv

    firsts, at_start, episodes, drove, traced = [], 0, 0, 0, True
    for folder in folders:
        path = folder / f"eval_{family}" / "traces.npz"
        if not path.exists():  # without traces: only the share of episodes an LTP drove in
            rows = read_csv(folder / f"eval_{family}" / "episodes.csv")
            if rows and "ltp_share" not in rows[0]:
                raise SystemExit(f"error: {folder / f'eval_{family}'} is no LTP evaluation")
            episodes += len(rows)
            drove += sum(float(r["ltp_share"]) > 0 for r in rows)
            traced = False
            continue
        for trace in read_traces(path):
            episodes += 1
            step, start = first_engagement(trace)
            if step is not None:
                drove += 1
                firsts.append(step)
                at_start += start
    if not episodes:
        return None
    median = f"{np.median(firsts):.0f}" if traced and firsts else ""
    start = f"{100 * at_start / episodes:.1f}" if traced else ""
    return (f"| {family} | {label} | {episodes} | {100 * drove / episodes:.1f} | {start} | "
            f"{median} |")


def main(argv: list[str] | None = None) -> None:
    from hmrl.reporting import write_between_markers

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="LABEL=DIR[,DIR...]")
    parser.add_argument("--families", nargs="+",
                        default=["cul_de_sac", "rooms", "office", "clutter", "maze"])
    table_kind = parser.add_mutually_exclusive_group()
    table_kind.add_argument("--collisions", action="store_true",
                            help="count the collisions that ended turning in place instead")
    table_kind.add_argument("--engagement", action="store_true",
                            help="when LTPs first drove (at the start or later) instead")
    table_kind.add_argument("--anatomy", action="store_true",
                            help="how far the robot went and how long it stood in each event")
    parser.add_argument("--figure", default=None,
                        help="also draw the first trap events (path without extension)")
    parser.add_argument("--examples", type=int, default=2,
                        help="events drawn per family and system")
    parser.add_argument("--write", type=Path)
    parser.add_argument("--block", default="trap_events")
    args = parser.parse_args(argv)
    if args.figure and (args.collisions or args.engagement):
        parser.error("--figure draws trap events: use it with the trap tables")
    runs = []
    for item in args.runs:
        label, sep, dirs = item.partition("=")
        if not sep or not dirs:
            raise SystemExit(f"error: {item!r} is not LABEL=DIR[,DIR...]")
        runs.append((label, [Path(d) for d in dirs.split(",")]))
    if args.collisions:
        lines = ["| family | system | episodes | collisions | of them turning in place |",
                 "|---|---|---|---|---|"]
        make_row = _collision_row
    elif args.anatomy:
        lines = ["| family | system | episodes | times trapped / 100 ep | median excursion m | "
                 "upper quartile m | median still share of the window % | turned round % | "
                 "escaped within 5 s % |", "|---|---|---|---|---|---|---|---|---|"]
        make_row = _anatomy_row
    elif args.engagement:
        lines = ["| family | system | episodes | an LTP drove % | first at the start % | "
                 "median first step |", "|---|---|---|---|---|---|"]
        make_row = _engagement_row
    else:
        lines = ["| family | system | episodes | times trapped / 100 ep | frozen % | "
                 "turning % | back and forth % | LTP drove >= half the window % | "
                 "median target bearing rad | escaped within 5 s % |",
                 "|---|---|---|---|---|---|---|---|---|---|"]
        make_row = _row
    for family in args.families:
        for label, folders in runs:
            row = make_row(label, family, folders)
            if row:
                lines.append(row)
    table = "\n".join(lines)
    print(table)
    if args.write:
        write_between_markers(args.write, table, args.block)
    if args.figure:
        from hmrl.plots import ltp_episodes

        panels = [p for family in args.families for label, folders in runs
                  for p in _panels(label, family, folders, args.examples)]
        if panels:
            for path in ltp_episodes(panels, args.figure):
                print(f"wrote {path}")


if __name__ == "__main__":
    sys.exit(main())
