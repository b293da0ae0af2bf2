"""Aggregate every evaluation under a results folder into the comparison table.

Reads ``<results>/<label>_seed<k>/eval_<arena>/summary.json`` (written by ``hmrl-eval``),
groups by label and arena, and prints a markdown table: mean success over seeds with a 95 %
Student-t interval (a 95 % Wilson interval over episodes when a label has one seed),
collisions, local-optimum episodes, takeover rate, the LTP human share and the paper's figure.
With ``--write`` the table replaces the block between ``<!-- report:start -->`` and
``<!-- report:end -->`` in that file (``--block NAME`` for ``<!-- NAME:start -->``).
``--paired A:B ...`` adds, per arena, a paired comparison of labels A and B on the same
evaluation episodes (pooled over their common seeds, exact sign test); ``--family-mean``
adds each comparison's mean over the arenas (per seed, then the interval over seeds).
``--training`` prints the training runs' table instead (frames, updates, episodes, wall
time, takeover);
``--curves`` the learning curves' table (``evals.csv`` of the training runs: success,
training collisions and takeover at each evaluation budget, frames and human steps to 80 %;
with ``--paired A:B`` also A minus B per common seed at each budget, with the t-interval);
``--suite`` the benchmark suite's columns (docs/benchmark.md).

Run: ``python scripts/report.py [--results docs/results] [--arena standard trap_field]
[--write docs/results.md]``.
"""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    from hmrl.reporting import (
        aggregate,
        curve_pairs_table,
        curve_table,
        family_mean,
        load_evaluations,
        markdown_table,
        pair_labels,
        paired_comparison,
        paired_table,
        resolve_labels,
        suite_table,
        training_table,
        write_between_markers,
    )

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", default="docs/results")
    parser.add_argument("--arena", nargs="*", default=None, help="only these arenas")
    parser.add_argument("--label", nargs="*", default=None, help="only these labels (order kept)")
    parser.add_argument("--seed", type=int, nargs="*", default=None,
                        help="only runs with these seeds (runs without a seed are kept)")
    parser.add_argument("--paired", nargs="*", default=[], metavar="A:B",
                        help="paired comparisons of two labels on the same episodes")
    parser.add_argument("--family-mean", action="store_true",
                        help="after each --paired comparison on several arenas, its mean "
                             "over them (per seed; interval over seeds)")
    parser.add_argument("--paired-only", action="store_true",
                        help="print only the --paired table")
    parser.add_argument("--alike", action="store_true",
                        help="with --paired: a column counting the episodes that ran the same "
                             "way in both (outcome, steps, return; env.noise.stream=episode)")
    parser.add_argument("--write", default=None, help="markdown file to update")
    parser.add_argument("--block", default="report",
                        help="marker name: <!-- BLOCK:start --> ... <!-- BLOCK:end -->")
    parser.add_argument("--suite", action="store_true",
                        help="the benchmark suite's table (times trapped, circling, SPL, ...)")
    parser.add_argument("--training", action="store_true",
                        help="the table of training runs (metrics.csv, summary) instead")
    parser.add_argument("--curves", action="store_true",
                        help="the learning curves of the training runs (evals.csv)")
    args = parser.parse_args(argv)
    if args.curves:
        try:
            table = curve_table(args.results, args.label)
            if args.paired:  # per-seed differences of the curves, A - B
                pairs = [_pair(parser, spec) for spec in args.paired]
                table += "\n" + curve_pairs_table(args.results, pairs)
        except ValueError as err:
            print(f"report: {err}", file=sys.stderr)
            return 1
        print(table)
        if args.write:
            write_between_markers(args.write, table, args.block)
        return 0
    if args.training:
        table = training_table(args.results, args.label)
        print(table)
        if args.write:
            write_between_markers(args.write, table, args.block)
        return 0
    records = load_evaluations(args.results)
    if not records:
        print(f"report: no evaluations under {args.results}", file=sys.stderr)
        return 1
    if args.seed is not None:
        records = [r for r in records if r.seed is None or r.seed in args.seed]
    rows = aggregate(records)
    if args.label:  # labels, or experiment names (config.json) standing for their runs
        wanted = [label for name in args.label for label in resolve_labels(records, name)]
        order = {label: i for i, label in enumerate(wanted)}
        rows = sorted((r for r in rows if r.label in order),
                      key=lambda r: (r.arena, order[r.label]))
    if args.suite:
        rows = [r for r in rows if not args.arena or r.arena in args.arena]
        if args.arena:  # families in the order asked
            rows.sort(key=lambda r: args.arena.index(r.arena))
        table = suite_table(rows)
    else:
        table = markdown_table(rows, args.arena)
    pairs = []
    for spec in args.paired:
        a, b = _pair(parser, spec)
        try:
            for la, lb in pair_labels(records, a, b):
                # without --arena: every arena where both labels have a common seed
                of_b = {(r.seed, r.arena) for r in records if r.label == lb}
                arenas = args.arena or sorted(
                    {r.arena for r in records if r.label == la and (r.seed, r.arena) in of_b})
                if not arenas:
                    raise ValueError(f"no arena where both {la!r} and {lb!r} share a seed")
                per_arena = [paired_comparison(records, la, lb, arena) for arena in arenas]
                pairs += per_arena
                if args.family_mean and len(per_arena) > 1:
                    pairs.append(family_mean(per_arena))
        except ValueError as err:
            print(f"report: --paired {spec}: {err}", file=sys.stderr)
            return 1
    if pairs:
        paired = paired_table(pairs, alike=args.alike)
        table = paired if args.paired_only else table + "\n" + paired
    print(table)
    if args.write:
        write_between_markers(args.write, table, args.block)
    return 0


def _pair(parser: argparse.ArgumentParser, spec: str) -> tuple[str, str]:
    a, sep, b = spec.partition(":")
    if not (sep and a and b):
        parser.error(f"--paired wants LABEL_A:LABEL_B, got {spec!r}")
    return a, b


if __name__ == "__main__":
    sys.exit(main())
