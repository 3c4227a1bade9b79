"""How well a set of convex hulls stands in for a mesh, whoever made the hulls.

:func:`collision_hausdorff` is the two-sided, collision-aware Hausdorff distance between a
mesh and the union of hulls: how far the union's surface sticks out of the solid
(*protrusion*: a robot hits air) and how far the mesh's surface lies outside every hull
(*uncovered*: a robot passes through the object). A hull surface point inside another hull
is not on the union's surface and does not count. The inside of the mesh is decided by the
generalised winding number (> 1/2), which stays meaningful for meshes with holes.
"""

from __future__ import annotations

import numpy as np

__all__ = ["collision_hausdorff", "winding_number", "points_in_hulls"]

#: Hull-surface points closer than this fraction of the longest side to the mesh
#: surface count as touching it; only the others need the (costly) winding number.
_NEAR = 1e-3


def collision_hausdorff(mesh, hulls, *, samples: int = 20_000, seed: int = 0) -> dict:
    """Protrusion, uncovered and their maximum, in CoACD's units (longest side = 2).

    Parameters
    ----------
    mesh : trimesh.Trimesh
    hulls : list of trimesh.Trimesh
        Convex hulls in the mesh's frame.
    samples : int
        Points drawn on the mesh surface and, in all, on the hulls' surfaces.

    Examples
    --------
    >>> import trimesh
    >>> box = trimesh.creation.box((2.0, 1.0, 1.0))
    >>> halves = [trimesh.creation.box((1.0, 1.0, 1.0)).apply_translation((x, 0, 0))
    ...           for x in (-0.5, 0.5)]
    >>> m = collision_hausdorff(box, halves, samples=2000)
    >>> round(m["hausdorff"], 6)
    0.0
    >>> m = collision_hausdorff(box, halves[:1], samples=2000)  # half the box uncovered
    >>> round(m["uncovered"], 3), round(m["protrusion"], 3)
    (1.0, 0.0)
    """
    import trimesh

    scale = 2.0 / float(np.ptp(mesh.vertices, axis=0).max())
    hulls = [h for h in hulls if len(h.faces)]
    rng = np.random.default_rng(seed)
    surface, _ = trimesh.sample.sample_surface(mesh, samples, seed=rng)
    surface = np.concatenate([surface, mesh.vertices])
    if not hulls:
        return {"protrusion": 0.0, "uncovered": float("inf"), "hausdorff": float("inf")}
    union = trimesh.util.concatenate(hulls)
    # Uncovered: mesh points in no hull, by their distance to the hulls' surfaces.
    outside = ~points_in_hulls(surface, hulls, tolerance=1e-9 / scale)
    uncovered = 0.0
    if outside.any():
        uncovered = float(_distance(union, surface[outside]).max())
    # Protrusion: points of the union's surface outside the solid, by their distance to
    # the mesh surface.
    areas = np.array([h.area for h in hulls])
    per_hull = np.maximum(1, np.round(samples * areas / areas.sum())).astype(int)
    protrusion = 0.0
    for i, (hull, count) in enumerate(zip(hulls, per_hull, strict=True)):
        points, _ = trimesh.sample.sample_surface(hull, int(count), seed=rng)
        points = np.concatenate([points, hull.vertices])
        others = [h for j, h in enumerate(hulls) if j != i]
        if others:
            points = points[~points_in_hulls(points, others, tolerance=-1e-9 / scale)]
        if not len(points):
            continue
        dist = _distance(mesh, points)
        far = dist > _NEAR * 2.0 / scale
        if far.any():
            out = winding_number(mesh, points[far]) < 0.5
            if out.any():
                protrusion = max(protrusion, float(dist[far][out].max()))
    return {"protrusion": protrusion * scale, "uncovered": uncovered * scale,
            "hausdorff": max(protrusion, uncovered) * scale}


def points_in_hulls(points: np.ndarray, hulls, tolerance: float = 0.0) -> np.ndarray:
    """(P,) bool: the point lies in at least one hull (within `tolerance`; a negative
    tolerance means strictly inside)."""
    inside = np.zeros(len(points), dtype=bool)
    for hull in hulls:
        normals = hull.face_normals
        offsets = -(normals * hull.triangles[:, 0]).sum(axis=1)
        low, high = hull.bounds
        box = ((points >= low - abs(tolerance)) & (points <= high + abs(tolerance))).all(axis=1)
        candidates = np.nonzero(box & ~inside)[0]
        # In blocks of about a million point-face products (a hull of thousands of
        # faces against thousands of points would otherwise take a large array).
        step = max(1, 1_000_000 // max(len(normals), 1))
        for start in range(0, len(candidates), step):
            block = candidates[start:start + step]
            inside[block] = ((points[block] @ normals.T + offsets) <= tolerance).all(axis=1)
    return inside


def winding_number(mesh, points: np.ndarray) -> np.ndarray:
    """Generalised winding number of `mesh` at each point (1 inside a closed outward
    surface, 0 outside): the exact sum of its triangles' solid angles (libigl).

    Examples
    --------
    >>> import trimesh
    >>> winding_number(trimesh.creation.box(), np.array([[0.0, 0, 0], [2, 0, 0]])).round(6)
    array([1., 0.])
    """
    import igl

    if not len(points):
        return np.zeros(0)
    return np.asarray(igl.winding_number(*_arrays(mesh), np.asarray(points, dtype=float)))


def _distance(mesh, points: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest point of `mesh`'s triangles (libigl)."""
    import igl

    squared, _, _ = igl.point_mesh_squared_distance(np.asarray(points, dtype=float),
                                                    *_arrays(mesh))
    return np.sqrt(np.maximum(np.asarray(squared), 0.0))


def _arrays(mesh) -> tuple[np.ndarray, np.ndarray]:
    return (np.ascontiguousarray(mesh.vertices, dtype=float),
            np.ascontiguousarray(mesh.faces, dtype=np.int64))
