"""Planar geometry around the chosen cuts: splitting, locating, paths, crossings.

These answer the backend questions that do not depend on a direction: which part of the
current split holds a point, a path between two points inside one part, and which
candidate chords cross that path (DESIGN.md section 2, planar backend, steps 4-5).
"""

from __future__ import annotations

import numpy as np
import shapely
import shapely.prepared
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree
from shapely.geometry import Polygon

__all__ = ["split_polygon", "part_index", "TriangulatedRegion", "segments_cross", "chord_sides"]

# Chords are extended by this fraction of the shape's size before noding, so that end
# points computed in floating point reach across the boundary they lie on.
_EXTEND = 1e-9
# Chord ends closer than this fraction of the shape's size to a vertex are that vertex.
_SNAP = 1e-7


def split_polygon(polygon: Polygon, segments: np.ndarray, scale: float) -> list[Polygon]:
    """Split `polygon` along chords; returns the faces (parts), largest first.

    Parameters
    ----------
    polygon : shapely.Polygon
    segments : (K, 2, 2) float
        Chords whose end points lie on the boundary.
    scale : float
        Size of the shape (R), to set the extension tolerance.
    """
    if len(segments) == 0:
        return [polygon]
    segments = np.array(segments, dtype=float)
    # A half-chord ends at a reflex vertex; computed in floating point it may pass a
    # hair beside it and miss both edges there. Snap such ends onto the vertex exactly,
    # and extend the other ends a hair so that they cross the edge they lie on.
    corners = shapely.get_coordinates(polygon.boundary)
    dist, nearest = cKDTree(corners).query(segments.reshape(-1, 2))
    snap = (dist < _SNAP * scale).reshape(-1, 2)
    ends = segments.reshape(-1, 2)
    ends[snap.ravel()] = corners[nearest[snap.ravel()]]
    a, b = segments[:, 0], segments[:, 1]
    step = b - a
    length = np.linalg.norm(step, axis=1, keepdims=True)
    unit = step / np.where(length > 0, length, 1.0)
    ext = _EXTEND * scale
    a = a - unit * ext * ~snap[:, :1]
    b = b + unit * ext * ~snap[:, 1:]
    lines = shapely.linestrings(np.stack([a, b], axis=1))
    noded = shapely.union_all(np.concatenate([[polygon.boundary], lines]))
    faces = shapely.get_parts(shapely.polygonize(shapely.get_parts(noded)))
    inside = shapely.contains(polygon, shapely.point_on_surface(faces))
    parts = [shapely.orient_polygons(f) for f in faces[inside]]
    return sorted(parts, key=lambda p: -p.area)


