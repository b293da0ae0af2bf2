"""Where a changed target choice wins or loses: two systems on the same episodes.

Reads two ``hmrl-bench`` / ``hmrl-eval`` output folders per training seed, evaluated on
the same scenarios with the same noise (``env.noise.stream=episode``) and
``eval.trace=true``: system A (``--a``, e.g. HM-DRL, whose person presses) and system B
(``--b``, e.g. LTP-DRL), in the same seed order. For every family and every episode that
one of them solved and the other did not, it finds the first step at which the two drove
to different targets (:func:`hmrl.ltp.diagnosis.first_divergence`) and measures, on the
true arena of that scenario, the clearance of the straight line from the robot to each
system's target there (:func:`hmrl.ltp.diagnosis.segment_clearance`): a line nearer an
obstacle than the collision distance cannot be driven straight. Prints a markdown table
(``--write FILE --block NAME`` puts it between ``<!-- NAME:start -->`` and
``<!-- NAME:end -->``).

Run: ``python scripts/compare_choices.py --a DIR [DIR ...] --b DIR [DIR ...]
[--families maze office ...] [--label-a hmdrl --label-b ltp_drl]``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np


def _pairs(a_dir: Path, b_dir: Path, family: str):
    """(A's divergence record or None, A solved, B solved, collision distance) per episode
    where exactly one of the two solved it, and the episode count."""
    from hmrl.evaluation import read_traced_pair
    from hmrl.ltp.diagnosis import first_divergence, segment_clearance

    try:
        pair = read_traced_pair(a_dir / f"eval_{family}", b_dir / f"eval_{family}")
    except (FileNotFoundError, ValueError) as error:
        raise SystemExit(f"error: {error}") from None
    out = []
    for j, (a, b) in enumerate(zip(pair.rows, pair.other_rows, strict=True)):
        a_ok, b_ok = a["outcome"] == "success", b["outcome"] == "success"
        if a_ok == b_ok:
            continue
        record = first_divergence(pair.traces[j], pair.other_traces[j])
        if record is not None:
            arena = pair.scenarios[j].arena
            record["clear"] = segment_clearance(arena, record["pose"], record["target"])
            record["other_clear"] = segment_clearance(arena, record["pose"],
                                                      record["other_target"])
        out.append((record, a_ok, b_ok, pair.collision_distance))
    return out, len(pair.rows)


def _cells(records: list) -> tuple[str, str, str]:
    """'k of n' with A's line blocked, with B's line blocked, and A's median hold."""
    known = [(r, c) for r, _, _, c in records if r is not None]
    if not known:
        return "", "", ""
    a_blocked = sum(r["clear"] < c for r, c in known)
    b_blocked = sum(r["other_clear"] < c for r, c in known)
    hold = float(np.median([r["hold"] for r, _ in known]))
    return f"{a_blocked} of {len(known)}", f"{b_blocked} of {len(known)}", f"{hold:.0f}"


def main(argv: list[str] | None = None) -> int:
    from hmrl.reporting import write_between_markers

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--a", nargs="+", required=True, type=Path)
    parser.add_argument("--b", nargs="+", required=True, type=Path)
    parser.add_argument("--label-a", default="A")
    parser.add_argument("--label-b", default="B")
    parser.add_argument("--families", nargs="+",
                        default=["standard", "cul_de_sac", "rooms", "office", "clutter", "maze"])
    parser.add_argument("--write", default=None)
    parser.add_argument("--block", default="choice_lines")
    args = parser.parse_args(argv)
    if len(args.a) != len(args.b):
        parser.error("--a and --b need one folder each per seed, in the same order")
    a, b = args.label_a, args.label_b
    lines = [f"| family | episodes | only {a} solved | {a}'s line blocked | {b}'s line blocked "
             f"| {a} held its target, steps (median) | only {b} solved | {a}'s line blocked "
             f"| {b}'s line blocked | {a} held its target, steps (median) |",
             "|" + "---|" * 10]
    for family in args.families:
        total, only_a, only_b = 0, [], []
        for a_dir, b_dir in zip(args.a, args.b, strict=True):
            records, n = _pairs(a_dir, b_dir, family)
            total += n
            only_a += [r for r in records if r[1]]
            only_b += [r for r in records if r[2]]
        lines.append(f"| {family} | {total} | {len(only_a)} | " + " | ".join(_cells(only_a))
                     + f" | {len(only_b)} | " + " | ".join(_cells(only_b)) + " |")
    table = "\n".join(lines)
    print(f"first step at which {a} and {b} drove to different targets; a line is blocked "
          f"where it passes nearer an obstacle than the collision distance")
    print(table)
    if args.write:
        write_between_markers(args.write, table, args.block)
    return 0


if __name__ == "__main__":
    sys.exit(main())
