"""How concave a piece of cells is: the largest distance from its convex hull to it, or
(the collision-aware fit) from its hull's surface to the whole solid.

The measure of the guarantee in 3D and n-D (the one-sided Hausdorff distance from hull to
piece, as CoACD measures), taken on the cell lattice: a distance transform of the piece's
bounding box, and the lattice points inside the hull found one column at a time. With a
:class:`SolidField` the depth is instead the largest distance from the hull's surface
(its lattice points within a cell of its boundary) to the solid the piece was cut from:
how far the hull sticks out of the solid, where it may cover a neighbour's volume.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy import ndimage
from scipy.spatial import ConvexHull, QhullError

from .. import _core
from ..memory import check_memory
from .graph import CellGraph, cell_corners

__all__ = ["Concavity", "SolidField", "cells_concavity", "part_concavity", "with_anchors"]


class SolidField(NamedTuple):
    """Distance from every point of a grid's lattice to the nearest solid cell centre
    (0 on the solid's cells; input units), for the collision-aware fit."""

    distance: np.ndarray
    #: The lattice's corner (cell (0, ..., 0) has centre origin + h / 2) and cell size.
    origin: np.ndarray
    cell_size: float

    @classmethod
    def of(cls, graph: CellGraph) -> SolidField:
        """The field of all of `graph`'s cells (one distance transform of its grid).

        Examples
        --------
        >>> field = SolidField.of(CellGraph.from_mask(np.ones((3, 1, 1), bool)))
        >>> field.distance.shape, float(field.distance.max())
        ((3, 1, 1), 0.0)
        """
        h = graph.cell_size
        check_memory(16.0 * float(np.prod(np.asarray(graph.grid_shape, float))),
                     f"the solid's distance transform ({' x '.join(map(str, graph.grid_shape))}"
                     " cells)", "raise epsilon")
        distance = ndimage.distance_transform_edt(~graph.mask(), sampling=h)
        return cls(distance.astype(np.float32), graph.corner, float(h))

    def start(self, origin: np.ndarray) -> np.ndarray:
        """The grid index of the cell whose corner is `origin` (a box of the same
        lattice)."""
        return np.rint((origin - self.origin) / self.cell_size).astype(np.int64)


class Concavity(NamedTuple):
    """How concave a piece is, and where (input units)."""

    #: Largest distance from a point of the hull to the piece.
    depth: float
    #: The hull point where it is reached, and the normal of the hull facet nearest it.
    point: np.ndarray | None
    normal: np.ndarray
    #: The bottom of the pocket under that point: the first cell of the piece on the
    #: line from it into the hull along the facet's normal (an L's inner corner, a cup's
    #: floor), where a cut should start; the piece's cell nearest the point if the line
    #: meets none (through a hole). This and `witness` are the corner of their cell that
    #: faces `point`; both None when measured without them (:func:`with_anchors`).
    pocket: np.ndarray | None
    #: The piece's cell nearest that point (lowest id among equals): where the piece
    #: stands off its hull most (an arm's inner face beside an L's notch, a torus's
    #: inner rim).
    witness: np.ndarray | None
    #: The hull's volume less the piece's (its cells'): how much air the hull holds.
    excess: float = 0.0


def part_concavity(piece: CellGraph, field: SolidField | None = None,
                   anchors: bool = True) -> Concavity:
    """Concavity of a piece, the deepest point of its hull and of its boundary.

    The concavity is the largest distance from a point of the piece's convex hull to the
    piece (the one-sided Hausdorff distance from hull to piece, as CoACD measures; for a
    narrow notch that is half its width, while the mutex pairs see its depth), measured
    on the cell lattice (a hull lattice point's distance to the nearest
    cell centre, less half a cell), so it is exact to about half a cell.

    With `field` (the collision-aware fit) the depth is the largest distance from the
    hull's surface to the solid instead (its lattice points within a cell of the hull's
    boundary, to the nearest solid cell centre, less half a cell), and `point` is where
    that is reached: a hull may cover the solid's other cells at no cost.

    Without `anchors` the pocket and the witness (where a cut through the piece would
    start) are left out: a piece measured only to be compared or accepted does not need
    them, and they cost as much as the measure (:func:`with_anchors` adds them).

    Examples
    --------
    >>> u = np.zeros((9, 3, 9), bool); u[:, :, :3] = True; u[:3, :, 3:] = True
    >>> u[6:, :, 3:] = True
    >>> found = part_concavity(CellGraph.from_mask(u))
    >>> float(found.depth), float(found.point[0])  # mid-notch, 1.5 cells from both arms
    (1.5, 4.5)
    >>> found.pocket[[0, 2]].tolist()  # a slot, open in y: the arm's face beside it
    [3.0, 4.5]
    >>> filled = u.copy(); filled[3:6, :, 3:] = True  # the notch is solid, not this piece
    >>> float(part_concavity(CellGraph.from_mask(u), SolidField.of(
    ...     CellGraph.from_mask(filled))).depth)
    0.0
    """
    solid = piece.mask()
    found = _box_concavity(solid, piece.corner, piece.cell_size, len(piece.points), field)
    if found.point is None:  # no hull point off the piece: it is convex
        first = piece.points[0]
        return found._replace(point=first, pocket=first, witness=first)
    return with_anchors(piece, found, solid) if anchors else found


def cells_concavity(graph: CellGraph, cells: np.ndarray, field: SolidField | None = None
                    ) -> Concavity:
    """``part_concavity(graph.subgraph(cells, edges=False), field, anchors=False)``,
    without making the subgraph: the cells' box is filled in one compiled pass
    (``_core.cell_box``).

    Examples
    --------
    >>> u = np.zeros((9, 3, 9), bool); u[:, :, :3] = True; u[:3, :, 3:] = True
    >>> graph = CellGraph.from_mask(u)
    >>> found = cells_concavity(graph, np.arange(len(graph.points)))
    >>> float(found.depth), found.depth == part_concavity(graph).depth  # an L's notch
    (2.5, True)
    """
    cells = np.asarray(cells, dtype=np.int64)
    solid, low = _core.cell_box(graph.grid_index, cells)
    # The box's corner as part_concavity finds it from the subgraph (the same floats).
    origin = graph.points[cells[0]] - (graph.grid_index[cells[0]] - low + 0.5) * graph.cell_size
    found = _box_concavity(solid, origin, graph.cell_size, len(cells), field)
    return found if found.point is not None else found._replace(point=graph.points[cells[0]])


def _box_concavity(solid: np.ndarray, origin: np.ndarray, h: float, count: int,
                   field: SolidField | None) -> Concavity:
    """The measure of :func:`part_concavity` on a piece given as the mask of its
    bounding box (corner `origin`, `count` cells), without the pocket and witness; its
    point is None when no hull point lies off the piece (depth 0)."""
    dim = solid.ndim
    convex = Concavity(0.0, None, np.eye(dim)[-1], None, None)
    if count <= dim:
        return convex
    # The distance transform holds a float per cell, besides the box's mask.
    check_memory(10.0 * float(solid.size),
                 f"the distance transform of a part ({' x '.join(map(str, solid.shape))}"
                 " cells)", "raise epsilon")
    try:
        hull = ConvexHull(_hull_corners(origin + (column_ends(solid) + 0.5) * h, h))
    except QhullError:  # flat: all cells in one layer (a thin plate is convex)
        return convex
    normals, offsets = hull.equations[:, :-1], hull.equations[:, -1]
    axes = [origin[k] + (np.arange(n) + 0.5) * h for k, n in enumerate(solid.shape)]
    excess = max(0.0, float(hull.volume) - count * h ** dim)
    box = np.asarray(solid.shape, dtype=np.int64)
    if field is None:
        # The transform is 0 on the piece's cells, so the hull's lattice points off the
        # piece are those where it is positive.
        values = ndimage.distance_transform_edt(~solid, sampling=h)
        start, inner = np.zeros(dim, dtype=np.int64), False
    else:  # the hull's surface (within a cell of its boundary), measured to the solid
        values, start, inner = field.distance, field.start(origin), True
    value, flat = _core.hull_band_max(values, np.ascontiguousarray(normals),
                                      np.ascontiguousarray(offsets), np.concatenate(axes),
                                      box, start, 1e-9 * h, inner, -h)
    if flat < 0:
        return convex._replace(normal=normals[0], excess=excess)
    worst = np.unravel_index(flat, solid.shape)
    depth = max(0.0, float(value) - h / 2)
    point = np.array([a[i] for a, i in zip(axes, worst, strict=True)])
    facet = np.argmax(point @ normals.T + offsets)  # the nearest facet
    return Concavity(depth, point, normals[facet], None, None, excess)


def with_anchors(piece: CellGraph, found: Concavity, solid: np.ndarray | None = None
                 ) -> Concavity:
    """`found` (a measure of `piece`) with its pocket and witness (`solid`: the piece's
    cells on its box, if at hand).

    Examples
    --------
    >>> l_block = np.zeros((6, 3, 6), bool); l_block[:, :, :2] = True; l_block[:2] = True
    >>> piece = CellGraph.from_mask(l_block)
    >>> bare = part_concavity(piece, anchors=False)
    >>> bare.pocket is None, with_anchors(piece, bare).pocket.tolist()  # the arm's face
    (True, [2.0, 0.5, 3.5])
    """
    if found.pocket is not None:
        return found
    h, point = piece.cell_size, found.point
    solid = piece.mask() if solid is None else solid
    witness = piece.points[np.argmin(((piece.points - point) ** 2).sum(axis=1))]
    pocket = _first_solid(solid, piece.corner, h, point, -found.normal, witness)
    # Each as its cell's corner facing the hull's point: a plane through it along the
    # lattice's axes runs between cells (an L's inner edge), not through a cell row.
    pocket, witness = (c + 0.5 * h * np.sign(point - c) for c in (pocket, witness))
    return found._replace(pocket=pocket, witness=witness)


def column_ends(solid: np.ndarray) -> np.ndarray:
    """(K, n) indices of the cells that are the first or the last of their line along
    every axis: the only cells whose centres can be vertices of the cells' hull (a cell
    between two others of one line is on the segment between them). Compiled
    (``_core.column_ends``): one pass per axis over the box.

    Examples
    --------
    >>> column_ends(np.ones((3, 3), bool)).tolist()  # a square's four corners
    [[0, 0], [0, 2], [2, 0], [2, 2]]
    """
    flat = _core.column_ends(np.ascontiguousarray(solid).view(np.uint8))
    return np.column_stack(np.unravel_index(flat, solid.shape)).astype(np.int64)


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
                 direction: np.ndarray, nearest: np.ndarray) -> np.ndarray:
    """Centre of the first solid cell on the ray from `start` along `direction` (steps of
    half a cell), or `nearest` (the solid cell nearest `start`) if the ray meets none."""
    shape = np.asarray(solid.shape)
    steps = np.arange(1, 2 * int(np.ceil(np.linalg.norm(shape))) + 2) * (h / 2)
    cells = np.floor((start + steps[:, None] * direction - origin) / h).astype(np.int64)
    cells = cells[((cells >= 0) & (cells < shape)).all(axis=1)]
    hit = np.nonzero(solid[tuple(cells.T)])[0]
    if len(hit):
        return origin + (cells[hit[0]] + 0.5) * h
    return nearest
