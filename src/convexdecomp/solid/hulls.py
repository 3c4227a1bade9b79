"""Convex hulls of the parts, from the input's own geometry (DESIGN.md section 2).

A mesh part's hull is built from the mesh's vertices and surface samples that fall in the
part's cells, plus the mesh's exact cross-section by each cut's plane near that cut, so the
hulls of two neighbouring parts meet on the cut plane and every surface sample lies in
some hull. Grid parts use their cells' corners, point-set parts their points.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError, cKDTree

from ..arrays import cross3, groups, hull_arrays, ranges, referenced
from ..cells.graph import cell_corners
from ..threads import thread_map

__all__ = ["mesh_part_hulls", "point_part_hulls", "cell_part_hulls", "cell_lookup", "hull_mesh",
           "TrianglesByCell"]


def cell_lookup(grid_index: np.ndarray, shape, origin, cell_size, points,
                index: np.ndarray | None = None) -> np.ndarray:
    """Cell id (row of `grid_index`) holding each point, -1 outside every cell (`index`:
    the points' grid indices, when they are known already)."""
    ids = np.full(shape, -1, dtype=np.int64)
    ids[tuple(grid_index.T)] = np.arange(len(grid_index))
    if index is None:
        index = np.floor((np.asarray(points) - origin) / cell_size).astype(np.int64)
    inside = ((index >= 0) & (index < np.asarray(shape))).all(axis=1)
    found = np.full(len(index), -1, dtype=np.int64)
    found[inside] = ids[tuple(index[inside].T)]
    return found


def mesh_part_hulls(mesh, samples, sample_cell, part_of, cuts, graph, with_points=False,
                    near_cut=None):
    """One trimesh hull per part, from mesh points in it and its cuts' cross-sections
    (with `with_points`, also each part's points: those its hull was built from and the
    centres of its inner cells that touch another part, and for each point whether it is
    the part's own: in its cells or on its cuts, not borrowed from a neighbour's rim).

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
    graph : CellGraph
        The cells (a grid): centres for parts without enough mesh points and for
        locating sections, face-adjacency edges.
    near_cut : TrianglesByCell, optional
        The mesh's triangles by cell on `graph` (made here if not given; a caller that
        builds the hulls again on the same mesh and lattice passes one, as it costs a
        pass over every triangle).
    """
    import trimesh

    cell_points, cell_size, edges = graph.points, graph.cell_size, graph.edges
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
    borrowed = [np.zeros(len(points[0]), dtype=bool), np.ones(len(which), dtype=bool)]
    near_cut = TrianglesByCell(mesh, graph) if near_cut is None else near_cut
    total = np.bincount(np.concatenate([a, b]), minlength=len(cell_points))
    interior = total == 2 * graph.dim  # no face on the outside
    for cut in cuts:
        faces = 0.5 * (cell_points[cut.edges[:, 0]] + cell_points[cut.edges[:, 1]])
        # Where the cut runs inside the solid, away from the surface (between earlier
        # cuts), its section has no mesh points: its faces between interior cells,
        # moved onto its plane, stand for it there.
        deep = interior[cut.edges[:, 0]] & interior[cut.edges[:, 1]]
        on_plane = faces[deep] - np.outer(faces[deep] @ cut.normal - cut.offset, cut.normal)
        for side in (0, 1):
            points.append(on_plane)
            owner.append(part_of[cut.edges[deep, side]])
            borrowed.append(np.zeros(len(on_plane), dtype=bool))
        section = _section_points(mesh, cut, near_cut(cut.edges))
        if not len(section):
            continue
        dist, near = cKDTree(faces).query(section)
        close = dist <= 1.5 * cell_size
        for side in (0, 1):  # the section belongs to the parts on both sides
            points.append(section[close])
            owner.append(part_of[cut.edges[near[close], side]])
            borrowed.append(np.zeros(int(close.sum()), dtype=bool))
    points, owner = np.concatenate(points), np.concatenate(owner)
    borrowed = np.concatenate(borrowed)
    if with_points:
        # The part's cells that stand for it where it meets another part: those with a
        # face on another part and none on the outside (a surface cell's centre may lie
        # outside the mesh; there the mesh samples stand for the part).
        inner = part_of[a] == part_of[b]
        same = np.bincount(np.concatenate([a[inner], b[inner]]), minlength=len(cell_points))
        rim_cells = interior & (same < total)
    def part_hull(part: tuple[np.ndarray, np.ndarray]):
        mine, cells = part
        hull = hull_mesh(points[mine])
        if hull is None:  # too few mesh points: use the part's cell corners
            hull = hull_mesh(cell_corners(cell_points[cells], cell_size))
        return hull if hull is not None else trimesh.Trimesh()

    parts = list(zip(groups(owner, n_parts), groups(part_of, n_parts), strict=True))
    hulls = thread_map(part_hull, parts)  # Qhull per part, on the worker threads
    part_points, part_own = [], []
    for mine, cells in parts:
        if with_points:
            inner = cell_points[cells[rim_cells[cells]]]
            part_points.append(np.concatenate([points[mine], inner]))
            part_own.append(np.concatenate([~borrowed[mine], np.zeros(len(inner), bool)]))
    return (hulls, part_points, part_own) if with_points else hulls


def point_part_hulls(points: np.ndarray, part_of: np.ndarray) -> list:
    """One hull per part of a point set or a grid's cell corners: in 3D a watertight
    trimesh (what every 3D export takes), in other dimensions a scipy ConvexHull."""
    parts = groups(part_of, int(part_of.max()) + 1)
    if points.shape[1] != 3:
        return [_hull(points[mine]) for mine in parts]
    import trimesh

    meshes = [hull_mesh(points[mine]) for mine in parts]
    return [m if m is not None else trimesh.Trimesh() for m in meshes]


def cell_part_hulls(centres: np.ndarray, part_of: np.ndarray, cell_size: float) -> list:
    """One hull per part of a grid: the hull of its cells (cubes of side `cell_size`).

    hull(cubes) = hull(centres) + cube, so only the corners of the cells at the
    centres' hull vertices are needed, not every cell's 2^n corners.
    """
    corners, owner = [], []
    for part, cells in enumerate(groups(part_of, int(part_of.max()) + 1)):
        centres_of = centres[cells]
        hull = _hull(centres_of)
        if hull is not None:
            centres_of = centres_of[hull.vertices]
        corners.append(cell_corners(centres_of, cell_size))
        owner.append(np.full(len(corners[-1]), part))
    return point_part_hulls(np.concatenate(corners), np.concatenate(owner))


#: Triangles per block when indexing them (bounded temporaries on millions of them).
TRIANGLE_BLOCK = 1 << 18


class TrianglesByCell:
    """The triangles that can reach within 1.5 cells of a cut's faces, found through the
    cells their centres lie in (a spatial index on the lattice): on a fine mesh each cut
    looks at its own neighbourhood, not at every triangle. Triangles larger than a cell
    are always included (on a coarse mesh: all of them)."""

    def __init__(self, mesh, graph):
        h = graph.cell_size
        vertices, faces = np.asarray(mesh.vertices), np.asarray(mesh.faces)
        centre = np.empty((len(faces), 3))
        reach_sq = np.empty(len(faces))
        for start in range(0, len(faces), TRIANGLE_BLOCK):
            block = slice(start, start + TRIANGLE_BLOCK)
            corners = [vertices[faces[block, k]] for k in range(3)]
            mid = (corners[0] + corners[1] + corners[2]) / 3.0
            centre[block] = mid
            reach_sq[block] = np.maximum.reduce([np.einsum("ij,ij->i", p - mid, p - mid)
                                                 for p in corners])
        cell = np.floor((centre - graph.corner) / h).astype(np.int64)
        shape = np.asarray(graph.grid_shape)
        small = (reach_sq <= h * h) & ((cell >= 0) & (cell < shape)).all(axis=1)
        key = np.ravel_multi_index(tuple(cell[small].T), tuple(shape))
        order = np.argsort(key, kind="stable")
        self.key, self.small = key[order], np.nonzero(small)[0][order]
        self.large = np.nonzero(~small)[0]
        self.grid_index, self.shape = graph.grid_index, shape
        # centre within 1.5 h + h of a face centre (half a cell from its cells): 3 cells.
        self.reach_cells = 3

    def __call__(self, cut_edges: np.ndarray) -> np.ndarray:
        from scipy import ndimage

        cells = self.grid_index[np.unique(cut_edges)]
        m = self.reach_cells
        low = np.maximum(cells.min(axis=0) - m, 0)
        high = np.minimum(cells.max(axis=0) + m + 1, self.shape)
        box = np.zeros(tuple(high - low), dtype=bool)
        box[tuple((cells - low).T)] = True
        box = ndimage.binary_dilation(box, np.ones((3, 3, 3), bool), iterations=m)
        keys = np.ravel_multi_index(tuple((np.argwhere(box) + low).T), tuple(self.shape))
        _, which = ranges(np.searchsorted(self.key, keys, side="left"),
                          np.searchsorted(self.key, keys, side="right"))
        return np.concatenate([self.small[which], self.large])


def _section_points(mesh, cut, faces: np.ndarray) -> np.ndarray:
    """Points of the mesh's cross-section by the cut's plane (segment ends) through
    the triangles `faces`."""
    import trimesh

    if not len(faces):
        return np.empty((0, 3))
    # A mesh of these triangles alone: the plane test then touches their vertices only.
    # Their vertices by a mark per mesh vertex (as np.unique would give them, sorted,
    # without sorting three indices per triangle for every cut).
    piece = trimesh.Trimesh(*referenced(np.asarray(mesh.vertices),
                                        np.asarray(mesh.faces)[faces]), process=False)
    try:
        segments = trimesh.intersections.mesh_plane(
            piece, cut.normal, cut.normal * cut.offset)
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


def hull_mesh(points: np.ndarray):
    """The convex hull as a watertight trimesh (outward faces), or None."""
    import trimesh

    hull = _hull(points)
    if hull is None:
        return None
    vertices, faces = hull_arrays(hull)
    # Qhull's triangles come in either winding; its facet equations point outwards, so
    # each triangle is turned to agree with its facet's normal (trimesh's fix_normals
    # would walk the face graph for the same answer, far slower on big hulls).
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    inward = np.einsum("ij,ij->i", cross3(b - a, c - a), hull.equations[:, :3]) < 0
    faces[inward] = faces[inward][:, ::-1]
    return trimesh.Trimesh(vertices, faces, process=True)

