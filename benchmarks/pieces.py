"""2D physics pieces with and without circles and boxes: how many parts become a primitive,
and what that does to the piece count and to the bytes of the ``--pieces`` JSON.

Each shape is decomposed once at the default epsilon; its pieces are then made polygons
only (the default) and with ``primitives=("circle", "box")``, at each tolerance given (in
R; 0.002 is the default tolerance). Bytes are those the CLI writes (``json.dumps`` of
``pieces_document``). Rows: the bundled 2D examples one by one, then the MPEG-7 sample
summed.

    python benchmarks/pieces.py [--data DIR] [--every 25] [--tolerances 0.002 0.01 0.06]
"""

from __future__ import annotations

import argparse
import json
import time
from importlib.resources import files
from pathlib import Path

from convexdecomp import data, decompose
from convexdecomp.physics import Box, Circle, convex_pieces, pieces_document

EXAMPLES = ("fork-1.gif", "camel-1.gif", "glyph_B.geojson")


def measure(result, tolerance_r: float) -> dict:
    """Counts and bytes of one decomposition's pieces, polygons only and with primitives."""
    tolerance = tolerance_r * result.R
    start = time.perf_counter()
    plain = convex_pieces(result, 8, tolerance)
    middle = time.perf_counter()
    mixed = convex_pieces(result, 8, tolerance, primitives=("circle", "box"))
    end = time.perf_counter()
    size = [len(json.dumps(pieces_document(result, p)).encode()) for p in (plain, mixed)]
    return {"parts": len(result.hulls), "pieces": len(plain), "mixed": len(mixed),
            "circles": sum(isinstance(p, Circle) for p in mixed),
            "boxes": sum(isinstance(p, Box) for p in mixed),
            "bytes": size[0], "mixed_bytes": size[1], "seconds": middle - start,
            "mixed_seconds": end - middle}


def line(name: str, tolerance_r: float, shapes: int, rows: list[dict]) -> str:
    total = {k: sum(r[k] for r in rows) for k in rows[0]}
    return (f"{name:<18}{tolerance_r:>7g}{shapes:>7}{total['parts']:>7}{total['circles']:>8}"
            f"{total['boxes']:>7}{total['pieces']:>8}{total['mixed']:>7}"
            f"{total['bytes']:>10}{total['mixed_bytes']:>10}"
            f"{100 * (total['mixed_bytes'] / total['bytes'] - 1):>+8.1f}%"
            f"{1000 * total['seconds'] / shapes:>8.1f}"
            f"{1000 * total['mixed_seconds'] / shapes:>7.1f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=None,
                        help="folder of MPEG-7 (default: convexdecomp.data.fetch('mpeg7'))")
    parser.add_argument("--every", type=int, default=25,
                        help="take every k-th MPEG-7 shape, sorted by name (25: 51 shapes)")
    parser.add_argument("--tolerances", type=float, nargs="+", default=[0.002, 0.01, 0.06],
                        help="piece tolerances in R (0.002 is convex_pieces' default)")
    args = parser.parse_args()
    folder = Path(args.data) if args.data else data.fetch("mpeg7")
    examples = {name: decompose(str(files("convexdecomp") / "examples" / name))
                for name in EXAMPLES}
    sample = [decompose(str(p)) for p in sorted(folder.glob("*.gif"))[:: args.every]]
    print(f"{'shapes':<18}{'tol/R':>7}{'n':>7}{'parts':>7}{'circles':>8}{'boxes':>7}"
          f"{'pieces':>8}{'mixed':>7}{'bytes':>10}{'mixed':>10}{'bytes':>9}{'ms':>8}{'mixed':>7}")
    for tolerance_r in args.tolerances:
        for name, result in examples.items():
            print(line(name, tolerance_r, 1, [measure(result, tolerance_r)]))
        print(line(f"MPEG-7 1/{args.every}", tolerance_r, len(sample),
                   [measure(r, tolerance_r) for r in sample]))
    print("pieces, bytes, ms (convex_pieces per shape): polygons only; mixed: with "
          "primitives=('circle', 'box')")


if __name__ == "__main__":
    main()
