"""How results are judged (DESIGN.md section 5): R, depth concavity, hull excess.

Depth concavity of a part P is the largest distance from a point of P's boundary to the
boundary of its convex hull H(P). For a point inside a convex polygon that distance is the
smallest distance to the hull's edge lines, a concave function along each boundary edge,
so we sample every edge at a spacing ``s`` and the true value is at most the sampled one
plus ``s / 2`` (distance is 1-Lipschitz): :func:`depth_concavity` returns both.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from . import _core

__all__ = ["shape_radius", "depth_concavity", "deep_pockets", "hull_excess"]


#: Hulls with more vertices than this are measured through a simplification (see
#: _boundary_depths): every sample's depth is a scan of the hull's edges.
EXACT_HULL_VERTICES = 1000


def shape_radius(shape: Polygon | MultiPolygon) -> float:
    """R: the largest distance from the area centroid to the outer boundary.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> round(shape_radius(box(-1, -1, 1, 1)), 6)
    1.414214
    """
    centroid = np.asarray(shape.centroid.coords[0])
    exteriors = shapely.get_exterior_ring(shapely.get_parts(shape))
    coords = shapely.get_coordinates(exteriors)
    return float(np.max(np.linalg.norm(coords - centroid, axis=1)))


def depth_concavity(part: Polygon, spacing: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Depth concavity of `part`, the deepest boundary point, and its hull edge's normal.

    Parameters
    ----------
    part : shapely.Polygon
    spacing : float
        Sampling step along the boundary; the result is exact to within spacing / 2.

    Returns
    -------
    depth : float
        Largest sampled distance from the part's boundary to its hull's boundary.
    deepest : (2,) float
        Where it is attained.
    normal : (2,) float
        Unit normal of the hull edge nearest to the deepest point.

    Examples
    --------
    >>> from shapely.geometry import Polygon
    >>> u = Polygon([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)])
    >>> depth, point, normal = depth_concavity(u, 0.01)
    >>> float(depth)  # the notch walls are 1 from the hull's sides and bottom
    1.0
    """
    # The core finds the deepest sample (the first of equal depths) without measuring
    # every sample over every hull edge: the same values as the largest of
    # :func:`_boundary_depths` (``cpp/depth.cpp``).
    coords, offsets = ring_arrays(part)
    depth, point, normal = _core.face_depths(
        coords, np.arange(len(coords), dtype=np.int64), offsets,
        np.array([0, len(offsets) - 1], dtype=np.int64), float(spacing), EXACT_HULL_VERTICES)
    if np.isnan(point[0, 0]):  # a hull without area
        return 0.0, np.asarray(part.representative_point().coords[0]), np.array([1.0, 0.0])
    return float(depth[0]), point[0], normal[0]


def deep_pockets(part: Polygon, spacing: float, eps: float) -> tuple[np.ndarray, np.ndarray]:
    """The pockets of `part` deeper than `eps`, deepest first: for each, the unit normal
    of its hull edge and its deepest boundary point.

    The height function along such a normal measures that pocket's full depth, and the
    short cuts of a pocket start at its deepest point, so both serve as candidates from
    the start, saving verification rounds (DESIGN.md section 3, "Directions").

    Examples
    --------
    >>> from shapely.geometry import Polygon
    >>> notched = Polygon([(0, 0), (10, 0), (10, 4), (6, 4), (5, 3), (4, 4), (0, 4)])
    >>> normals, deepest = deep_pockets(notched, 0.01, 0.5)  # the notch, under the top
    >>> np.abs(normals).round(6).tolist(), deepest.round(6).tolist()  # normal up to sign
    ([[0.0, 1.0]], [[5.0, 3.0]])
    """
    depth, points, normal, edge = _boundary_depths(part, spacing)
    deep = np.nonzero(depth > eps)[0]
    if len(deep) == 0:
        return np.empty((0, 2)), np.empty((0, 2))
    # The deepest sample of each hull edge's pocket, pockets by decreasing depth.
    order = deep[np.lexsort((-depth[deep], edge[deep]))]
    first = order[np.r_[True, edge[order][1:] != edge[order][:-1]]]
    first = first[np.argsort(-depth[first], kind="stable")]
    return normal[first], points[first]


def _boundary_depths(part: Polygon, spacing: float):
    """Depth of every boundary sample of `part`, with its nearest hull edge's unit normal
    (into the hull) and index: the compiled core samples the rings, builds the hull and
    measures (``cpp/depth.cpp``).

    Inside a convex polygon, the distance to its boundary is the smallest distance to its
    edge lines. A detailed part's hull (an exact input: tens of thousands of vertices) is
    measured against its Douglas-Peucker simplification by a quarter of the sample
    spacing: a subset of its vertices, so a convex polygon inside it and within that of
    it; adding that to every depth keeps each one an upper bound.
    """
    coords, offsets = ring_arrays(part)
    return _core.boundary_depths(coords, offsets, float(spacing), EXACT_HULL_VERTICES)


def ring_arrays(part: Polygon) -> tuple[np.ndarray, np.ndarray]:
    """The closed rings of `part` (outer first) as one (n, 2) array and the ring starts
    (R + 1,), the layout the compiled core takes polygons in."""
    coords = np.ascontiguousarray(shapely.get_coordinates(part))  # outer ring, then holes
    if shapely.get_num_interior_rings(part) == 0:  # most parts: one ring, one call
        return coords, np.array([0, len(coords)], dtype=np.int64)
    rings = shapely.get_rings(part)
    offsets = np.zeros(len(rings) + 1, dtype=np.int64)
    np.cumsum(shapely.get_num_coordinates(rings), out=offsets[1:])
    return coords, offsets


def hull_excess(part: Polygon) -> float:
    """area(H(P)) / area(P) - 1."""
    return float(part.convex_hull.area / part.area - 1.0) if part.area > 0 else 0.0
