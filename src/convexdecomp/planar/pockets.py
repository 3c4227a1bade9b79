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

The compiled core (``cpp/pockets.cpp``) does every step from the boundary samples to the
pairs' points, their directions and windows, in the floating-point operations shapely's
(and numpy's) did where a rounding decides a pair (a sample on the hull, a segment a
hair from the boundary): what follows in each step's comments is why it is done so.

- The scan per start is quadratic in its span (MAX_SPAN), short since it stops at the
  first far vertex; the pair's second point is then placed on the edge that leads to
  that vertex by BISECTIONS halvings. Taking the vertex itself overshot: a part may end
  anywhere before a pair's end, and on a coarse chain the vertex can lie well past where
  the chain strays epsilon (on a 64-gon ring at a large epsilon, parts a little deeper
  than epsilon held every pair, and the verification rounds and bisections that
  followed left two parts too many).
- The segment must run outside the polygon, and not within a hair of it either: a
  segment along a straight stretch of the boundary (a cut edge of a part) touches it or
  misses it by a rounding, which decided whether a pair was found (the same part moved
  or scaled got other pairs). Its ends are pulled in first, by 1e-3 epsilon.
- The ends are moved along the boundary into the chain between them (SLIDE), then a
  hair into the polygon (INSET). Moved only along a vertex's normal, an end would lie on
  every chord through that vertex that runs along the normal (on a ring, the radial cut
  there), and the side test would count such a cut as separating the pair by a
  rounding, though the part on the chain's side holds both ends: the cover took those
  cuts at both ends of a pair and the part between them came out deeper than epsilon.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon

from .. import _core

__all__ = ["pocket_pairs", "POCKET_SETTINGS"]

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
#: The settings above, in the order the core takes them.
POCKET_SETTINGS = (START_SPACING, INSET, SLIDE, BISECTIONS, MAX_SPAN)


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
    polygon = shapely.orient_polygons(polygon)
    ring = np.ascontiguousarray(shapely.get_coordinates(polygon.exterior)[:-1])
    directions = np.ascontiguousarray(directions, dtype=float).reshape(-1, 2)
    return _core.pocket_pairs(ring, directions, float(eps), float(factor), *POCKET_SETTINGS)
