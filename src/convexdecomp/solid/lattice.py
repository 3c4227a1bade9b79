"""The cell lattice an input is decomposed on: one rule for meshes, grids and point sets.

The cells follow epsilon, not the input's resolution: a concavity under about three
cells can be neither seen nor cut, and one finer than that only costs time and memory.
So the cell size is epsilon / 3, with at most 120 cells along the longest side in 3D
(:data:`MAX_LATTICE_CELLS` in a cube of that side, in any dimension), and never finer
than the input itself:

- a mesh is voxelised at that size (:func:`convexdecomp.solid.voxels.voxelize`);
- a boolean grid whose cells are finer is pooled: each block of k x k x k cells becomes
  one cell, solid where any of its cells is (the pooled solid contains the input's);
- a point set becomes the grid of cells holding a point, at least three times the
  points' spacing so that random samples fill the cells (about 1 % are left empty),
  with the one-cell gaps that sampling leaves closed (a gap under a cell is below what
  epsilon can see).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ..memory import check_memory

__all__ = ["CELLS_PER_EPSILON", "MAX_LATTICE_CELLS", "cell_size_rule", "pool_grid",
           "PointLattice", "point_lattice", "grid_extent", "sample_spacing"]

#: Cells per epsilon: a concavity under about 3 cells can be neither seen nor cut.
CELLS_PER_EPSILON = 3.0
#: Most cells in a cube whose side is the longest of the bounding box (120 a side in 3D).
MAX_LATTICE_CELLS = 120**3
#: A point set's cells are at least this many times its sample spacing.
POINT_SPACINGS_PER_CELL = 3.0
#: Points whose nearest neighbour distances estimate the spacing.
SPACING_SAMPLE = 20_000


def cell_size_rule(extents, eps_abs: float, finest: float = 0.0,
                   finest_reason: str = "") -> tuple[float, str]:
    """The cell size for a bounding box of sides `extents`, and the rule that set it.

    Examples
    --------
    >>> cell_size_rule([1.0, 1.0, 1.0], 0.03)
    (0.01, 'epsilon / 3')
    >>> h, rule = cell_size_rule([12.0, 1.0, 1.0], 0.03)
    >>> h, rule
    (0.1, 'capped at 120 cells along the longest side (epsilon / 3 is finer)')
    """
    extents = np.asarray(extents, dtype=float)
    side = round(MAX_LATTICE_CELLS ** (1.0 / len(extents)))  # 120 in 3D, 36 in 4D
    h, rule = eps_abs / CELLS_PER_EPSILON, "epsilon / 3"
    if extents.max() / h > side:
        h, rule = extents.max() / side, (f"capped at {side} cells along the longest side "
                                         "(epsilon / 3 is finer)")
    if finest > h:
        h, rule = finest, finest_reason
    return float(h), rule


def pool_grid(mask: np.ndarray, factor: int) -> np.ndarray:
    """Blocks of ``factor`` cells along every axis as one cell, True where any is.

    Examples
    --------
    >>> pool_grid(np.eye(4, dtype=bool), 2).tolist()
    [[True, False], [False, True]]
    """
    if factor <= 1:
        return mask
    shape = [-(-n // factor) * factor for n in mask.shape]
    padded = np.zeros(shape, dtype=bool)
    padded[tuple(slice(0, n) for n in mask.shape)] = mask
    blocks = []
    for n in shape:
        blocks += [n // factor, factor]
    return padded.reshape(blocks).any(axis=tuple(range(1, 2 * mask.ndim, 2)))


@dataclass(frozen=True)
class PointLattice:
    """A point set's cells: the solid `mask`, its `origin`, the cell size, the cell of
    every point (grid index, (N, n)) and the rule that set the size."""

    mask: np.ndarray
    origin: np.ndarray
    cell_size: float
    point_cell: np.ndarray
    rule: str
    spacing: float


def point_lattice(points: np.ndarray, eps_abs: float) -> PointLattice:
    """The cells of a point set (see the module's notes), one pass over the points.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> cube = rng.uniform(0, 1, (20000, 3))
    >>> lattice = point_lattice(cube, 0.3)
    >>> round(lattice.cell_size, 9), bool(lattice.mask.all())  # a full cube: no gap left
    (0.1, True)
    """
    points = np.asarray(points, dtype=float)
    spacing = sample_spacing(points)
    low, high = points.min(axis=0), points.max(axis=0)
    h, rule = cell_size_rule(high - low, eps_abs, POINT_SPACINGS_PER_CELL * spacing,
                             f"{POINT_SPACINGS_PER_CELL:g} x the points' spacing (sparser "
                             "than epsilon / 3)")
    shape = np.floor((high - low) / h).astype(np.int64) + 1
    check_memory(2.0 * float(np.prod(shape.astype(float))),
                 f"the cell grid of the point set ({' x '.join(map(str, shape))} cells)",
                 "raise epsilon")
    index = np.minimum(np.floor((points - low) / h).astype(np.int64), shape - 1)
    mask = np.zeros(tuple(shape.tolist()), dtype=bool)
    mask[tuple(index.T)] = True
    # Close the gaps of one cell that sampling leaves inside: a cell is filled if it
    # lies between two filled cells along some axis (never outside the points' hull).
    mask |= _between_filled(mask)
    return PointLattice(mask, low, h, index, rule, spacing)


def _between_filled(mask: np.ndarray) -> np.ndarray:
    """Empty cells with filled face neighbours on both sides along some axis."""
    filled = np.zeros_like(mask)
    for axis in range(mask.ndim):
        before = np.roll(mask, 1, axis=axis)  # the wrapped-round layer is cleared below
        after = np.roll(mask, -1, axis=axis)
        edge = [slice(None)] * mask.ndim
        edge[axis] = 0
        before[tuple(edge)] = False
        edge[axis] = -1
        after[tuple(edge)] = False
        filled |= before & after
    return filled & ~mask


def sample_spacing(points: np.ndarray) -> float:
    """Median distance from a point to its nearest neighbour, from a seeded sample."""
    if len(points) < 2:
        return 0.0
    tree = cKDTree(points, balanced_tree=False, compact_nodes=False)  # faster to build
    rng = np.random.default_rng(0)
    sample = points if len(points) <= SPACING_SAMPLE else points[
        rng.choice(len(points), SPACING_SAMPLE, replace=False)]
    distance = tree.query(sample, k=2)[0][:, 1]
    return float(np.median(distance))


def grid_extent(mask: np.ndarray, cell_size: float) -> tuple[float, np.ndarray, np.ndarray]:
    """R (largest distance from the cells' centroid to a cell corner), the centroid and
    the bounding box sides of a boolean grid, without listing its cells.

    Along a column of the last axis the distance to the centroid is largest at one of
    the column's ends, so only the first and last True cell of every column count.

    Examples
    --------
    >>> radius, centre, sides = grid_extent(np.ones((2, 2, 2), bool), 1.0)
    >>> round(radius, 4), centre.tolist(), sides.tolist()
    (1.7321, [1.0, 1.0, 1.0], [2.0, 2.0, 2.0])
    """
    dim = mask.ndim
    total = float(np.count_nonzero(mask))
    centre = np.empty(dim)
    sides = np.empty(dim)
    for axis in range(dim):
        counts = np.count_nonzero(mask, axis=tuple(a for a in range(dim) if a != axis))
        present = np.nonzero(counts)[0]
        centre[axis] = (np.arange(len(counts)) + 0.5) @ counts / total
        sides[axis] = present[-1] - present[0] + 1
    filled = mask.any(axis=-1)
    columns = np.argwhere(filled)
    first = np.argmax(mask, axis=-1)[filled]
    last = mask.shape[-1] - 1 - np.argmax(mask[..., ::-1], axis=-1)[filled]
    ends = np.concatenate([np.column_stack([columns, first]), np.column_stack([columns, last])])
    corners = np.array(np.meshgrid(*[[0.0, 1.0]] * dim, indexing="ij")).reshape(dim, -1).T
    radius = 0.0
    for corner in corners:  # 2^n passes over the column ends, no (ends x corners) array
        radius = max(radius, float(np.linalg.norm(ends + corner - centre, axis=1).max()))
    return radius * cell_size, centre * cell_size, sides * cell_size
