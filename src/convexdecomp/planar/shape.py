"""A connected polygon prepared for sweeping: oriented rings, edge list, cached sweeps.

Coordinate convention (used everywhere in the planar backend): points are (x, y) in the
input's own units; outer rings are counter-clockwise and holes clockwise after
:func:`shapely.orient_polygons`, so the interior is on the left of every edge. Image
inputs use x = column, y = row, with pixel (r, c) covering [c, c+1] x [r, r+1]; the
rings' orientation is taken in that frame as it is.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Polygon

from .._core import NearestPoints
from .sweep import Sweep, SweepError, build_sweep

__all__ = ["PlanarShape", "sweepable_pieces"]

#: Copies of one point on the boundary (a pinch: a hole touching the outer ring, or a
#: ring touching itself) are swept moved apart by this fraction of the polygon's size,
#: each out of the polygon along its own corner's bisector. Left as they are, the sweep
#: cannot order the edges that meet there (two rings cross at a point of no height), and
#: a valid part of a polygon with holes raised SweepError in every other direction. Far
#: from the origin the copies move 16 units in the last place at least.
PINCH_OPENING = 1e-9


class PlanarShape:
    """One connected polygon (holes allowed) with its sweeps cached by direction.

    Parameters
    ----------
    polygon : shapely.Polygon
        A valid, non-empty polygon.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> shape = PlanarShape(box(0, 0, 2, 1))
    >>> len(shape.vertices), shape.holes
    (4, 0)
    """

    def __init__(self, polygon: Polygon):
        # Vertices a hair apart (noding leaves some ~1e-14 apart) make slivers of slabs
        # whose crossings cannot be ordered in floating point: merge them first.
        x0, y0, x1, y1 = polygon.bounds
        size = max(x1 - x0, y1 - y0)
        polygon = shapely.remove_repeated_points(polygon, 1e-9 * size)
        polygon = shapely.orient_polygons(polygon)
        rings = [polygon.exterior, *polygon.interiors]
        # Each ring from its lowest (then leftmost) vertex: the pairs, and so the parts,
        # do not depend on where a ring was started (a split's faces start anywhere).
        coords = [_from_lowest(np.asarray(ring.coords)[:-1]) for ring in rings]
        polygon = Polygon(coords[0], coords[1:])
        sizes = np.array([len(c) for c in coords])
        starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        local = [np.arange(n) for n in sizes]
        self.polygon = polygon
        self.vertices = np.concatenate(coords).astype(float)
        self.edges = np.concatenate(
            [np.column_stack([s + i, s + (i + 1) % n]) for s, i, n in zip(starts, local, sizes,
                                                                         strict=True)]
        )
        self.ring_of_vertex = np.repeat(np.arange(len(rings)), sizes)
        self.holes = len(rings) - 1
        # Far from the origin the opening must still be a few units in the last place.
        far = float(np.max(np.abs(self.vertices)))
        self._swept = _opened_pinches(self.vertices, self.edges,
                                      max(PINCH_OPENING * size, 16 * np.spacing(far)))
        self._sweeps: dict[tuple[float, float], Sweep] = {}

    def sweep(self, direction: np.ndarray) -> Sweep:
        """The :class:`Sweep` for `direction`, built once and cached.

        If floating-point ties make the sweep inconsistent (which needs two vertices at
        equal height to many digits), the direction is turned by a few 1e-9 radians. A
        vertex that two rings share (a hole touching the outer ring at a point, a valid
        polygon) is swept opened by PINCH_OPENING of the polygon's size.
        """
        key = (float(direction[0]), float(direction[1]))
        if key not in self._sweeps:
            d = np.asarray(direction, dtype=float)
            for attempt in range(5):
                try:
                    self._sweeps[key] = build_sweep(self._swept, self.edges, d)
                    break
                except SweepError:
                    if attempt == 4:
                        raise
                    # the C library's functions (math), as the core turns a part's
                    angle = math.atan2(d[1], d[0]) + 1e-9 * (attempt + 1)
                    d = np.array([math.cos(angle), math.sin(angle)])
        return self._sweeps[key]

    def nearest_vertices(self, points: np.ndarray) -> np.ndarray:
        """The polygon vertex nearest to each of `points`, shape (K, 2)."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        return self.vertices[NearestPoints(self.vertices).query(points)[1]]


