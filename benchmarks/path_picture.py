"""Picture of shortest paths through the parts, for the README: a shape's parts, the
navigation mesh's convex polygons (thin grey) and the exact shortest paths between a few
point pairs (black, bending at the shape's reflex corners).

    python benchmarks/path_picture.py OUT.png [--shape example:camel-1.gif]
                                      [--glyph @] [--epsilon 0.06]

With --glyph the shape is that character of the bundled DejaVu Sans glyphs (holes
included); the pairs are the points of the shape farthest apart along a few directions.
"""

from __future__ import annotations

import argparse
import json
from importlib.resources import files

import numpy as np
import shapely
from shapely.geometry import shape as geojson_shape

from convexdecomp import decompose
from convexdecomp.cli import resolve_input
from convexdecomp.io.writers import Dot, Line, drawing_of, to_png


def glyph(char: str):
    path = files("convexdecomp") / "data" / "polygons" / "dejavusans_glyphs.geojson"
    for feature in json.loads(path.read_text())["features"]:
        if feature["properties"]["char"] == char:
            return geojson_shape(feature["geometry"])
    raise SystemExit(f"no glyph {char!r} in the bundled set")


def far_pairs(result, count: int = 3) -> list[tuple[np.ndarray, np.ndarray]]:
    """Pairs of points just inside the shape, far apart along `count` directions."""
    inner = result.shape.buffer(-0.02 * result.R)
    ring = shapely.get_coordinates(getattr(inner, "exterior", inner.convex_hull.exterior))
    pairs = []
    for angle in np.linspace(0, np.pi, count, endpoint=False):
        along = ring @ np.array([np.cos(angle), np.sin(angle)])
        pairs.append((ring[along.argmin()], ring[along.argmax()]))
    return pairs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out")
    parser.add_argument("--shape", default="example:camel-1.gif")
    parser.add_argument("--glyph", default=None)
    parser.add_argument("--epsilon", type=float, default=0.06)
    parser.add_argument("--size", type=int, default=480)
    args = parser.parse_args()
    source = glyph(args.glyph) if args.glyph else resolve_input(args.shape)
    result = decompose(source, epsilon=args.epsilon)
    drawing = drawing_of(result, layers=("parts", "navmesh", "cuts"), size=args.size)
    items = []
    for a, b in far_pairs(result):
        path = result.shortest_path(a, b)
        items.append(Line(np.asarray(path.coords), "#000000", 2.5, "path"))
        items += [Dot(a, 4.0, "#000000", "path-end"), Dot(b, 4.0, "#000000", "path-end")]
        print(f"path {np.round(a, 1).tolist()} -> {np.round(b, 1).tolist()}: length "
              f"{path.length:.1f} ({path.length / result.R:.3f} R), {len(path.coords) - 2} bends")
    drawing.layers.append(("path", items))
    to_png(drawing, args.out)
    print(f"{result.navmesh.n_polygons} convex polygons from {len(result.parts)} parts; "
          f"wrote {args.out}")


if __name__ == "__main__":
    main()
