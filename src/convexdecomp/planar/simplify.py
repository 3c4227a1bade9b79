"""Boundary detail far below epsilon, removed before the engine sees it.

A vertex that lies within a small fraction of epsilon of the line through its neighbours
cannot change which parts are within epsilon, but every vertex costs the sweeps, the
depth measurements and the candidate chords their share of time and memory. A detailed
GIS boundary (200,000 vertices) becomes a few hundred, so the work follows epsilon rather
than the input's resolution. Shapely's topology-preserving Douglas-Peucker does the
simplification (rings never cross, holes stay); here is only the rule for the tolerance
and the exact deviation, which is reported.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from ..io.readers import as_polygonal

__all__ = ["EPSILON_FRACTION", "simplify_within", "boundary_deviation"]

#: Simplification tolerance as a fraction of epsilon (absolute): 1 % moves no boundary by
#: more than a hundredth of what a part may be concave.
EPSILON_FRACTION = 0.01


def simplify_within(shape: Polygon | MultiPolygon, tolerance: float
                    ) -> tuple[Polygon | MultiPolygon, float]:
    """The shape with the vertices removed that lie within `tolerance` of its boundary
    without them, and the largest distance between the two boundaries (Hausdorff).

    Examples
    --------
    >>> t = np.linspace(0, 2 * np.pi, 10_000, endpoint=False)
    >>> disk = Polygon(np.column_stack([np.cos(t), np.sin(t)]))
    >>> simple, deviation = simplify_within(disk, 0.001)
    >>> len(simple.exterior.coords) < 200, bool(deviation <= 0.001)
    (True, True)
    """
    if tolerance <= 0:
        return shape, 0.0
    simple = shape.simplify(tolerance, preserve_topology=True)
    if shapely.get_num_coordinates(simple) == shapely.get_num_coordinates(shape):
        return shape, 0.0
    simple = as_polygonal(simple)
    return simple, boundary_deviation(shape, simple)


def boundary_deviation(original: Polygon | MultiPolygon,
                       simple: Polygon | MultiPolygon) -> float:
    """Hausdorff distance between a shape's boundary and its Douglas-Peucker simplification.

    Douglas-Peucker keeps a subset of each ring's vertices, in order, so each dropped
    vertex has one simplified edge standing for it, and the distance between a chain and
    the edge joining its ends is the largest distance of the chain's vertices from the
    edge: one vectorised pass, where a general Hausdorff distance is quadratic. If the
    rings do not correspond that way (a repair changed them), GEOS measures it.

    Examples
    --------
    >>> square = Polygon([(0, 0), (1, 0), (1, 0.5), (1.01, 0.6), (1, 1), (0, 1)])
    >>> round(boundary_deviation(square, Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])), 6)
    0.01
    """
    rings_a, rings_b = _rings(original), _rings(simple)
    if len(rings_a) == len(rings_b):
        distances = [_chain_deviation(a, b) for a, b in zip(rings_a, rings_b, strict=True)]
        if all(d is not None for d in distances):
            return float(max(distances, default=0.0))
    return float(shapely.hausdorff_distance(original.boundary, simple.boundary))


def _rings(shape) -> list[np.ndarray]:
    return [shapely.get_coordinates(ring)[:-1] for polygon in shapely.get_parts(shape)
            for ring in (polygon.exterior, *polygon.interiors)]


def _chain_deviation(ring: np.ndarray, kept_xy: np.ndarray) -> float | None:
    """Largest distance of `ring`'s vertices from the edges of `kept_xy`, a subsequence of
    its vertices (None if it is not one)."""
    n = len(ring)
    key = ring[:, 0] + 1j * ring[:, 1]
    order = np.argsort(key)
    wanted = kept_xy[:, 0] + 1j * kept_xy[:, 1]
    slot = np.clip(np.searchsorted(key[order], wanted), 0, n - 1)
    kept = order[slot]
    if len(kept) < 3 or not np.array_equal(key[kept], wanted):
        return None
    start = kept[0]
    kept = (kept - start) % n  # the ring read from the first kept vertex
    if not (np.diff(kept) > 0).all():
        return None
    ring = np.roll(ring, -start, axis=0)
    edge = np.searchsorted(kept, np.arange(n), side="right") - 1  # kept vertex before each
    a = ring[kept[edge]]
    b = ring[np.append(kept[1:], 0)[edge]]
    ab, ap = b - a, ring - a
    t = np.clip(np.einsum("ij,ij->i", ap, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab),
                                                            1e-300), 0.0, 1.0)
    return float(np.linalg.norm(ap - t[:, None] * ab, axis=1).max())
