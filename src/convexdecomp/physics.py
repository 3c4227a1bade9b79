"""Convex pieces a 2D physics engine accepts (Box2D allows at most 8 vertices a polygon).

Each part's convex hull is taken (it contains the part, so the pieces cover the shape),
conservatively simplified (an edge is dropped by extending its two neighbours until they
meet, which only grows the hull, while the growth stays under a tolerance), and then, if it
still has more than `max_vertices` corners, cut along diagonals into convex pieces of at
most `max_vertices` corners that tile it exactly.
"""

from __future__ import annotations

import numpy as np

from .errors import ParameterError
from .planar.result import Decomposition

__all__ = ["check_max_vertices", "convex_pieces", "pieces_document",
           "simplify_convex_outward", "split_convex"]


def simplify_convex_outward(ring: np.ndarray, tolerance: float) -> np.ndarray:
    """Drop corners of a CCW convex polygon while the polygon only grows, by at most
    `tolerance` (the height of each added triangle over the edge it replaces).

    Examples
    --------
    >>> square_with_bevel = np.array([[0, 0], [1, 0], [1, 0.99], [0.99, 1], [0, 1]], float)
    >>> simplify_convex_outward(square_with_bevel, 0.02).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    """
    ring = np.asarray(ring, dtype=float)
    while len(ring) > 3:
        n = len(ring)
        best, best_height, best_apex = -1, tolerance, None
        for i in range(n):  # edge i runs from ring[i] to ring[i + 1]
            p0, p1 = ring[i - 1], ring[i]
            q0, q1 = ring[(i + 1) % n], ring[(i + 2) % n]
            d1, d2 = p1 - p0, q1 - q0
            cross = d1[0] * d2[1] - d1[1] * d2[0]
            if cross <= 1e-15 * (np.dot(d1, d1) + np.dot(d2, d2)):
                continue  # the neighbours do not meet beyond the edge
            t = ((q0 - p1)[0] * d2[1] - (q0 - p1)[1] * d2[0]) / cross
            apex = p1 + t * d1
            edge = q0 - p1
            length = np.hypot(*edge)
            height = abs(edge[0] * (apex - p1)[1] - edge[1] * (apex - p1)[0]) / max(length,
                                                                                   1e-300)
            if t >= 0 and height <= best_height:
                best, best_height, best_apex = i, height, apex
        if best < 0:
            break
        ring = np.vstack([ring[: best], [best_apex], ring[best + 2 :]]) if best + 2 <= n \
            else np.vstack([[best_apex], ring[1:best]])
    return ring


def split_convex(ring: np.ndarray, max_vertices: int) -> list[np.ndarray]:
    """Cut a convex polygon into convex pieces of at most `max_vertices` corners (a fan of
    consecutive corners from corner 0; the pieces tile the polygon).

    Examples
    --------
    >>> octagon = np.array([[np.cos(a), np.sin(a)] for a in np.arange(8) * np.pi / 4])
    >>> [len(p) for p in split_convex(octagon, 4)]
    [4, 4, 4]
    """
    ring = np.asarray(ring, dtype=float)
    if len(ring) <= max_vertices:
        return [ring]
    pieces, start = [], 1
    while start < len(ring) - 1:
        stop = min(start + max_vertices - 2, len(ring) - 1)
        pieces.append(np.vstack([ring[:1], ring[start : stop + 1]]))
        start = stop
    return pieces


def check_max_vertices(max_vertices) -> None:
    """ParameterError unless `max_vertices` is an integer >= 3 (a polygon's least)."""
    if not isinstance(max_vertices, int | np.integer) or max_vertices < 3:
        raise ParameterError(f"max_vertices must be an integer >= 3, got {max_vertices!r}")


def convex_pieces(result: Decomposition, max_vertices: int = 8,
                  tolerance: float | None = None) -> list[np.ndarray]:
    """Convex pieces (CCW (k, 2) vertex arrays) that together cover the shape.

    Parameters
    ----------
    result : Decomposition
    max_vertices : int
        Most corners a piece may have (at least 3; Box2D: 8).
    tolerance : float, optional
        How far simplification may push a hull outwards, in input units (default 0.002 R).

    Examples
    --------
    >>> from convexdecomp import decompose
    >>> u = decompose([[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]])
    >>> [len(p) for p in convex_pieces(u, 8)]
    [4, 4, 4]
    """
    check_max_vertices(max_vertices)
    tolerance = 0.002 * result.R if tolerance is None else float(tolerance)
    pieces = []
    for hull in result.hulls:
        if hull.geom_type != "Polygon" or hull.area <= 0:
            continue
        ring = np.asarray(hull.exterior.coords)[:-1]
        if not hull.exterior.is_ccw:
            ring = ring[::-1]
        ring = simplify_convex_outward(ring, tolerance)
        pieces += split_convex(ring, int(max_vertices))
    return pieces


def pieces_document(result: Decomposition, pieces: list[np.ndarray]) -> dict:
    """The ``--pieces`` JSON: CCW vertices in a y-up frame, and the units.

    Image inputs are mapped to x = column, y = -row (pixels, y up), which turns the image's
    clockwise into counter-clockwise; polygon inputs keep their coordinates and units.
    """
    image = result.metadata.get("kind") == "image"
    out = []
    for piece in pieces:
        xy = np.column_stack([piece[:, 0], -piece[:, 1]]) if image else piece
        area2 = np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1])
        if area2 < 0:
            xy = xy[::-1]
        out.append({"vertices": xy.tolist()})
    units = ("pixels; x = column, y = -row (y up)" if image
             else "the input's own units and axes")
    return {"pieces": out, "units": units, "max_vertices": max(len(p) for p in pieces)
            if pieces else 0}
