"""Planar geometry around the chosen cuts: splitting a polygon along chords, and which
part holds a point (DESIGN.md section 2, planar backend, step 5)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import shapely
from shapely.geometry import Polygon

from .. import _core
from .._core import NearestPoints
from ..metrics import EXACT_HULL_VERTICES, ring_arrays

__all__ = ["Faces", "face_depths", "split_polygon", "split_with_depths", "split_in_two",
           "snap_to_vertices", "snap_points"]

# Chords are extended by this fraction of the shape's size before noding, so that end
# points computed in floating point reach across the boundary they lie on.
_EXTEND = 1e-9
# Chord ends closer than this fraction of the shape's size to a vertex are that vertex.
_SNAP = 1e-7


def split_polygon(polygon: Polygon, segments: np.ndarray, scale: float,
                  extend: float = 0.0) -> list[Polygon]:
    """Split `polygon` along chords; returns the faces (parts), largest first, each with
    its outer ring counter-clockwise and its holes clockwise.

    The compiled core (``cpp/arrangement.cpp``) nodes the rings and the chords and walks
    the faces of the graph; shapely only builds the returned polygons.

    Parameters
    ----------
    polygon : shapely.Polygon
    segments : (K, 2, 2) float
        Chords whose end points lie on the boundary or on another chord.
    scale : float
        Size of the shape (R), to set the snapping and extension tolerances.
    extend : float
        Extend chord ends (other than those at a vertex) by this much more: chords of a
        slit polygon end on the slit's wall, this far from the chord it was cut along.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> halves = split_polygon(box(0, 0, 2, 1), np.array([[[1, 0], [1, 1]]]), 1.0)
    >>> [p.area for p in halves], [p.exterior.is_ccw for p in halves]
    ([1.0, 1.0], [True, True])
    """
    if len(segments) == 0:
        return [polygon]
    return _polygons(_faces(polygon, segments, scale, extend))


class Faces(NamedTuple):
    """The faces of a split as the core gives them (``cpp/arrangement.hpp``): the graph's
    nodes (N, 2), every ring's nodes (closed), the rings' starts and the faces' starts
    (each face's outer ring first, counter-clockwise; of an unsplit polygon, its rings as
    they are)."""

    xy: np.ndarray
    ring_node: np.ndarray
    ring_start: np.ndarray
    face_start: np.ndarray

    def outer_ring(self, face: int) -> np.ndarray:
        """(n, 2) float: the closed outer ring of `face`."""
        r = self.face_start[face]
        return self.xy[self.ring_node[self.ring_start[r]:self.ring_start[r + 1]]]

    def holes(self, face: int) -> int:
        """How many holes `face` has."""
        return int(self.face_start[face + 1] - self.face_start[face] - 1)

    def parts(self) -> list[list[np.ndarray]]:
        """Every face as its rings (:mod:`convexdecomp.planar.parts`), in order."""
        rings = [self.xy[self.ring_node[a:b]]
                 for a, b in zip(self.ring_start[:-1], self.ring_start[1:], strict=True)]
        return [rings[a:b] for a, b in zip(self.face_start[:-1], self.face_start[1:],
                                           strict=True)]

    def polygons(self, faces=None) -> list[Polygon]:
        """The polygons of `faces` (indices; all by default), in that order."""
        if faces is None:
            return _polygons(self)
        faces = np.asarray(faces, dtype=np.int64)
        if len(faces) == 0:
            return []
        first, last = self.face_start[faces], self.face_start[faces + 1]
        rings = np.concatenate([np.arange(a, b) for a, b in zip(first, last, strict=True)])
        starts, ends = self.ring_start[rings], self.ring_start[rings + 1]
        nodes = np.concatenate([self.ring_node[a:b] for a, b in zip(starts, ends, strict=True)])
        ring_start = np.concatenate([[0], np.cumsum(ends - starts)])
        face_start = np.concatenate([[0], np.cumsum(last - first)])
        return _polygons(Faces(self.xy, nodes, ring_start, face_start))


def face_depths(polygon: Polygon, segments: np.ndarray, scale: float, spacing: float,
                extend: float = 0.0):
    """The faces that `segments` split `polygon` into, as :class:`Faces` (no polygon
    built), with each face's depth concavity, deepest boundary point and hull normal,
    as :func:`convexdecomp.metrics.depth_concavity` gives them (measured by the core on
    the faces' own rings).

    Returns
    -------
    faces : Faces
    depths : (F,) float
    points, normals : (F, 2) float
        NaN where a face's hull has no area (its depth is 0).

    Examples
    --------
    >>> from shapely.geometry import Polygon
    >>> u = Polygon([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)])
    >>> faces, depths, _, _ = face_depths(u, np.array([[[1, 1], [1, 0]]]), 3.0, 0.01)
    >>> len(faces.face_start) - 1, depths.round(3).tolist()  # an L and the left post
    (2, [0.894, 0.0])
    """
    if len(segments) == 0:  # the polygon as it is, one face
        coords, offsets = ring_arrays(polygon)
        faces = Faces(coords, np.arange(len(coords)), offsets, np.array([0, len(offsets) - 1]))
    else:
        faces = _faces(polygon, segments, scale, extend)
    depths, points, normals = _core.face_depths(*faces, float(spacing), EXACT_HULL_VERTICES)
    return faces, depths, points, normals


def split_with_depths(polygon: Polygon, segments: np.ndarray, scale: float, spacing: float,
                      extend: float = 0.0):
    """:func:`face_depths` with the faces built as polygons (`polygon` itself where
    there are no segments): (parts, depths, points, normals).

    Examples
    --------
    >>> from shapely.geometry import Polygon
    >>> u = Polygon([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)])
    >>> parts, depths, points, normals = split_with_depths(
    ...     u, np.array([[[1, 1], [1, 0]]]), 3.0, 0.01)  # the left post cut off
    >>> [p.area for p in parts], depths.round(3).tolist()  # an L is left, 2 / sqrt(5) deep
    ([4.0, 3.0], [0.894, 0.0])
    """
    faces, depths, points, normals = face_depths(polygon, segments, scale, spacing, extend)
    parts = [polygon] if len(segments) == 0 else faces.polygons()
    return parts, depths, points, normals


def split_in_two(ring: np.ndarray, a: np.ndarray, b: np.ndarray, scale: float, tol: float,
                 spacing: float) -> tuple[tuple[list, list], list[float]] | None:
    """The two pieces (largest first, each as its rings: :mod:`convexdecomp.planar.parts`)
    that the chord a-b cuts the polygon of the closed `ring` (n, 2) into, and their depths
    sampled at `spacing`; None if the chord is shorter than `tol`, leaves the polygon by
    more than `tol`, runs along its boundary (within `tol` at a quarter, half or three
    quarters of its length) or does not cut it in exactly two. The core tests and splits
    (``cpp/recut.cpp``).

    Examples
    --------
    >>> ring = np.array([(0, 0), (2, 0), (2, 1), (0, 1), (0, 0)], dtype=float)
    >>> (left, right), depths = split_in_two(ring, np.array([1.0, 0]), np.array([1.0, 1]),
    ...                                      2.0, 1e-9, 0.01)
    >>> left[0].tolist(), depths  # the left half's outer ring
    ([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0]], [0.0, 0.0])
    >>> split_in_two(ring, np.array([0.0, 0]), np.array([2.0, 0]), 2.0, 1e-9, 0.01) is None
    True
    """
    ring = np.ascontiguousarray(ring, dtype=float)
    found = _core.split_in_two(ring, np.array([0, len(ring)], dtype=np.int64),
                               np.ascontiguousarray(a, dtype=float),
                               np.ascontiguousarray(b, dtype=float), _SNAP * scale,
                               _EXTEND * scale, float(tol), float(spacing), EXACT_HULL_VERTICES)
    if found is None:
        return None
    *faces, depths = found
    first, second = Faces(*faces).parts()
    return (first, second), depths.tolist()


def _faces(polygon: Polygon, segments: np.ndarray, scale: float, extend: float) -> Faces:
    """The faces as the core gives them."""
    # A half-chord ends at a reflex vertex; computed in floating point it may pass a hair
    # beside it and miss both edges there: ends this near a vertex are put on it, and the
    # other ends extended a hair so that they cross the edge they lie on.
    coords, offsets = ring_arrays(polygon)
    chords = np.ascontiguousarray(np.asarray(segments, dtype=float).reshape(-1, 2, 2))
    xy, ring_node, ring_start, face_start, _ = _core.split_faces(
        coords, offsets, chords, _SNAP * scale, _EXTEND * scale + extend)
    return Faces(xy, ring_node, ring_start, face_start)


def _polygons(faces) -> list[Polygon]:
    xy, ring_node, ring_start, face_start = faces
    if len(face_start) < 2:
        return []
    return list(shapely.from_ragged_array(shapely.GeometryType.POLYGON, xy[ring_node],
                                          (ring_start, face_start)))


def snap_to_vertices(segments: np.ndarray, polygon, tolerance: float) -> np.ndarray:
    """Put each end of `segments` (K, 2, 2; changed in place) that lies within
    `tolerance` of a vertex of `polygon` onto that vertex; returns which ends moved,
    (K, 2) bool."""
    return snap_points(segments.reshape(-1, 2), polygon, tolerance).reshape(-1, 2)


def snap_points(points: np.ndarray, polygon, tolerance: float) -> np.ndarray:
    """Put each of `points` (N, 2; changed in place) that lies within `tolerance` of a
    vertex of `polygon` onto that vertex; returns which moved, (N,) bool."""
    corners = shapely.get_coordinates(polygon)
    distance, nearest = NearestPoints(corners).query(points)
    near = distance < tolerance
    points[near] = corners[nearest[near]]
    return near
