"""MPEG-7 benchmark: convexdecomp against pymunk's convex_decomposition, in one run.

Prints, per epsilon: shapes, failures, parts mean/median, max depth/R median and p90,
share of parts with depth <= epsilon, total cut length / R, time per shape median/p95,
and the same figures for pymunk (a greedy peer returning overlapping hulls) at the same
tolerance (epsilon * R in pixels), with the time ratio.

    python benchmarks/mpeg7.py [--data DIR] [--eps 0.03 0.06 0.10]
                               [--every 1] [--out results.jsonl]
    python benchmarks/mpeg7.py --summarise results.jsonl

Both tools are timed from the same polygon (the image read into a shape first, by
``convexdecomp.load_shape``); the read's own time is a line of its own. Depth of a part is
measured the same way for both: the largest distance from its boundary to its convex
hull's boundary (convexdecomp.metrics.depth_concavity), divided by R. For
pymunk the "parts" are its hulls clipped to the shape. Peak MB is the benchmark process's
resident high-water mark after the runs (both tools run in it).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import shapely

from convexdecomp import data, decompose, load_shape
from convexdecomp.memory import peak_memory_mb
from convexdecomp.metrics import depth_concavity, shape_radius


def run_ours(path: Path, eps: float) -> dict:
    # Timed from the shape read, as pymunk is below; the read (image to polygon) is
    # timed on its own and reported beside it.
    start = time.perf_counter()
    shape, _ = load_shape(path)
    read = time.perf_counter() - start
    start, cpu = time.perf_counter(), time.process_time()
    result = decompose(shape, epsilon=eps)
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    return {
        "rounds": int(result.solver.get("rounds", 0)),
        "solver_calls": int(result.solver.get("milp_calls", 0)),
        "parts": len(result.parts), "max_depth": result.max_depth,
        "depth_ok": float(np.mean(result.part_depth <= eps * 1.0001)),
        "n_ok": int(np.sum(result.part_depth <= eps * 1.0001)),
        "cut_length": result.total_cut_length / result.R, "seconds": seconds,
        "read_seconds": read, "cpu_seconds": cpu, "peak_mb": peak_memory_mb(),
    }


def run_pymunk(path: Path, eps: float) -> dict:
    import pymunk.autogeometry as ag

    shape, _ = load_shape(path)
    radius = shape_radius(shape)
    start = time.perf_counter()
    hulls = []
    for poly in shapely.get_parts(shape):
        # pymunk takes the outer ring only (it has no holes), counter-clockwise.
        ring = np.asarray(shapely.orient_polygons(poly, exterior_cw=False).exterior.coords)
        hulls += ag.convex_decomposition(list(map(tuple, ring)), eps * radius)
    seconds = time.perf_counter() - start
    depths = []
    for hull in hulls:
        piece = shapely.Polygon([(p.x, p.y) for p in hull]).buffer(0).intersection(shape)
        for part in shapely.get_parts(piece):
            if part.geom_type == "Polygon" and part.area > 1e-9:
                depths.append(depth_concavity(part, 0.02 * eps * radius)[0] / radius)
    depths = np.array(depths) if depths else np.zeros(1)
    return {
        "parts": len(hulls), "max_depth": float(depths.max()),
        "depth_ok": float(np.mean(depths <= eps * 1.0001)),
        "n_ok": int(np.sum(depths <= eps * 1.0001)), "n_pieces": len(depths),
        "cut_length": float("nan"), "seconds": seconds, "peak_mb": peak_memory_mb(),
    }


def summarise(rows: list[dict], key: str) -> dict:
    ok = [r[key] for r in rows if r[key] is not None]
    if not ok:
        return {"shapes": len(rows), "failures": len(rows)}
    parts = np.array([r["parts"] for r in ok])
    depth = np.array([r["max_depth"] for r in ok])
    seconds = np.array([r["seconds"] for r in ok])
    n_ok = sum(r["n_ok"] for r in ok)
    n_all = sum(r.get("n_pieces", r["parts"]) for r in ok)
    return {
        "shapes": len(rows), "failures": len(rows) - len(ok),
        "parts_mean": parts.mean(), "parts_median": float(np.median(parts)),
        "depth_median": float(np.median(depth)), "depth_p90": float(np.percentile(depth, 90)),
        "share_ok": n_ok / max(n_all, 1),
        "cut_length": float(np.mean(cuts)) if (cuts := [r["cut_length"] for r in ok
                                                        if r["cut_length"] == r["cut_length"]])
        else float("nan"),
        "t_median": float(np.median(seconds)), "t_p95": float(np.percentile(seconds, 95)),
        "peak_mb": max((r.get("peak_mb", float("nan")) for r in ok), default=float("nan")),
        "t_p99": float(np.percentile(seconds, 99)), "t_max": float(seconds.max()),
        "calls": [r["solver_calls"] for r in ok if "solver_calls" in r],
        "rounds": [r["rounds"] for r in ok if "rounds" in r],
        "read": [r["read_seconds"] for r in ok if "read_seconds" in r],
        "cpu": [r["cpu_seconds"] for r in ok if "cpu_seconds" in r],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=None,
                        help="folder of the set (default: convexdecomp.data.fetch("
                        "'mpeg7'), downloaded once into the cache)")
    parser.add_argument("--eps", type=float, nargs="+", default=[0.03, 0.06, 0.10])
    parser.add_argument("--every", type=int, default=1, help="take every k-th shape")
    parser.add_argument("--out", default=None, help="also append per-shape rows (JSONL)")
    parser.add_argument("--summarise", nargs="+", default=None, metavar="ROWS.jsonl",
                        help="print the table from rows saved by --out instead of running")
    args = parser.parse_args()
    if args.summarise:
        saved = [json.loads(line) for f in args.summarise for line in open(f)]
        args.eps = sorted({r["eps"] for r in saved})
    files = []
    if not args.summarise:  # the saved rows are all a summary reads
        folder = Path(args.data) if args.data else data.fetch("mpeg7")
        files = sorted(folder.glob("*.gif"))[:: args.every]
    header = (f"{'method':<14}{'eps':>5}{'shapes':>7}{'fail':>5}{'parts':>7}{'med':>5}"
              f"{'depth50':>8}{'depth90':>8}{'ok%':>7}{'cut/R':>7}{'t50 ms':>8}{'t95 ms':>8}"
              f"{'peak MB':>8}")
    lines = [header]
    for eps in args.eps:
        rows = [r for r in saved if r["eps"] == eps] if args.summarise else []
        for path in [] if args.summarise else files:
            row = {"file": path.name, "eps": eps}
            for key, fn in (("ours", run_ours), ("pymunk", run_pymunk)):
                try:
                    row[key] = fn(path, eps)
                except Exception as exc:  # a failure is a result to count, not a stop
                    row[key] = None
                    row[key + "_error"] = repr(exc)
            rows.append(row)
            if args.out:
                with open(args.out, "a") as f:
                    f.write(json.dumps(row) + "\n")
        stats = {k: summarise(rows, k) for k in ("ours", "pymunk")}
        for key in ("ours", "pymunk"):
            s = stats[key]
            if "parts_mean" not in s:
                lines.append(f"{key:<14}{eps:>5.2f}{s['shapes']:>7}{s['failures']:>5}")
                continue
            lines.append(
                f"{key:<14}{eps:>5.2f}{s['shapes']:>7}{s['failures']:>5}{s['parts_mean']:>7.2f}"
                f"{s['parts_median']:>5.0f}{s['depth_median']:>8.4f}{s['depth_p90']:>8.4f}"
                f"{100 * s['share_ok']:>7.1f}{s['cut_length']:>7.2f}"
                f"{1000 * s['t_median']:>8.1f}{1000 * s['t_p95']:>8.1f}{s['peak_mb']:>8.0f}")
        if "t_median" in stats["ours"] and "t_median" in stats["pymunk"]:
            ratio = stats["ours"]["t_median"] / max(stats["pymunk"]["t_median"], 1e-9)
            ours = stats["ours"]
            lines.append(f"{'time ratio':<14}{eps:>5.2f}  ours/pymunk median = {ratio:.1f}x; "
                         f"ours p99 {1000 * ours['t_p99']:.0f} ms, max "
                         f"{1000 * ours['t_max']:.0f} ms")
            if ours["cpu"]:
                lines.append(f"{'ours CPU':<14}{eps:>5.2f}  median "
                             f"{1000 * np.median(ours['cpu']):.1f} ms a shape, p99 "
                             f"{1000 * np.percentile(ours['cpu'], 99):.0f} ms (steadier than "
                             "wall time on a shared machine)")
            if ours["read"]:
                lines.append(f"{'image read':<14}{eps:>5.2f}  median "
                             f"{1000 * np.median(ours['read']):.1f} ms a shape (not in t50: "
                             "both tools are timed from the polygon)")
            if ours["calls"]:
                calls, rounds = np.array(ours["calls"]), np.array(ours["rounds"])
                histogram = ", ".join(f"{k}: {n}" for k, n in
                                      zip(*np.unique(rounds, return_counts=True), strict=True))
                lines.append(f"{'solver calls':<14}{eps:>5.2f}  median {np.median(calls):.0f}, "
                             f"mean {calls.mean():.1f}, max {calls.max()}; rounds "
                             f"per shape {{{histogram}}}")
        if not args.summarise:
            print("\n".join(lines[-4:]), flush=True)
    print("\n" + "\n".join(lines))


if __name__ == "__main__":
    main()