def part_index(parts: list[Polygon], points: np.ndarray) -> np.ndarray:
    """Index of the part containing each point, -1 where none does."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    index = np.full(len(points), -1)
    for i, part in enumerate(parts):
        hit = (index < 0) & shapely.contains_xy(part, points[:, 0], points[:, 1])
        index[hit] = i
    return index


class TriangulatedRegion:
    """A polygon's constrained Delaunay triangulation and its dual graph, for paths.

    A path between two points walks the dual graph (shortest by centroid distance) and
    joins the midpoints of the shared edges: each leg stays inside one triangle, so the
    whole polyline stays inside the polygon.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> region = TriangulatedRegion(box(0, 0, 4, 4).difference(box(1, 1, 3, 3)))
    >>> path = region.paths(np.array([[0.5, 2.0]]), np.array([[3.5, 2.0]]))[0]
    >>> bool(shapely.LineString(path).within(region.polygon.buffer(1e-9)))
    True
    """

    def __init__(self, polygon: Polygon):
        self.polygon = polygon
        self._covered = shapely.prepared.prep(polygon)
        triangles = shapely.get_parts(shapely.constrained_delaunay_triangles(polygon))
        self.triangles = triangles
        corners = shapely.get_coordinates(shapely.get_exterior_ring(triangles))
        corners = corners.reshape(-1, 4, 2)[:, :3]
        self.centroids = corners.mean(axis=1)
        n = len(triangles)
        # Triangles sharing an edge: match edges by their (sorted) rounded end points.
        ends = np.stack([corners, np.roll(corners, -1, axis=1)], axis=2).reshape(-1, 2, 2)
        key = np.round(ends, 9)
        swap = (key[:, 0, 0] > key[:, 1, 0]) | (
            (key[:, 0, 0] == key[:, 1, 0]) & (key[:, 0, 1] > key[:, 1, 1]))
        key[swap] = key[swap][:, ::-1]
        _, inverse = np.unique(key.reshape(-1, 4), axis=0, return_inverse=True)
        order = np.argsort(inverse, kind="stable")
        twin = np.nonzero(inverse[order][1:] == inverse[order][:-1])[0]
        e1, e2 = order[twin], order[twin + 1]
        owner = np.repeat(np.arange(n), 3)
        t1, t2 = owner[e1], owner[e2]
        self._edge_mid = {}
        for a, b, mid in zip(t1.tolist(), t2.tolist(), ends[e1].mean(axis=1), strict=True):
            self._edge_mid[(a, b)] = self._edge_mid[(b, a)] = mid
        weight = np.linalg.norm(self.centroids[t1] - self.centroids[t2], axis=1) + 1e-12
        self._graph = coo_matrix((weight, (t1, t2)), shape=(n, n)).tocsr()

    def _triangle_of(self, points: np.ndarray) -> np.ndarray:
        index = np.full(len(points), -1)
        for i in range(len(points)):
            hit = shapely.intersects_xy(self.triangles, points[i, 0], points[i, 1])
            if hit.any():
                index[i] = int(np.argmax(hit))
        return index

    def paths(self, starts: np.ndarray, ends: np.ndarray) -> list[np.ndarray | None]:
        """One polyline inside the polygon from each start to its end (None if none)."""
        if len(self.triangles) == 0:
            return [None] * len(starts)
        src, dst = self._triangle_of(starts), self._triangle_of(ends)
        sources = np.unique(src[src >= 0])
        result: list[np.ndarray | None] = [None] * len(starts)
        if len(sources) == 0:
            return result
        _, pred = dijkstra(self._graph, directed=False, indices=sources,
                           return_predecessors=True)
        row_of = {s: r for r, s in enumerate(sources.tolist())}
        for k in range(len(starts)):
            s, t = int(src[k]), int(dst[k])
            if s < 0 or t < 0:
                continue
            chain = [t]
            pred_row = pred[row_of[s]]
            while chain[-1] != s and chain[-1] >= 0:
                chain.append(int(pred_row[chain[-1]]))
            if chain[-1] != s:
                continue
            chain.reverse()
            legs = [self._edge_mid[(a, b)] for a, b in zip(chain[:-1], chain[1:], strict=True)]
            result[k] = self._shortened(np.array([starts[k], *legs, ends[k]], dtype=float))
        return result

    def _shortened(self, path: np.ndarray) -> np.ndarray:
        """The path with fewer legs, if a simplified version still lies inside.

        Fewer legs make every later crossing test cheaper; any path inside the polygon is
        as good a row as any other.
        """
        if len(path) <= 3:
            return path
        line = shapely.LineString(path)
        size = line.length
        for fraction in (0.05, 0.01):
            simple = line.simplify(fraction * size, preserve_topology=False)
            if self._covered.covers(simple):
                coords = np.asarray(simple.coords)
                coords[0], coords[-1] = path[0], path[-1]
                return coords
        return path


def segments_cross(paths: list[np.ndarray], segments: np.ndarray) -> np.ndarray:
    """(len(paths), K) bool: segment k properly crosses polyline i.

    Proper crossing (each strictly on both sides of the other's line), for all legs of all
    polylines against all segments at once, in blocks of legs to bound memory.
    """
    out = np.zeros((len(paths), len(segments)), dtype=bool)
    if len(segments) == 0 or not paths:
        return out
    legs_per_path = np.array([len(p) - 1 for p in paths])
    starts = np.concatenate([p[:-1] for p in paths])
    ends = np.concatenate([p[1:] for p in paths])
    owner = np.repeat(np.arange(len(paths)), legs_per_path)
    a, b = segments[None, :, 0], segments[None, :, 1]
    block = max(1, 2_000_000 // len(segments))
    for lo in range(0, len(starts), block):
        p, q = starts[lo : lo + block, None], ends[lo : lo + block, None]
        hit = ((_orient(a, b, p) * _orient(a, b, q) < 0)
               & (_orient(p, q, a) * _orient(p, q, b) < 0))
        who = owner[lo : lo + block]  # legs of one path are contiguous
        first = np.concatenate([[0], np.nonzero(np.diff(who))[0] + 1])
        out[who[first]] |= np.logical_or.reduceat(hit, first, axis=0)
    return out


def chord_sides(segments: np.ndarray, offset: float) -> tuple[np.ndarray, np.ndarray]:
    """Two points just either side of each chord's midpoint, `offset` away."""
    mid = segments.mean(axis=1)
    step = segments[:, 1] - segments[:, 0]
    normal = np.column_stack([-step[:, 1], step[:, 0]])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
    return mid + offset * normal, mid - offset * normal


def _orient(a, b, c):
    return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (
        c[..., 0] - a[..., 0]
    )
