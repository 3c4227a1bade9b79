"""Two installs of convexdecomp on the same MPEG-7 shapes, in turn, in one run.

A change to the planar engine must give parts no worse than before, and its speed-up is
only a ratio on this shared, noisy machine. This runs the shapes in blocks, each block
first with another interpreter (an install of the code before the change, say a
worktree of main with its own virtual environment) and then with this one, so both see
the same load; it prints the median wall and CPU time per shape of each (from the shape
read, as benchmarks/mpeg7.py times it), their ratio,
the mean parts and total cut length, and the shapes whose parts differ (as polygons:
wherever their rings start).

    python benchmarks/same_run.py --python OTHER/.venv/bin/python [--data DIR]
                                  [--eps 0.06] [--every 1] [--blocks 4]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

#: What each interpreter runs on its block: one JSON line per shape.
WORKER = r"""
import hashlib, json, sys, time
import numpy as np, shapely
from convexdecomp import decompose, load_shape
eps = float(sys.argv[1])
names = sys.argv[2:]
decompose(names[0], epsilon=eps)  # imports and first-call costs out of the timing
for name in names:
    shape = load_shape(name)[0]  # timed from the polygon, as benchmarks/mpeg7.py does
    wall, cpu = time.perf_counter(), time.process_time()
    result = decompose(shape, epsilon=eps)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    # Each part's outer ring from its lowest (then leftmost) vertex, counter-clockwise,
    # the parts by that vertex: the same polygons hash the same wherever a ring starts.
    rings = []
    for part in shapely.orient_polygons(result.parts):
        ring = np.round(shapely.get_coordinates(part.exterior)[:-1], 9)
        rings.append(np.roll(ring, -int(np.lexsort((ring[:, 0], ring[:, 1]))[0]), axis=0))
    rings.sort(key=lambda r: (r[0, 1], r[0, 0], len(r)))
    print(json.dumps({"name": name, "parts": len(result.parts), "seconds": wall,
                      "cpu": cpu, "cut": result.total_cut_length / result.R,
                      "hash": hashlib.sha1(np.concatenate(rings).tobytes()).hexdigest()}))
"""


def run_block(python: str, eps: float, names: list[str]) -> list[dict]:
    out = subprocess.run([python, "-c", WORKER, str(eps), *names], check=True,
                         capture_output=True, text=True)
    return [json.loads(line) for line in out.stdout.splitlines() if line.startswith("{")]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--python", required=True, help="the other install's interpreter")
    parser.add_argument("--data", type=Path, help="MPEG-7 folder (default: fetched)")
    parser.add_argument("--eps", type=float, default=0.06)
    parser.add_argument("--every", type=int, default=1, help="take every k-th shape")
    parser.add_argument("--blocks", type=int, default=4)
    args = parser.parse_args()
    if args.data is None:
        from convexdecomp import data

        args.data = data.fetch("mpeg7")
    names = [str(p) for p in sorted(Path(args.data).glob("*.gif"))[::args.every]]
    other, this = {}, {}
    for b in range(args.blocks):
        block = names[b::args.blocks]
        other.update((r["name"], r) for r in run_block(args.python, args.eps, block))
        this.update((r["name"], r) for r in run_block(sys.executable, args.eps, block))
    shapes = sorted(other)
    print(f"{len(shapes)} shapes at epsilon {args.eps}, {args.blocks} blocks in turn")
    print(f"{'':12} {'median ms':>10} {'CPU ms':>8} {'total s':>8} {'parts':>7} {'cut/R':>9}")
    for label, rows in (("other", other), ("this", this)):
        seconds = np.array([rows[n]["seconds"] for n in shapes])
        cpu = np.array([rows[n]["cpu"] for n in shapes])
        parts = np.mean([rows[n]["parts"] for n in shapes])
        cut = sum(rows[n]["cut"] for n in shapes)
        print(f"{label:12} {np.median(seconds) * 1e3:10.1f} {np.median(cpu) * 1e3:8.1f} "
              f"{seconds.sum():8.1f} {parts:7.3f} {cut:9.2f}")
    ratio = np.median([this[n]["seconds"] for n in shapes]) / np.median(
        [other[n]["seconds"] for n in shapes])
    print(f"ratio of medians this/other {ratio:.3f}")
    more = [n for n in shapes if this[n]["parts"] > other[n]["parts"]]
    fewer = [n for n in shapes if this[n]["parts"] < other[n]["parts"]]
    same = sum(this[n]["hash"] == other[n]["hash"] for n in shapes)
    print(f"identical parts {same}; more parts {len(more)}, fewer {len(fewer)}")
    for n in more + fewer:
        print(f"  {Path(n).name}: {other[n]['parts']} -> {this[n]['parts']}")


if __name__ == "__main__":
    main()
