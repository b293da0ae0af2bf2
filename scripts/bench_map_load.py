"""Benchmark: time and peak memory to load (or refuse) a large ROS ``map_server`` map.

Writes a W x W occupancy image (default 4000 x 4000 at 0.05 m: a 200 m map) into a temp
folder, either with ``--speckle`` (a share of isolated occupied cells, like a noisy SLAM map)
or as a ``--checker`` board (the worst case for the rectangle merge: every second cell), and
times :func:`hmrl.envs.load_map` on it. Run each case in its own process (peak RSS is per
process).

Run: ``python scripts/bench_map_load.py [--size 4000] [--speckle 0.01 | --checker]``.
"""

from __future__ import annotations

import argparse
import platform
import resource
import tempfile
import time
from pathlib import Path

import numpy as np


def main() -> None:
    from PIL import Image

    from hmrl.envs import MapError, load_map

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=4000)
    parser.add_argument("--speckle", type=float, default=0.01)
    parser.add_argument("--checker", action="store_true")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    n = args.size
    image = np.full((n, n), 255, dtype=np.uint8)
    if args.checker:
        image[(np.add.outer(np.arange(n), np.arange(n)) % 2) == 0] = 0
        case = "checker board"
    else:
        image[np.random.default_rng(args.seed).random((n, n)) < args.speckle] = 0
        case = f"{100 * args.speckle:g} % speckle (seed {args.seed})"
    with tempfile.TemporaryDirectory() as folder:
        Image.fromarray(image).save(Path(folder) / "m.pgm")
        (Path(folder) / "m.yaml").write_text("image: m.pgm\nresolution: 0.05\n"
                                             "origin: [0, 0, 0]\n")
        t0 = time.perf_counter()
        try:
            fixed = load_map(Path(folder) / "m.yaml")
            outcome = f"loaded ({len(fixed.arena.boxes)} boxes)"
        except MapError as err:
            outcome = "refused: " + str(err).split(": ", 1)[1][:90]
        seconds = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6  # kB on Linux -> GB
    print(f"host: {platform.node()}; {n} x {n} map, {case}: {outcome}")
    print(f"load_map {seconds:.1f} s, peak RSS of this process {peak:.2f} GB")


if __name__ == "__main__":
    main()
