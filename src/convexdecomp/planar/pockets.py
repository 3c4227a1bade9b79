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
#: Before that, they are moved along the boundary into the chain between them by this
#: fraction of epsilon, a hundred times the inset, so that a chord through an end's own
#: vertex leaves the end on the chain's side (see :func:`_inset`) unless it leaves the
#: vertex within 0.6 degrees of the boundary (at ten times, a chord 3 degrees off a
#: ring's inner edge counted as separating the pairs at its end, and the rounds repeated
#: the same cuts).
SLIDE = 1e-2
#: Bisection steps that place a pair's second point on its edge (to 2**-20 of it).
BISECTIONS = 20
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
    # Not within a hair of it either: a segment along a straight stretch of the boundary
    # (a cut edge of a part) touches it or misses it by a rounding, which decided whether
    # a pair was found (the same part moved or scaled got other pairs, and other parts).
    outside = ~shapely.dwithin(lines, polygon, 1e-9 * eps)
    a, b, bottom = a[outside], b[outside], bottom[outside]
    a, b = _inset(a, polygon, eps, 1.0), _inset(b, polygon, eps, -1.0)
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
    """For each start of `chain` (an open polyline), the first point after it whose
    segment from the start has a chain vertex between them more than `eps` away: the
    start, that point, and the chain's vertex farthest from their segment.

    The compiled scan (quadratic per start, short since it stops at the first) finds the
    first such *vertex*; the point is then found on the edge that leads to it, by
    bisection. Taking the vertex itself overshot: a part may end anywhere before a
    pair's end, and on a coarse chain the vertex can lie well past where the chain
    strays `eps` (on a 64-gon ring at a large epsilon, parts a little deeper than
    epsilon held every pair, and the verification rounds and bisections that followed
    left two parts too many).
    """
    start, partner, deepest = _core.chain_pairs(np.ascontiguousarray(chain, dtype=float),
                                                float(eps) * (1 + 1e-6), MAX_SPAN)
    return chain[start], _exact_ends(chain, start, partner, eps), chain[deepest]


def _exact_ends(chain: np.ndarray, start: np.ndarray, partner: np.ndarray,
                eps: float) -> np.ndarray:
    """The first point on the edge from ``chain[partner - 1]`` to ``chain[partner]`` at
    which the chain from ``chain[start]`` strays more than `eps` from the segment."""
    if len(start) == 0:
        return np.empty((0, 2))
    x, q0, q1 = chain[start], chain[partner - 1], chain[partner]
    count = partner - start - 1  # the vertices strictly between the start and the edge's end
    first = np.repeat(start + 1 - np.cumsum(np.concatenate([[0], count[:-1]])), count)
    inner = chain[np.arange(int(count.sum())) + first]  # every pair's inner vertices, flat
    offsets = np.concatenate([[0], np.cumsum(count)[:-1]])
    x_flat = np.repeat(x, count, axis=0)
    lo, hi = np.zeros(len(start)), np.ones(len(start))
    for _ in range(BISECTIONS):
        mid = (lo + hi) / 2
        y = q0 + mid[:, None] * (q1 - q0)
        e = np.repeat(y - x, count, axis=0)
        cross = np.abs((inner[:, 0] - x_flat[:, 0]) * e[:, 1]
                       - (inner[:, 1] - x_flat[:, 1]) * e[:, 0])
        far = np.maximum.reduceat(cross, offsets) > eps * np.linalg.norm(y - x, axis=1)
        hi, lo = np.where(far, mid, hi), np.where(far, lo, mid)
    return q0 + hi[:, None] * (q1 - q0)


def _inset(points: np.ndarray, polygon: Polygon, eps: float, toward: float) -> np.ndarray:
    """`points` on the boundary moved a hair along it, forwards (`toward` 1) or backwards
    (-1), into the chain between a pair's ends, then a hair into `polygon`
    (counter-clockwise exterior: inwards is to the left of the boundary's direction).

    A pair's ends are boundary samples, and many are polygon vertices: moved only along
    the vertex's normal, an end would lie on every chord through that vertex that runs
    along the normal (on a ring, the radial cut there), and the side test would count
    such a cut as separating the pair by a rounding, though the part on the chain's side
    holds both ends. The cover took those cuts at both ends of a pair, and the part
    between them came out deeper than epsilon (coarse rings got two or three parts too
    many from the rounds and bisections that followed). Moved into the chain first, an
    end is on the chain's side of a cut through its vertex, so such a cut does not count.
    """
    boundary = polygon.exterior
    length = boundary.length
    along = shapely.line_locate_point(boundary, shapely.points(points))
    along = np.mod(along + toward * SLIDE * eps, length)
    points = shapely.get_coordinates(shapely.line_interpolate_point(boundary, along))
    step = 1e-3 * eps
    ahead = shapely.get_coordinates(shapely.line_interpolate_point(
        boundary, np.mod(along + step, length)))
    behind = shapely.get_coordinates(shapely.line_interpolate_point(
        boundary, np.mod(along - step, length)))
    tangent = ahead - behind
    tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-300)
    left = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    return points + INSET * eps * left
