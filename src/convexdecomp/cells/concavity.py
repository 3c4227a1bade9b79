"""How concave a piece of cells is: the largest distance from its convex hull to it.

The measure of the guarantee in 3D and n-D (the one-sided Hausdorff distance from hull to
piece, as CoACD measures), taken on the cell lattice: a distance transform of the piece's
bounding box, and the lattice points inside the hull found one column at a time.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy import ndimage
from scipy.spatial import ConvexHull, QhullError

from ..memory import check_memory
from .graph import CellGraph, cell_corners

__all__ = ["Concavity", "part_concavity"]


class Concavity(NamedTuple):
    """How concave a piece is, and where (input units)."""

    #: Largest distance from a point of the hull to the piece.
    depth: float
    #: The hull point where it is reached, and the normal of the hull facet nearest it.
    point: np.ndarray
    normal: np.ndarray
    #: The bottom of the pocket under that point: the first cell of the piece on the
    #: line from it into the hull along the facet's normal (an L's inner corner, a cup's
    #: floor), where a cut should start; the piece's cell nearest the point if the line
    #: meets none (through a hole). This and `witness` are the corner of their cell that
    #: faces `point`.
    pocket: np.ndarray
    #: The piece's cell nearest that point: where the piece stands off its hull most
    #: (an arm's inner face beside an L's notch, a torus's inner rim).
    witness: np.ndarray
    #: The hull's volume less the piece's (its cells'): how much air the hull holds.
    excess: float = 0.0


def part_concavity(piece: CellGraph) -> Concavity:
    """Concavity of a piece, the deepest point of its hull and of its boundary.

    The concavity is the largest distance from a point of the piece's convex hull to the
    piece (the one-sided Hausdorff distance from hull to piece, as CoACD measures; for a
    narrow notch that is half its width, while the mutex pairs see its depth), measured
    on the cell lattice (a hull lattice point's distance to the nearest
    cell centre, less half a cell), so it is exact to about half a cell.

    Examples
    --------
    >>> u = np.zeros((9, 3, 9), bool); u[:, :, :3] = True; u[:3, :, 3:] = True
    >>> u[6:, :, 3:] = True
    >>> found = part_concavity(CellGraph.from_mask(u))
    >>> float(found.depth), float(found.point[0])  # mid-notch, 1.5 cells from both arms
    (1.5, 4.5)
    >>> found.pocket[[0, 2]].tolist()  # a slot, open in y: the arm's face beside it
    [3.0, 4.5]
    """
    h = piece.cell_size
    dim = piece.dim
    convex = Concavity(0.0, piece.points[0], np.eye(dim)[-1], piece.points[0],
                       piece.points[0])
    if len(piece.points) <= dim:
        return convex
    # The distance transform holds a float and n int32 feature indices per cell.
    check_memory((10.0 + 4 * dim) * float(np.prod(np.asarray(piece.grid_shape, float))),
                 f"the distance transform of a part ({' x '.join(map(str, piece.grid_shape))}"
                 " cells)", "raise epsilon")
    solid = np.zeros(piece.grid_shape, dtype=bool)
    solid[tuple(piece.grid_index.T)] = True
    # Boundary cells (a face on the outside) carry the whole hull.
    rim = ~ndimage.binary_erosion(solid, border_value=0)[tuple(piece.grid_index.T)]
    try:
        hull = ConvexHull(_hull_corners(piece.points[rim], h))
    except QhullError:  # flat: all cells in one layer (a thin plate is convex)
        return convex
    normals, offsets = hull.equations[:, :-1], hull.equations[:, -1]
    origin = piece.points[0] - (piece.grid_index[0] + 0.5) * h
    axes = [origin[k] + (np.arange(n) + 0.5) * h for k, n in enumerate(piece.grid_shape)]
    excess = max(0.0, float(hull.volume) - len(piece.points) * h ** dim)
    outside = ~solid
    distance, nearest = ndimage.distance_transform_edt(outside, sampling=h,
                                                       return_indices=True)
    inside = _inside_convex(normals, offsets, axes, tolerance=1e-9 * h) & outside
    if not inside.any():
        return convex._replace(normal=normals[0], excess=excess)
    flat = np.flatnonzero(inside)
    worst = np.unravel_index(flat[np.argmax(distance.ravel()[flat])], inside.shape)
    depth = max(0.0, float(distance[worst]) - h / 2)
    point = np.array([a[i] for a, i in zip(axes, worst, strict=True)])
    facet = np.argmax(point @ normals.T + offsets)  # the nearest facet
    witness = origin + (nearest[(slice(None), *worst)] + 0.5) * h
    pocket = _first_solid(solid, origin, h, point, -normals[facet])
    # Each as its cell's corner facing the hull's point: a plane through it along the
    # lattice's axes runs between cells (an L's inner edge), not through a cell row.
    pocket, witness = (c + 0.5 * h * np.sign(point - c) for c in (pocket, witness))
    return Concavity(depth, point, normals[facet], pocket, witness, excess)


def _inside_convex(normals, offsets, axes, tolerance: float) -> np.ndarray:
    """Lattice points (the product of `axes`) with ``normals @ x + offsets <= tolerance``.

    Along each column of the last axis a convex body is one interval, so the facets are
    evaluated per column (columns x facets), not per lattice point (points x facets).
    """
    *across, along = axes
    columns = np.stack(np.meshgrid(*across, indexing="ij"), axis=-1).reshape(-1, len(across))
    columns = np.column_stack([columns, np.ones(len(columns))])  # (x, 1): one matmul each
    across_normals = np.column_stack([normals[:, :-1], offsets - tolerance])
    slope = normals[:, -1]
    up, down, level = slope > 1e-12, slope < -1e-12, np.abs(slope) <= 1e-12
    # Facet f bounds the column at height -(n_f . x + c_f) / slope_f: from above where
    # the facet faces up, from below where it faces down. As affine maps of the column
    # position these are one matrix product and one reduction each.
    top = _reduce(columns, -across_normals[up] / slope[up, None], np.min, np.inf)
    bottom = _reduce(columns, -across_normals[down] / slope[down, None], np.max, -np.inf)
    if level.any():
        blocked = (columns @ across_normals[level].T > 0).any(axis=1)
        top = np.where(blocked, -np.inf, top)
    inside = (along[None, :] >= bottom[:, None]) & (along[None, :] <= top[:, None])
    return inside.reshape([len(a) for a in axes])


def _reduce(columns: np.ndarray, maps: np.ndarray, reduce, initial: float) -> np.ndarray:
    """``reduce(columns @ maps.T, axis=1)`` in blocks of columns (bounded memory)."""
    out = np.full(len(columns), initial)
    if not len(maps):
        return out
    step = max(1, 4_000_000 // len(maps))
    for start in range(0, len(columns), step):
        block = columns[start:start + step] @ maps.T
        out[start:start + step] = reduce(block, axis=1)
    return out


def _hull_corners(boundary: np.ndarray, size: float) -> np.ndarray:
    """Corners of the cells centred at `boundary` that can be vertices of their hull."""
    # hull(corners) = hull(centres) + cube, so the corners of the centres' hull
    # vertices are enough: a far smaller hull to build.
    try:
        boundary = boundary[ConvexHull(boundary).vertices]
    except (QhullError, ValueError):  # flat or tiny: keep them all
        pass
    return cell_corners(boundary, size)


def _first_solid(solid: np.ndarray, origin: np.ndarray, h: float, start: np.ndarray,
                 direction: np.ndarray) -> np.ndarray:
    """Centre of the first solid cell on the ray from `start` along `direction` (steps of
    half a cell), or of the solid cell nearest `start` if the ray meets none."""
    shape = np.asarray(solid.shape)
    steps = np.arange(1, 2 * int(np.ceil(np.linalg.norm(shape))) + 2) * (h / 2)
    cells = np.floor((start + steps[:, None] * direction - origin) / h).astype(np.int64)
    cells = cells[((cells >= 0) & (cells < shape)).all(axis=1)]
    hit = np.nonzero(solid[tuple(cells.T)])[0]
    if len(hit):
        return origin + (cells[hit[0]] + 0.5) * h
    filled = np.argwhere(solid)
    centres = origin + (filled + 0.5) * h
    return centres[np.argmin(np.linalg.norm(centres - start, axis=1))]
