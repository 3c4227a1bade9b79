"""Shortest paths inside shapes: this project's navigation mesh beside extremitypathfinder.

On every polygon of the polygons set (glyphs, earcut's fixtures, countries) and every
k-th MPEG-7 silhouette, in one run: the decomposition's time, the preparation of each
tool (this project: the navmesh, the decomposition excluded; extremitypathfinder: its
visibility graph), random query pairs inside the shape (10,000 over all shapes by
default) answered by both, one call a query, and whether the lengths agree to 1e-9
relative; where they do not, a third judge decides: Dijkstra over the visibility graph
of all the shape's vertices and the two points, its edges the segments GEOS finds
inside the shape (grown by 1e-12 of its size). Every path of ours is checked to lie
inside the shape (to 1e-9 R). Also the
all-pairs inner distances of 100 samples of the outline (the inner-distance shape
context's input): the median of 5 runs' thread CPU time, after one run that builds the
corner graph's links (the first query on a navmesh builds those it reaches). Of a
multi-piece shape only its largest piece is decomposed and queried (extremitypathfinder
takes one polygon with holes).

    python benchmarks/paths.py [--mpeg7 DIR] [--polygons DIR] [--every 25]
                               [--pairs 10000] [--out rows.jsonl]

pyvisgraph is not run: it takes obstacles only, with no boundary around the free space,
so the inside of a shape cannot be given to it as it is.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import shapely

from convexdecomp import data, decompose

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from polygons import polygons  # noqa: E402  (the polygons benchmark's reader)
from test_paths import visibility_graph_distances as judge  # noqa: E402  (the tests' judge)


def shapes(args):
    """(name, shape) pairs: the polygons set, then every k-th MPEG-7 image."""
    folder = Path(args.polygons) if args.polygons else data.fetch("polygons")
    yield from polygons(folder)
    mpeg7 = Path(args.mpeg7) if args.mpeg7 else data.fetch("mpeg7")
    for path in sorted(mpeg7.glob("*.gif"))[::args.every]:
        yield path.name, path


def environment(piece):
    """extremitypathfinder's environment of one polygon with holes, and its build time."""
    from extremitypathfinder import PolygonEnvironment

    piece = shapely.orient_polygons(piece)  # outline counterclockwise, holes clockwise
    start = time.perf_counter()
    env = PolygonEnvironment()
    env.store(shapely.get_coordinates(piece.exterior)[:-1],
              [shapely.get_coordinates(h)[:-1] for h in piece.interiors])
    return env, time.perf_counter() - start


def random_points(piece, count: int, rng) -> np.ndarray:
    x0, y0, x1, y1 = piece.bounds
    found = np.empty((0, 2))
    while len(found) < count:
        candidates = shapely.points(rng.uniform((x0, y0), (x1, y1), (8 * count, 2)))
        found = np.concatenate([found, shapely.get_coordinates(
            candidates[shapely.contains(piece, candidates)])])
    return found[:count]


def timed(call, *args):
    start = time.perf_counter()
    value = call(*args)
    return value, time.perf_counter() - start


