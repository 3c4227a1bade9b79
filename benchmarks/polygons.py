"""Polygons with holes: every polygon of the polygons set (DejaVu glyphs, earcut fixtures,
countries; shipped in the package).

Prints, per polygon: holes, parts, cuts opened for holes, largest part depth / R, share
of parts within epsilon, bisections (parts the solve-verify loop left too deep) and
seconds, the process's peak resident memory so far (MB), and whether the parts tile the
input itself: the symmetric difference of their union and the polygon as a share of its
area, and the share of the input's vertices on some part's boundary. Invalid fixtures
are repaired by the same reader the library uses.

    python benchmarks/polygons.py [--data DIR] [--eps 0.06]
                                  [--timeout 60] [--only NAME ...]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import shape

from convexdecomp import data, decompose
from convexdecomp.io.readers import as_polygonal


def polygons(folder: Path):
    """(name, polygon) for every feature of every GeoJSON file in `folder`."""
    for path in sorted(folder.glob("*.geojson")):
        for feature in json.loads(path.read_text())["features"]:
            p = feature["properties"]
            label = p.get("char") or p.get("name") or p.get("NAME") or ""
            yield f"{path.stem}:{label}", as_polygonal(shape(feature["geometry"]))


def _tiling(result, polygon) -> str:
    """Symmetric difference of the parts' union and `polygon` (share of its area), and
    the share of its vertices on a part's boundary (in percent)."""
    union = shapely.union_all(list(result.parts))
    difference = union.symmetric_difference(polygon).area / polygon.area
    edges = shapely.union_all([p.boundary for p in result.parts])
    vertices = shapely.points(shapely.get_coordinates(polygon))
    kept = 100 * shapely.dwithin(edges, vertices, 1e-9 * result.R).mean()
    return f"{difference:>9.0e}{kept:>7.1f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=None,
                        help="folder of the set (default: convexdecomp.data.fetch("
                        "'polygons'), downloaded once into the cache)")
    parser.add_argument("--eps", type=float, default=0.06)
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument("--only", nargs="*", default=None, help="names containing these")
    args = parser.parse_args()
    print(f"{'polygon':<44}{'holes':>6}{'parts':>6}{'opened':>7}{'depth':>8}{'ok%':>6}"
          f"{'bisect':>7}{'s':>8}{'peak MB':>8}{'symdiff':>9}{'kept%':>7}")
    seconds = []
    for name, polygon in polygons(Path(args.data) if args.data else data.fetch("polygons")):
        if args.only and not any(o in name for o in args.only):
            continue
        holes = sum(len(g.interiors) for g in getattr(polygon, "geoms", [polygon]))
        start = time.perf_counter()
        try:
            result = decompose(polygon, epsilon=args.eps, timeout=args.timeout)
        except Exception as exc:  # a failure is a row to print, not a stop
            print(f"{name:<44}{holes:>6}  failed after {time.perf_counter() - start:.1f} s: "
                  f"{type(exc).__name__}")
            continue
        t = time.perf_counter() - start
        seconds.append(t)
        ok = 100 * np.mean(result.part_depth <= args.eps * (1 + 1e-6))
        print(f"{name:<44}{holes:>6}{len(result.parts):>6}"
              f"{result.solver.get('holes_opened', 0):>7}{result.max_depth:>8.4f}{ok:>6.0f}"
              f"{result.solver.get('bisections', 0):>7}{t:>8.2f}"
              f"{result.solver['peak_memory_mb']:>8.0f}{_tiling(result, polygon)}", flush=True)
    if seconds:
        print(f"median {np.median(seconds):.2f} s, max {max(seconds):.2f} s over "
              f"{len(seconds)} polygons")


if __name__ == "__main__":
    main()
