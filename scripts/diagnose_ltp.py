"""Why LTP-DRL fails where the plain policy does not: failure mechanisms per family.

Reads two ``hmrl-bench`` output folders per training seed, evaluated on the same scenarios
with ``eval.trace=true``: the LTP system (``--ltp``) and the plain policy (``--plain``), in
the same seed order. For every family it classifies each failed LTP episode
(:func:`hmrl.ltp.diagnosis.classify_failure`, on the true arena of that scenario) and counts
the mechanisms twice: over the LTP-only failures (episodes the plain policy solved) and over
all LTP failures. Prints a markdown table (``--write FILE --block NAME`` puts it between
``<!-- NAME:start -->`` and ``<!-- NAME:end -->``) and, with ``--figure OUT``, draws up to
``--examples`` LTP-only failures per family (:func:`hmrl.plots.ltp_episodes`).

Run: ``python scripts/diagnose_ltp.py --ltp DIR [DIR ...] --plain DIR [DIR ...]
[--families cul_de_sac rooms ...] [--figure docs/figures/ltp_failures] [--examples 2]``.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path


def _family(ltp_dir: Path, plain_dir: Path, family: str):
    from hmrl.evaluation import read_traced_pair
    from hmrl.ltp.diagnosis import classify_failure

    try:
        pair = read_traced_pair(ltp_dir / f"eval_{family}", plain_dir / f"eval_{family}")
    except (FileNotFoundError, ValueError) as error:
        raise SystemExit(f"error: {error}") from None
    failures = []  # (episode, outcome, mechanism, plain solved it)
    for j, (row, plain) in enumerate(zip(pair.rows, pair.other_rows, strict=True)):
        if row["outcome"] == "success":
            continue
        mechanism = classify_failure(pair.scenarios[j].arena, pair.traces[j], row["outcome"],
                                     collision_distance=pair.collision_distance)
        failures.append((j, row["outcome"], mechanism, plain["outcome"] == "success"))
    return failures, pair.traces, pair.other_traces, pair.scenarios, len(pair.rows)


def main(argv: list[str] | None = None) -> int:
    from hmrl.ltp.diagnosis import MECHANISMS
    from hmrl.reporting import write_between_markers

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ltp", nargs="+", required=True, type=Path)
    parser.add_argument("--plain", nargs="+", required=True, type=Path)
    parser.add_argument("--families", nargs="+",
                        default=["cul_de_sac", "rooms", "office", "clutter", "maze"])
    parser.add_argument("--figure", default=None, help="figure path (without extension)")
    parser.add_argument("--examples", type=int, default=2, help="LTP-only failures drawn "
                        "per family")
    parser.add_argument("--write", default=None)
    parser.add_argument("--block", default="ltp_diagnosis")
    args = parser.parse_args(argv)
    if len(args.ltp) != len(args.plain):
        parser.error("--ltp and --plain need one folder each per seed, in the same order")
    header = ("| family | episodes | LTP failures | LTP-only failures | "
              + " | ".join(m.replace("_", " ") for m in MECHANISMS) + " |")
    lines = [header, "|" + "---|" * (4 + len(MECHANISMS))]
    panels = []
    for family in args.families:
        only, every, total = Counter(), Counter(), 0
        candidates: dict[str, list[dict]] = {}  # LTP-only failures by mechanism
        for ltp_dir, plain_dir in zip(args.ltp, args.plain, strict=True):
            failures, traces, plain_traces, scenarios, n = _family(ltp_dir, plain_dir, family)
            total += n
            for j, outcome, mechanism, plain_solved in failures:
                every[mechanism] += 1
                if plain_solved:
                    only[mechanism] += 1
                    candidates.setdefault(mechanism, []).append({
                        "arena": scenarios[j].arena, "goal": scenarios[j].goal,
                        "trace": traces[j], "plain": plain_traces[j]["pose"],
                        "title": f"{family}, {ltp_dir.name}, ep {j}:\n{outcome}, "
                                 f"{mechanism.replace('_', ' ')}"})
        # the first example of each of the most frequent mechanisms, then more of them
        ranked = [m for m, _ in only.most_common()]
        for k in range(args.examples):
            for m in ranked:
                if sum(p["title"].startswith(f"{family},") for p in panels) >= args.examples:
                    break
                if k < len(candidates[m]):
                    panels.append(candidates[m][k])
        cells = [f"{only[m]} / {every[m]}" for m in MECHANISMS]
        lines.append(f"| {family} | {total} | {sum(every.values())} | {sum(only.values())} | "
                     + " | ".join(cells) + " |")
    table = "\n".join(lines)
    print("mechanism cells: LTP-only failures / all LTP failures")
    print(table)
    if args.write:
        write_between_markers(args.write, table, args.block)
    if args.figure and panels:
        from hmrl.plots import ltp_episodes

        for path in ltp_episodes(panels, args.figure):
            print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