def sweepable_pieces(shape, radius: float) -> list[Polygon]:
    """The connected polygons of `shape` (Polygon or MultiPolygon), largest first.

    A hole that touches the outer ring (or another hole) at a single point is valid, but
    the sweep cannot order the two coincident vertices; such a component is opened by
    about 1e-7 R at the pinch (an erosion by 2e-7 R and dilation by 1e-7 R, which moves
    the rest of the boundary inwards by 1e-7 R).
    """
    out = []
    # A polygon that needs no opening comes back as the same object (callers test it).
    components = [shape] if isinstance(shape, Polygon) else shapely.get_parts(shape)
    for component in sorted(components, key=lambda p: -p.area):
        coords = shapely.get_coordinates(component)
        rings = shapely.get_num_interior_rings(component) + 1
        if rings > 1 and len(np.unique(coords, axis=0)) < len(coords) - rings:
            # Erode by 2 delta, dilate by delta: the pinch opens by about delta.
            opened = component.buffer(-2e-7 * radius, join_style="mitre").buffer(
                1e-7 * radius, join_style="mitre")
            out += sorted((p for p in shapely.get_parts(opened) if p.area > 0),
                          key=lambda p: -p.area)
        else:
            out.append(component)
    return out


def _from_lowest(ring: np.ndarray) -> np.ndarray:
    """`ring` (open) turned to start at its lowest vertex, the leftmost of those."""
    return np.roll(ring, -int(np.lexsort((ring[:, 0], ring[:, 1]))[0]), axis=0)


def _opened_pinches(vertices: np.ndarray, edges: np.ndarray, step: float) -> np.ndarray:
    """`vertices` with each copy of a point the boundary passes more than once moved
    `step` out of the polygon, along the bisector of its own corner (the sum of its two
    edges' inward normals; the interior lies left of every edge). The copies then part
    and the pinch opens by about 2 `step`, as a dilation would open it there alone."""
    # The copies: equal to a neighbour in lexicographic order (np.unique by rows sorts
    # a structured copy, and was a third of building a part's shape).
    order = np.lexsort((vertices[:, 1], vertices[:, 0]))
    same = np.all(vertices[order[1:]] == vertices[order[:-1]], axis=1)
    copy = np.zeros(len(vertices), dtype=bool)
    copy[1:] |= same
    copy[:-1] |= same
    shared = np.sort(order[copy])
    if len(shared) == 0:
        return vertices
    previous = np.empty(len(vertices), dtype=np.int64)
    previous[edges[:, 1]] = edges[:, 0]
    following = np.empty(len(vertices), dtype=np.int64)
    following[edges[:, 0]] = edges[:, 1]
    incoming = vertices[shared] - vertices[previous[shared]]
    outgoing = vertices[following[shared]] - vertices[shared]
    incoming /= np.linalg.norm(incoming, axis=1, keepdims=True)
    outgoing /= np.linalg.norm(outgoing, axis=1, keepdims=True)
    inward = np.column_stack([-incoming[:, 1], incoming[:, 0]]) + np.column_stack(
        [-outgoing[:, 1], outgoing[:, 0]])
    norm = np.linalg.norm(inward, axis=1, keepdims=True)
    # A spike (the boundary turns back on itself) has no bisector: along its edge.
    inward = np.where(norm > 1e-12, inward / np.maximum(norm, 1e-300), outgoing)
    opened = vertices.copy()
    opened[shared] -= step * inward
    return opened