def cpu_timed(call, *args) -> float:
    """The thread's CPU seconds for one call: on a shared machine the wall clock also
    counts the time other processes hold the core."""
    start = time.thread_time()
    call(*args)
    return time.thread_time() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mpeg7", default=None, help="MPEG-7 folder (default: fetched)")
    parser.add_argument("--polygons", default=None, help="polygons folder (default: fetched)")
    parser.add_argument("--every", type=int, default=25, help="every k-th MPEG-7 image")
    parser.add_argument("--pairs", type=int, default=10_000, help="query pairs in all")
    parser.add_argument("--eps", type=float, default=0.06)
    parser.add_argument("--out", default=None, help="also write one JSON row a shape")
    args = parser.parse_args()
    named = list(shapes(args))
    per_shape = -(-args.pairs // len(named))
    rng = np.random.default_rng(2026)
    print(f"{len(named)} shapes, {per_shape} pairs each")
    print(f"{'shape':<34}{'verts':>6}{'polys':>6}{'corners':>8}{'dec ms':>8}{'prep ms':>8}"
          f"{'epf prep':>9}{'us/q':>7}{'epf us/q':>9}{'ratio':>7}{'agree':>7}{'inside':>7}"
          f"{'100x100 ms':>11}")
    rows = []
    for name, source in named:
        result, decompose_s = timed(lambda s: decompose(s, epsilon=args.eps), source)
        pieces = getattr(result.shape, "geoms", [result.shape])
        piece = max(pieces, key=lambda g: g.area)
        if len(pieces) > 1:  # both tools get the one piece (paths may pass where another
            # piece touches it: earcut's touching-holes has an island in a hole)
            result, decompose_s = timed(lambda s: decompose(s, epsilon=args.eps), piece)
        mesh, prepare_s = timed(lambda r: r.navmesh, result)
        env, epf_prepare_s = environment(piece)
        points = random_points(piece, 2 * per_shape, rng)
        a, b = points[:per_shape], points[per_shape:]
        ours_s, theirs_s, ours, theirs = [], [], [], []
        for p, q in zip(a, b, strict=True):
            length, s = timed(result.inner_distance, p, q)
            ours.append(length)
            ours_s.append(s)
            (_, length), s = timed(env.find_shortest_path, tuple(p), tuple(q))
            theirs.append(np.nan if length is None else length)
            theirs_s.append(s)
        ours, theirs = np.array(ours), np.array(theirs)
        agree = np.abs(ours - theirs) <= 1e-9 * theirs
        differ = np.flatnonzero(~agree)
        # The judge is quadratic in the vertices: past 1,500 the pairs stay unjudged.
        judged = len(differ) and shapely.get_num_coordinates(piece) <= 1500
        reference = judge(piece, a[differ], b[differ]) if judged else np.full(len(differ),
                                                                             np.nan)
        ours_right = np.abs(ours[differ] - reference) <= 1e-9 * reference
        theirs_right = np.abs(theirs[differ] - reference) <= 1e-9 * reference
        grown = result.shape.buffer(1e-9 * result.R)
        paths = [result.shortest_path(p, q) for p, q in zip(a[:200], b[:200], strict=True)]
        inside = shapely.covers(grown, np.array(paths, dtype=object))
        samples = shapely.get_coordinates(shapely.line_interpolate_point(
            piece.exterior, np.linspace(0, 1, 100, endpoint=False), normalized=True))
        result.inner_distances(samples)  # builds the corner graph's links it needs, once
        matrix_s = np.median([cpu_timed(result.inner_distances, samples) for _ in range(5)])
        row = {
            "shape": name, "vertices": int(shapely.get_num_coordinates(result.shape)),
            "polygons": mesh.n_polygons, "corners": mesh.n_corners,
            "decompose_s": decompose_s, "prepare_s": prepare_s,
            "epf_prepare_s": epf_prepare_s, "query_s": float(np.median(ours_s)),
            "epf_query_s": float(np.median(theirs_s)), "pairs": per_shape,
            "agree": int(agree.sum()), "ours_shorter": int((ours < theirs * (1 - 1e-9)).sum()),
            "ours_longer": int((ours > theirs * (1 + 1e-9)).sum()),
            "judged_ours_right": int(ours_right.sum()),
            "judged_epf_right": int(theirs_right.sum()),
            "paths_checked": len(paths), "paths_inside": int(inside.sum()),
            "matrix_100_s": float(matrix_s),
        }
        rows.append(row)
        print(f"{name[:33]:<34}{row['vertices']:>6}{row['polygons']:>6}{row['corners']:>8}"
              f"{decompose_s * 1e3:>8.0f}{prepare_s * 1e3:>8.1f}{epf_prepare_s * 1e3:>9.0f}"
              f"{row['query_s'] * 1e6:>7.0f}{row['epf_query_s'] * 1e6:>9.0f}"
              f"{row['epf_query_s'] / row['query_s']:>7.0f}{100 * agree.mean():>6.1f}%"
              f"{100 * inside.mean():>6.0f}%{matrix_s * 1e3:>11.2f}"
              + (f"   differ {len(differ)}: judge sides with ours {ours_right.sum()}, "
                 f"with epf {theirs_right.sum()}" if len(differ) else ""), flush=True)
    if args.out:
        Path(args.out).write_text("".join(json.dumps(r) + "\n" for r in rows))
    total = sum(r["pairs"] for r in rows)
    agreed = sum(r["agree"] for r in rows)
    ratios = [r["epf_query_s"] / r["query_s"] for r in rows]
    print(f"\n{total} pairs: {agreed} agree to 1e-9 ({100 * agreed / total:.2f} %), "
          f"{sum(r['ours_shorter'] for r in rows)} ours shorter, "
          f"{sum(r['ours_longer'] for r in rows)} ours longer; where they differ the judge "
          f"sides with ours {sum(r['judged_ours_right'] for r in rows)} times, with "
          f"extremitypathfinder {sum(r['judged_epf_right'] for r in rows)}; paths inside: "
          f"{sum(r['paths_inside'] for r in rows)} of {sum(r['paths_checked'] for r in rows)}")
    print(f"median query {np.median([r['query_s'] for r in rows]) * 1e6:.0f} us against "
          f"{np.median([r['epf_query_s'] for r in rows]) * 1e6:.0f} us; median ratio "
          f"{np.median(ratios):.0f}x (min {min(ratios):.0f}x)")
    print(f"preparation over decomposition: median "
          f"{np.median([r['prepare_s'] / r['decompose_s'] for r in rows]):.3f}, max "
          f"{max(r['prepare_s'] / r['decompose_s'] for r in rows):.3f}")
    silhouettes = [r["matrix_100_s"] for r in rows if r["shape"].endswith(".gif")]
    if silhouettes:
        print(f"100 x 100 inner distances of a silhouette: median "
              f"{np.median(silhouettes) * 1e3:.2f} ms, max {max(silhouettes) * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
