"""Jagged stars: cost against the number of pockets, beside pymunk in the same run.

A jagged star has n vertices at uniform random angles and radii uniform in [0.5, 1]
(times the outer radius): about n / 2 pockets deeper than epsilon at 0.06 R. The table
gives, per n, the median time, parts and pairs over the seeds, pymunk's pieces and time
(its greedy convex decomposition at the same tolerance), and the worst part's depth;
with --check-timeout, each star is run again with a timeout of half its time and the
largest overrun of that timeout is printed (it should stay under a second).

    python benchmarks/stars.py [--sizes 40 80 160 320 640] [--seeds 3] [--eps 0.06]
                               [--timeout 120] [--check-timeout]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import shapely
from shapely.geometry import Polygon

from convexdecomp import decompose
from convexdecomp.errors import DecompositionTimeout
from convexdecomp.metrics import shape_radius


def jagged_star(n: int, seed: int) -> Polygon:
    """n vertices at sorted uniform angles, radii uniform in [0.5, 1]."""
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, n))
    radii = rng.uniform(0.5, 1.0, n)
    return Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))


def run_pymunk(polygon: Polygon, eps: float) -> tuple[int, float]:
    import pymunk.autogeometry as ag

    ring = np.asarray(shapely.orient_polygons(polygon, exterior_cw=False).exterior.coords)
    start = time.perf_counter()
    hulls = ag.convex_decomposition(list(map(tuple, ring)), eps * shape_radius(polygon))
    return len(hulls), time.perf_counter() - start


def overrun(polygon: Polygon, eps: float, timeout: float) -> float:
    """How long past `timeout` a run that cannot finish in it takes to stop (0 if done)."""
    start = time.perf_counter()
    try:
        decompose(polygon, epsilon=eps, timeout=timeout)
    except DecompositionTimeout:
        return max(0.0, time.perf_counter() - start - timeout)
    return 0.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[40, 80, 160, 320, 640])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--eps", type=float, default=0.06)
    parser.add_argument("--timeout", type=float, default=120.0)
    parser.add_argument("--check-timeout", action="store_true")
    args = parser.parse_args()
    lines = [f"{'n':>5}{'seeds':>6}{'ours s':>9}{'max s':>8}{'parts':>7}{'pymunk':>8}"
             f"{'ratio':>7}{'pm ms':>7}{'depth/eps':>10}{'pairs':>8}{'rounds':>7}{'timeouts':>9}"
             f"{'overrun s':>10}"]
    print(lines[0], flush=True)
    for n in args.sizes:
        rows, theirs, timeouts, overruns = [], [], 0, []
        for seed in range(args.seeds):
            polygon = jagged_star(n, seed)
            theirs.append(run_pymunk(polygon, args.eps))
            start = time.perf_counter()
            try:
                result = decompose(polygon, epsilon=args.eps, timeout=args.timeout)
            except DecompositionTimeout:
                timeouts += 1
                continue
            seconds = time.perf_counter() - start
            rows.append((seconds, len(result.parts), result.max_depth / args.eps,
                         result.solver["pairs"], result.solver["rounds"], theirs[-1][0]))
            if args.check_timeout:
                overruns.append(overrun(polygon, args.eps, seconds / 2))
        pm_parts = np.median([p for p, _ in theirs])
        pm_ms = 1000 * np.median([t for _, t in theirs])
        if rows:
            t, parts, depth, pairs, rounds, pm = (np.array(c) for c in zip(*rows, strict=True))
            line = (f"{n:>5}{args.seeds:>6}{np.median(t):>9.2f}{t.max():>8.2f}"
                    f"{np.median(parts):>7.0f}{pm_parts:>8.0f}"
                    f"{np.median(parts / pm):>7.2f}"
                    f"{pm_ms:>7.2f}{depth.max():>10.3f}{np.median(pairs):>8.0f}"
                    f"{np.median(rounds):>7.0f}{timeouts:>9}"
                    f"{max(overruns) if overruns else float('nan'):>10.2f}")
        else:
            line = f"{n:>5}{args.seeds:>6}{'':>9}{'':>8}{'':>7}{pm_parts:>8.0f}{'':>7}" \
                   f"{pm_ms:>7.2f}{'':>10}{'':>8}{'':>7}{timeouts:>9}"
        lines.append(line)
        print(line, flush=True)


if __name__ == "__main__":
    main()
