"""Parts as rings: what the joins, the chain walk and refinement work on.

A *part* is a list of closed (n, 2) float rings, its outer ring first (counter-clockwise
as a split gives it) and then its holes. The stages after the rounds measure, join, slide
and re-cut parts through the compiled core, which takes rings; here are the few questions
they ask of a list of parts (which one holds a point, how large each is, how far points
lie from segments), answered by the core as GEOS would answer them for the polygons
(``cpp/parts.cpp``), and the polygons themselves, built once for the result.
"""

from __future__ import annotations

from itertools import accumulate

import numpy as np
import shapely
from shapely.geometry import Polygon

from .. import _core
from ..metrics import EXACT_HULL_VERTICES, ring_arrays

__all__ = ["Part", "of_polygon", "to_polygons", "part_index", "cut_owners", "part_areas",
           "part_depths", "segment_distances", "ring_segments"]

Part = list  # of closed (n, 2) float rings: the outer one first, then the holes


def of_polygon(polygon: Polygon) -> Part:
    """The rings of `polygon` as they are (outer first).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> [ring.shape for ring in of_polygon(box(0, 0, 1, 1))]
    [(5, 2)]
    """
    coords, offsets = ring_arrays(polygon)
    return [coords[a:b] for a, b in zip(offsets[:-1], offsets[1:], strict=True)]


def to_polygons(parts: list[Part]) -> list[Polygon]:
    """The polygons of `parts`, in that order (one call of shapely for all).

    Examples
    --------
    >>> square = np.array([(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)], dtype=float)
    >>> [p.area for p in to_polygons([[square], [square * 2]])]
    [1.0, 4.0]
    """
    if not parts:
        return []
    xy, ring_start, part_start = _flat(parts)
    return list(shapely.from_ragged_array(shapely.GeometryType.POLYGON, xy,
                                          (ring_start, part_start)))


def part_index(parts: list[Part | None], points: np.ndarray) -> np.ndarray:
    """Index of the part whose interior holds each point, -1 where none does (a point on
    a part's boundary is in none; a None part holds nothing), as
    :func:`shapely.contains_xy` decides.

    Examples
    --------
    >>> square = np.array([(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)], dtype=float)
    >>> part_index([[square], [square + (1, 0)]], np.array([(1.5, 0.5), (1.0, 0.5)])).tolist()
    [1, -1]
    """
    points = np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
    live = [i for i, part in enumerate(parts) if part is not None]
    if not live or not len(points):
        return np.full(len(points), -1, dtype=np.int64)
    found = _core.locate_in_parts(*_flat([parts[i] for i in live]), points)
    return np.where(found >= 0, np.asarray(live)[found], -1)


def cut_owners(parts: list[Part], segments: np.ndarray, offset: float) -> np.ndarray:
    """(K, 2) int: the part on either side of each cut of `segments` (K, 2, 2), found
    at two points `offset` either side of its midpoint along its normal (as
    :func:`part_index` finds them; -1 where no part holds one).

    Examples
    --------
    >>> square = np.array([(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)], dtype=float)
    >>> cut = np.array([[[1.0, 0.0], [1.0, 1.0]]])
    >>> cut_owners([[square], [square + (1, 0)]], cut, 1e-6).tolist()
    [[0, 1]]
    """
    segments = np.ascontiguousarray(segments, dtype=float).reshape(-1, 2, 2)
    if not parts:
        return np.full((len(segments), 2), -1, dtype=np.int64)
    return _core.cut_owners(*_flat(parts), segments, float(offset))


def part_areas(parts: list[Part]) -> np.ndarray:
    """(P,) float: each part's area, as GEOS measures the polygon's.

    Examples
    --------
    >>> square = np.array([(0, 0), (2, 0), (2, 2), (0, 2), (0, 0)], dtype=float)
    >>> part_areas([[square, (square[::-1] + 1) / 2]]).tolist()  # a hole of 1 in 4
    [3.0]
    """
    if not parts:
        return np.empty(0)
    return _core.part_areas(*_flat(parts))


def part_depths(parts: list[Part], spacing: float) -> np.ndarray:
    """(P,) float: each part's depth concavity sampled at `spacing`, as
    :func:`convexdecomp.metrics.depth_concavity` measures the polygon's.

    Examples
    --------
    >>> u = np.array([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3),
    ...               (0, 0)], dtype=float)
    >>> part_depths([[u]], 0.01).tolist()
    [1.0]
    """
    if not parts:
        return np.empty(0)
    xy, ring_start, part_start = _flat(parts)
    depths, _, _ = _core.face_depths(xy, np.arange(len(xy), dtype=np.int64), ring_start,
                                     part_start, float(spacing), EXACT_HULL_VERTICES)
    return depths


def segment_distances(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """(N,) float: the distance from each point to the nearest of `segments` (K, 2, 2),
    as :func:`shapely.distance` to their lines gives it (infinity for no segments).

    Examples
    --------
    >>> segment_distances(np.array([(0.5, 2.0), (3.0, 0.0)]),
    ...                   np.array([[[0.0, 0.0], [1.0, 0.0]]])).tolist()
    [2.0, 2.0]
    """
    return _core.segment_distances(np.ascontiguousarray(points, dtype=float).reshape(-1, 2),
                                   np.ascontiguousarray(segments, dtype=float))


def ring_segments(ring: np.ndarray) -> np.ndarray:
    """(n - 1, 2, 2): the edges of the closed `ring`."""
    return np.stack([ring[:-1], ring[1:]], axis=1)


def _flat(parts: list[Part]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rings of `parts` as the core takes them: xy (n, 2), the rings' starts and
    the parts' starts (into the rings)."""
    rings = [ring for part in parts for ring in part]
    ring_start = np.array([0, *accumulate(map(len, rings))], dtype=np.int64)
    part_start = np.array([0, *accumulate(map(len, parts))], dtype=np.int64)
    return np.concatenate(rings), ring_start, part_start


def _unflat(xy: np.ndarray, ring_start: np.ndarray, part_start: np.ndarray) -> list[Part]:
    """The parts of flat rings as the core gives them back (:func:`_flat`'s inverse)."""
    starts = ring_start.tolist()
    rings = [xy[a:b] for a, b in zip(starts[:-1], starts[1:], strict=True)]
    bounds = part_start.tolist()
    return [rings[a:b] for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
