"""Fewer corners for a hull, conservatively: a convex hull of at most a given number of
corners that contains it (collision stays on the safe side)."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError

__all__ = ["simplify_hull"]


def simplify_hull(hull, max_vertices: int):
    """A convex hull of at most `max_vertices` corners that contains `hull`.

    Support planes of the hull along its largest facets' normals (and the six axis
    directions, so the result is bounded) are intersected; the most facets whose
    intersection has few enough corners are kept. Every plane touches the hull and has
    it on its inner side, so the result contains the hull: collision stays conservative.

    Examples
    --------
    >>> import trimesh
    >>> ball = trimesh.creation.icosphere(subdivisions=2)
    >>> small = simplify_hull(ball, 16)
    >>> len(small.vertices) <= 16, bool(small.contains(ball.vertices * 0.999).all())
    (True, True)
    """
    import trimesh
    from scipy.spatial import ConvexHull, HalfspaceIntersection

    if max_vertices < 8:
        raise ParameterError(f"max_vertices must be at least 8 (a box), got {max_vertices}")
    if len(hull.vertices) <= max_vertices:
        return hull
    vertices = np.asarray(hull.vertices)
    centre = vertices.mean(axis=0)
    normals = np.asarray(hull.face_normals)
    areas = np.asarray(hull.area_faces)
    # A sliver triangle has no normal (trimesh gives it zeros): its "plane" would be
    # 0 <= 0, which every point lies on, and qhull refuses the whole intersection.
    real = np.linalg.norm(normals, axis=1) > 0.5
    normals, areas = normals[real], areas[real]
    # One normal per plane of the hull (coplanar triangles share theirs), largest first.
    keys = np.round(normals, 6)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    plane_area = np.bincount(inverse.ravel(), weights=areas)
    order = np.argsort(-plane_area, kind="stable")
    candidates = normals[first[order]]
    box = np.vstack([np.eye(3), -np.eye(3)])

    def polytope(count):
        n = np.vstack([box, candidates[:count]])
        offsets = (vertices @ n.T).max(axis=0)
        halfspaces = np.column_stack([n, -offsets])
        points = HalfspaceIntersection(halfspaces, centre).intersections
        # Several planes through one corner give near-copies of it: keep one, or the
        # hull gets sliver faces that are not convex to rounding.
        step = 1e-6 * float(np.ptp(vertices, axis=0).max())
        _, keep = np.unique(np.round(points / step), axis=0, return_index=True)
        points = points[np.sort(keep)]
        corners = points[ConvexHull(points).vertices]
        return trimesh.convex.convex_hull(corners)

    best = polytope(0)
    low, high = 0, len(candidates)
    while low < high:  # the most planes with at most max_vertices corners
        mid = (low + high + 1) // 2
        trial = polytope(mid)
        if len(trial.vertices) <= max_vertices:
            best, low = trial, mid
        else:
            high = mid - 1
    return best
