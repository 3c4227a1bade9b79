"""Coarse rings: parts against the fewest a ring can have, over seeded random rings.

Each ring is an annulus of outer radius 1 whose circles are 4 * segments-gons (shapely's
buffer, the rings of tests/test_holes.py), with inner radius and epsilon_abs drawn
uniformly from their ranges. The fewest parts is the sagitta bound: each part holds an
arc of the inner circle at most 2 acos(1 - eps / inner) wide, unless the whole ring is
within eps of its hull (then one). A ring fails when it takes more than one part more
than that (or one fewer), or when a part is deeper than epsilon. The table gives the
rings, the failures, how many rings took each number of parts over the fewest, the
deepest part (in epsilon), the median, p95 and largest time per ring, and how many rings
needed more than one solve-verify round or a bisection; then every failing ring.

    python benchmarks/rings.py [--rings 500] [--seed 0] [--inner 0.45 0.92]
                               [--eps 0.04 0.15] [--segments 16]
"""

from __future__ import annotations

import argparse
import math
import time
from collections import Counter

import numpy as np
from shapely.geometry import Point

from convexdecomp import decompose


def coarse_ring(inner: float, segments: int):
    """The annulus between radius `inner` and 1, both circles as 4 * segments-gons."""
    disc = Point(0, 0).buffer(1.0, segments)
    return disc.difference(Point(0, 0).buffer(inner, segments))


def fewest_parts(inner: float, eps: float, segments: int) -> int:
    """The sagitta bound, or 1 where the polygon ring is within eps of its hull (its
    inner vertices lie (1 - inner) cos(pi / (4 segments)) inside the outer polygon)."""
    if (1 - inner) * math.cos(math.pi / (4 * segments)) <= eps:
        return 1
    widest = 2 * math.acos(1 - eps / inner)  # the widest arc one part can hold
    return math.ceil(2 * math.pi / widest)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rings", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--inner", type=float, nargs=2, default=[0.45, 0.92])
    parser.add_argument("--eps", type=float, nargs=2, default=[0.04, 0.15])
    parser.add_argument("--segments", type=int, default=16,
                        help="segments per quarter circle (shapely's buffer)")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    inners = rng.uniform(*args.inner, args.rings)
    epsilons = rng.uniform(*args.eps, args.rings)
    over: Counter[int] = Counter()
    seconds, depths, failed = [], [], []
    rounds_over_one = bisected = 0
    for inner, eps in zip(inners.tolist(), epsilons.tolist(), strict=True):
        start = time.perf_counter()
        result = decompose(coarse_ring(inner, args.segments), epsilon_abs=eps)
        seconds.append(time.perf_counter() - start)
        depth = float(np.max(result.part_depth) / result.epsilon)
        depths.append(depth)
        fewest = fewest_parts(inner, eps, args.segments)
        extra = len(result.parts) - fewest
        over[extra] += 1
        rounds_over_one += result.solver.get("rounds", 0) > 1
        bisected += result.solver.get("bisections", 0) > 0
        if not -1 <= extra <= 1 or depth > 1 + 1e-6:
            failed.append((inner, eps, len(result.parts), fewest, depth))
    histogram = " ".join(f"{k:+d}:{over[k]}" for k in sorted(over))
    t = np.array(seconds)
    print(f"{'rings':>6}{'fail':>6}  {'parts over fewest':<24}{'depth/eps':>10}{'t50 s':>8}"
          f"{'t95 s':>8}{'max s':>8}{'rounds>1':>9}{'bisected':>9}")
    print(f"{args.rings:>6}{len(failed):>6}  {histogram:<24}{max(depths):>10.4f}"
          f"{np.median(t):>8.3f}{np.percentile(t, 95):>8.3f}{t.max():>8.3f}"
          f"{rounds_over_one:>9}{bisected:>9}")
    for inner, eps, parts, fewest, depth in failed:
        print(f"failed: inner {inner!r} eps {eps!r}: {parts} parts, fewest {fewest}, "
              f"depth {depth:.4f} eps")


if __name__ == "__main__":
    main()
