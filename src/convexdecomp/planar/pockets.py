"""Mutex pairs along the pockets of a polygon: rows that place cuts evenly on curved arcs.

A height function finds the pairs of one pocket only where the pocket is symmetric about
its direction: on a long curved arc (the inside of a ring, a glyph's bowl) sixteen
directions leave most sub-arcs without a pair of their own, so the cover spaces its cuts
too far apart and the verification rounds and bisections make up for it with extra parts.
Here the pairs come from the boundary itself. For each sample x of a pocket (the chain of
boundary between two consecutive hull vertices, deeper than epsilon), walk along the
chain to the first sample y such that the chain from x to y lies more than epsilon from
the segment xy. If that segment runs outside the polygon, every path inside the polygon
from x to y goes around the chain, so it dips more than epsilon in the direction normal
to xy: (x, y) is an epsilon-mutex pair for that height function (DESIGN.md section 1),
and any decomposition within epsilon cuts the chain between them. With a pair starting
at every sample, consecutive cuts on an arc end up at most one such sub-arc apart, which
is what the fewest parts need.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon

from .. import _core

__all__ = ["pocket_pairs"]

#: Pair starts along a pocket, as a fraction of epsilon (the chain's vertices all count
#: for the distance, so this only sets how evenly the rows are spread).
START_SPACING = 0.25
#: The pair's points are moved into the polygon by this fraction of epsilon (a point on
#: the boundary has no node of its own).
INSET = 1e-4
#: A pair's two points are at most this many samples apart (256 epsilon of boundary): the
#: scan per start is quadratic in its span, and a pocket's sub-arcs are far shorter.
MAX_SPAN = 1024


def pocket_pairs(polygon: Polygon, eps: float, directions: np.ndarray,
                 factor: float = 1.0):
    """Mutex point pairs along the pockets of `polygon` (no holes) deeper than `eps`,
    assigned to the nearest of `directions`.

    Parameters
    ----------
    polygon : shapely.Polygon
    eps : float
        Concavity bound: pockets at most this deep give no pairs.
    directions : (t, 2) float
        Unit directions; each pair is given the one nearest its own (normal to xy).
    factor : float
        The pairs are (factor * eps)-mutex: below 1, cuts placed one such sub-arc apart
        leave a margin below epsilon.

    Returns
    -------
    points_a, points_b : (P, 2) float
    windows : (P, 2) float
        Heights, in the assigned direction, of the chain between the pair's points
        (widened by its span on each side): where its cheapest cuts lie.
    direction_index : (P,) int

    Examples
    --------
    >>> from shapely.geometry import Point
    >>> from convexdecomp.directions import half_circle_directions
    >>> c = Point(0, 0).buffer(10, 64).difference(Point(0, 0).buffer(8, 64))
    >>> c = c.difference(Polygon([(0, -1e-3), (11, -1e-3), (11, 1e-3), (0, 1e-3)]))
    >>> a, b, windows, k = pocket_pairs(c, 1.0, half_circle_directions(16))
    >>> len(a) > 50, bool(np.all(np.linalg.norm(a - b, axis=1) > 7))  # chords of 8-circle
    (True, True)
    """
    empty = (np.empty((0, 2)), np.empty((0, 2)), np.empty((0, 2)), np.empty(0, dtype=int))
    polygon = shapely.orient_polygons(polygon)
    ring = np.asarray(polygon.exterior.segmentize(START_SPACING * eps).coords)[:-1]
    hull = np.ascontiguousarray(polygon.convex_hull.exterior.coords, dtype=float)
    if len(ring) < 4 or len(hull) < 4:
        return empty
    depth, _ = _core.hull_depths(np.ascontiguousarray(ring), hull)
    on_hull = depth <= 1e-9 * eps
    if not on_hull.any():
        return empty
    # Read the ring from a hull vertex, so that no pocket wraps around its end.
    first = int(np.argmax(on_hull))
    ring, depth, on_hull = (np.roll(x, -first, axis=0) for x in (ring, depth, on_hull))
    ring = np.vstack([ring, ring[:1]])
    depth, on_hull = np.append(depth, depth[0]), np.append(on_hull, True)
    hull_at = np.nonzero(on_hull)[0]
    found = []
    for lo, hi in zip(hull_at[:-1], hull_at[1:], strict=True):
        if hi - lo >= 3 and depth[lo:hi].max() > eps:
            found.append(_chain_pairs(ring[lo:hi + 1], factor * eps))
    if not found:
        return empty
    a, b, bottom = (np.concatenate(x) for x in zip(*found, strict=True))
    # The segment must run outside the polygon. Its ends are boundary samples, a rounding
    # error to either side of the boundary, so they are pulled in first: an end that
    # strays inside then does not count as the segment entering the polygon.
    step = (b - a) * np.minimum(1e-3 * eps / np.maximum(np.linalg.norm(b - a, axis=1),
                                                        1e-300), 0.01)[:, None]
    lines = shapely.linestrings(np.stack([a + step, b - step], axis=1))
    shapely.prepare(polygon)
    outside = ~shapely.intersects(lines, polygon)
    a, b, bottom = a[outside], b[outside], bottom[outside]
    a, b = _inset(a, polygon, eps), _inset(b, polygon, eps)
    inside = (shapely.contains_xy(polygon, a[:, 0], a[:, 1])
              & shapely.contains_xy(polygon, b[:, 0], b[:, 1]))
    a, b, bottom = a[inside], b[inside], bottom[inside]
    normal = np.column_stack([a[:, 1] - b[:, 1], b[:, 0] - a[:, 0]])
    index = np.argmax(np.abs(normal @ np.asarray(directions).T), axis=1)
    d = np.asarray(directions)[index]
    # The window: the heights of the chain (its two ends and its deepest point) along
    # the assigned direction, widened by their span on each side.
    h = np.column_stack([np.einsum("ij,ij->i", p, d) for p in (a, b, bottom)])
    span = h.max(axis=1) - h.min(axis=1)
    windows = np.column_stack([h.min(axis=1) - span, h.max(axis=1) + span])
    return a, b, windows, index


def _chain_pairs(chain: np.ndarray, eps: float):
    """For each start of `chain` (an open polyline), the first later vertex whose segment
    from the start has a chain vertex between them more than `eps` away: the start, that
    vertex, and the chain's vertex farthest from their segment (compiled: a quadratic
    scan per start, short since it stops at the first)."""
    start, partner, deepest = _core.chain_pairs(np.ascontiguousarray(chain, dtype=float),
                                                float(eps) * (1 + 1e-6), MAX_SPAN)
    return chain[start], chain[partner], chain[deepest]


def _inset(points: np.ndarray, polygon: Polygon, eps: float) -> np.ndarray:
    """`points` on the boundary moved a hair into `polygon` (counter-clockwise exterior:
    inwards is to the left of the boundary's direction at the nearest edge)."""
    boundary = polygon.exterior
    along = shapely.line_locate_point(boundary, shapely.points(points))
    step = 1e-3 * eps
    ahead = shapely.get_coordinates(shapely.line_interpolate_point(boundary, along + step))
    behind = shapely.get_coordinates(shapely.line_interpolate_point(boundary, along - step))
    tangent = ahead - behind
    tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-300)
    left = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    return points + INSET * eps * left
