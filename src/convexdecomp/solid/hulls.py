"""Convex hulls of the parts, from the input's own geometry (DESIGN.md section 2).

A mesh part's hull is built from the mesh's vertices and surface samples that fall in the
part's cells, plus the mesh's exact cross-section by each cut's plane near that cut, so the
hulls of two neighbouring parts meet on the cut plane and every surface sample lies in
some hull. Grid parts use their cells' corners, point-set parts their points.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError, cKDTree

from ..arrays import groups, ranges
from ..cells.graph import cell_corners
from .result import hull_arrays

__all__ = ["mesh_part_hulls", "point_part_hulls", "cell_lookup"]


def cell_lookup(grid_index: np.ndarray, shape, origin, cell_size, points) -> np.ndarray:
    """Cell id (row of `grid_index`) holding each point, -1 outside every cell."""
    ids = np.full(shape, -1, dtype=np.int64)
    ids[tuple(grid_index.T)] = np.arange(len(grid_index))
    index = np.floor((np.asarray(points) - origin) / cell_size).astype(np.int64)
    inside = ((index >= 0) & (index < np.asarray(shape))).all(axis=1)
    found = np.full(len(index), -1, dtype=np.int64)
    found[inside] = ids[tuple(index[inside].T)]
    return found


def mesh_part_hulls(mesh, samples, sample_cell, part_of, cuts, cell_points, cell_size,
                    edges):
    """One trimesh hull per part, from mesh points in it and its cuts' cross-sections.

    Points in a cell that has a face on another part go to that part's hull too: the
    voxel staircase of a cut strays up to a cell from its plane, and the hulls then
    overlap by that much instead of leaving slits in the surface between them.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    samples : (S, 3) float
        Vertices and surface samples; `sample_cell` their cell ids (-1: none).
    part_of : (N,) int
        Part of each cell.
    cuts : list of CellCut
        With global cell ids in `edges`.
    cell_points : (N, 3) float
        Cell centres (for parts without enough mesh points, and for locating sections).
    edges : (E, 2) int
        Face-adjacent cells.
    """
    import trimesh

    n_parts = int(part_of.max()) + 1
    known = sample_cell >= 0
    points = [samples[known]]
    owner = [part_of[sample_cell[known]]]
    a, b = edges[:, 0], edges[:, 1]
    apart = part_of[a] != part_of[b]
    rim_cell = np.concatenate([a[apart], b[apart]])
    rim_part = np.concatenate([part_of[b[apart]], part_of[a[apart]]])
    order = np.argsort(rim_cell, kind="stable")
    rim_cell, rim_part = rim_cell[order], rim_part[order]
    cell = sample_cell[known]
    which, slot = ranges(np.searchsorted(rim_cell, cell, side="left"),
                         np.searchsorted(rim_cell, cell, side="right"))
    points.append(samples[known][which])
    owner.append(rim_part[slot])
    for cut in cuts:
        section = _section_points(mesh, cut)
        if not len(section):
            continue
        faces = 0.5 * (cell_points[cut.edges[:, 0]] + cell_points[cut.edges[:, 1]])
        dist, near = cKDTree(faces).query(section)
        close = dist <= 1.5 * cell_size
        for side in (0, 1):  # the section belongs to the parts on both sides
            points.append(section[close])
            owner.append(part_of[cut.edges[near[close], side]])
    points, owner = np.concatenate(points), np.concatenate(owner)
    hulls = []
    for mine, cells in zip(groups(owner, n_parts), groups(part_of, n_parts), strict=True):
        hull = _hull_mesh(points[mine])
        if hull is None:  # too few mesh points: use the part's cell corners
            hull = _hull_mesh(cell_corners(cell_points[cells], cell_size))
        hulls.append(hull if hull is not None else trimesh.Trimesh())
    return hulls


def point_part_hulls(points: np.ndarray, part_of: np.ndarray) -> list:
    """One hull per part of a point set or a grid's cell corners: in 3D a watertight
    trimesh (what every 3D export takes), in other dimensions a scipy ConvexHull."""
    parts = groups(part_of, int(part_of.max()) + 1)
    if points.shape[1] != 3:
        return [_hull(points[mine]) for mine in parts]
    import trimesh

    meshes = [_hull_mesh(points[mine]) for mine in parts]
    return [m if m is not None else trimesh.Trimesh() for m in meshes]


def _section_points(mesh, cut) -> np.ndarray:
    """Points of the mesh's cross-section by the cut's plane (segment ends)."""
    import trimesh

    try:
        segments = trimesh.intersections.mesh_plane(
            mesh, cut.normal, cut.normal * cut.offset)
    except (ValueError, IndexError):  # the plane misses the mesh
        return np.empty((0, 3))
    return np.asarray(segments, dtype=float).reshape(-1, 3)


def _hull(points: np.ndarray):
    """scipy ConvexHull of the points, or None when they span no volume."""
    if len(points) <= points.shape[1]:
        return None
    try:
        return ConvexHull(points)
    except QhullError:
        return None


def _hull_mesh(points: np.ndarray):
    """The convex hull as a watertight trimesh (outward faces), or None."""
    import trimesh

    hull = _hull(points)
    if hull is None:
        return None
    mesh = trimesh.Trimesh(*hull_arrays(hull), process=True)
    trimesh.repair.fix_normals(mesh)
    return mesh

