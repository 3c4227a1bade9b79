"""Cells with coordinates and adjacency, and the slab (Reeb) structure of a direction.

A :class:`CellGraph` is N cells of a boolean grid of any dimension (centres in R^n), a
cell size h and adjacency edges, the face neighbours (meshes and point sets are put on
such a grid first: :mod:`convexdecomp.solid.lattice`). For a direction d, cells are put
into slabs of thickness s >= h * ||d||_1 (thinner slabs break into fragments for
diagonal d: DESIGN.md section 3); a *node* is a connected component of one slab, two
nodes of adjacent slabs joined by some edge are adjacent, and the edges between them
are the cut that separates them, of cost (#edges) * h^(n-1) / ||d||_1. Everything is one
connected-components pass over the edges that stay inside a slab: no loop over slabs or
cells, for any dimension.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..errors import InputError
from ..memory import check_memory

__all__ = ["CellGraph", "SlabStructure", "slab_structure", "cell_corners"]


def cell_corners(centres: np.ndarray, size: float) -> np.ndarray:
    """The 2^n corners of every cube cell of side `size` centred at `centres` (K, n).

    Examples
    --------
    >>> cell_corners(np.array([[0.5, 0.5]]), 1.0).tolist()
    [[0.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 1.0]]
    """
    dim = centres.shape[1]
    signs = np.array(np.meshgrid(*[[-0.5, 0.5]] * dim, indexing="ij")).reshape(dim, -1).T
    return (centres[:, None, :] + signs[None] * size).reshape(-1, dim)


@dataclass(frozen=True)
class CellGraph:
    """Cells (centres `points`, size `cell_size`) and their adjacency `edges` (E, 2)."""

    points: np.ndarray
    edges: np.ndarray
    cell_size: float
    #: (N, n) grid index of each cell, and the grid's shape: lets 3D grids label slabs
    #: with cc3d in one C call, and parts be measured by a distance transform.
    grid_index: np.ndarray | None = None
    grid_shape: tuple[int, ...] | None = None

    @property
    def dim(self) -> int:
        return self.points.shape[1]

    @property
    def corner(self) -> np.ndarray:
        """The grid's corner: cell index i has centre corner + (i + 0.5) * cell_size.

        Examples
        --------
        >>> CellGraph.from_mask(np.ones((2, 2), bool), 2.0, np.array([1.0, 0.0])).corner
        array([1., 0.])
        """
        return self.points[0] - (self.grid_index[0] + 0.5) * self.cell_size

    def mask(self, which: np.ndarray | None = None) -> np.ndarray:
        """The grid with True at the cells (or at the cells `which`: a bool per cell).

        Examples
        --------
        >>> CellGraph.from_mask(np.eye(2, dtype=bool)).mask().tolist()
        [[True, False], [False, True]]
        """
        grid = np.zeros(self.grid_shape, dtype=bool)
        index = self.grid_index if which is None else self.grid_index[which]
        grid[tuple(index.T)] = True
        return grid

    @classmethod
    def from_mask(cls, mask: np.ndarray, cell_size: float = 1.0,
                  origin: np.ndarray | None = None) -> CellGraph:
        """The True cells of a boolean array of any dimension >= 2, face-adjacent.

        Cell i of index (i_0, ..., i_{n-1}) has centre origin + (index + 0.5) * cell_size.

        Examples
        --------
        >>> graph = CellGraph.from_mask(np.ones((2, 3, 4), bool))
        >>> len(graph.points), len(graph.edges)  # 24 cells, 1*3*4 + 2*2*4 + 2*3*3 faces
        (24, 46)
        """
        mask = np.asarray(mask)
        if mask.ndim < 2 or mask.dtype != bool:
            raise InputError(f"a cell grid must be a boolean array of 2 or more dimensions, "
                             f"got {mask.dtype} of shape {mask.shape}")
        if not mask.any():
            raise InputError("the grid has no True cells: there is no shape to decompose")
        # An id per cell of the box, and per True cell its index, centre and edges.
        cells_count = float(np.count_nonzero(mask))
        check_memory(8.0 * mask.size + 40.0 * mask.ndim * cells_count,
                     f"the cell graph ({int(cells_count):,} cells in a "
                     f"{' x '.join(map(str, mask.shape))} box)", "raise epsilon")
        index = np.full(mask.shape, -1, dtype=np.int64)
        cells = np.argwhere(mask)
        index[tuple(cells.T)] = np.arange(len(cells))
        edges = []
        for axis in range(mask.ndim):  # pairs of True cells one step apart along axis
            lo = [slice(None)] * mask.ndim
            hi = [slice(None)] * mask.ndim
            lo[axis], hi[axis] = slice(0, -1), slice(1, None)
            both = mask[tuple(lo)] & mask[tuple(hi)]
            edges.append(np.column_stack([index[tuple(lo)][both], index[tuple(hi)][both]]))
        origin = np.zeros(mask.ndim) if origin is None else np.asarray(origin, dtype=float)
        points = origin + (cells + 0.5) * float(cell_size)
        return cls(points, np.concatenate(edges).astype(np.int64), float(cell_size),
                   cells.astype(np.int64), tuple(mask.shape))

    def subgraph(self, cells: np.ndarray, edges: bool = True) -> CellGraph:
        """The cells `cells` (sorted ids) with the edges among them, renumbered 0..k-1;
        a grid keeps its grid, cropped to the cells' bounding box. With ``edges=False``
        the edges are left out (cheaper, for measuring a piece rather than cutting it).
        """
        cells = np.asarray(cells, dtype=np.int64)
        if edges:
            new_id = np.full(len(self.points), -1, dtype=np.int64)
            new_id[cells] = np.arange(len(cells))
            a, b = new_id[self.edges[:, 0]], new_id[self.edges[:, 1]]
            keep = (a >= 0) & (b >= 0)
            kept = np.column_stack([a[keep], b[keep]])
        else:
            kept = np.empty((0, 2), dtype=np.int64)
        index, shape = None, None
        if self.grid_index is not None:
            index = self.grid_index[cells]
            low = index.min(axis=0)
            index = index - low
            shape = tuple((index.max(axis=0) + 1).tolist())
        return CellGraph(self.points[cells], kept, self.cell_size, index, shape)


@dataclass(frozen=True)
class SlabStructure:
    """Slab components of one direction (Reeb nodes) and the cuts between them.

    Attributes
    ----------
    direction : (n,) float
    thickness : float
    base : float
        Height of the bottom of slab 0.
    cell_node : (N,) int
        Node of each cell.
    node_slab : (K,) int
        Slab index of each node (it spans heights base + [slab, slab + 1] * thickness).
    adjacency : (M, 2) int
        Adjacent nodes (lower slab, upper slab).
    cut_edges : (M,) int
        Number of graph edges between the two nodes of each adjacency.
    cut_cost : (M,) float
        Cost of cutting each adjacency: cut_edges * h^(n-1) / ||d||_1.
    """

    direction: np.ndarray
    thickness: float
    base: float
    cell_node: np.ndarray
    node_slab: np.ndarray
    adjacency: np.ndarray
    cut_edges: np.ndarray
    cut_cost: np.ndarray

    @property
    def node_lo(self) -> np.ndarray:
        return self.base + self.node_slab * self.thickness

    @property
    def node_hi(self) -> np.ndarray:
        return self.node_lo + self.thickness

    @property
    def chord_height(self) -> np.ndarray:
        """Height of the slab boundary each adjacency crosses."""
        return self.node_hi[self.adjacency[:, 0]]


def slab_structure(graph: CellGraph, direction, thickness: float | None = None
                   ) -> SlabStructure:
    """The slab / Reeb structure of `graph` for the height along `direction`.

    Examples
    --------
    >>> u = np.zeros((3, 3), bool); u[0, :] = True; u[:, 0] = True; u[:, 2] = True
    >>> s = slab_structure(CellGraph.from_mask(u), (1.0, 0.0))  # height = the row
    >>> s.node_slab.tolist(), s.adjacency.tolist()  # row 0 one node, rows 1, 2 two each
    ([0, 1, 1, 2, 2], [[0, 1], [0, 2], [1, 3], [2, 4]])
    """
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    if thickness is None:
        thickness = graph.cell_size * np.abs(d).sum()  # DESIGN.md section 3: s >= h||d||_1
    height = graph.points @ d
    base = height.min()
    slab = np.floor((height - base) / thickness).astype(np.int64)
    n = len(slab)
    if graph.grid_index is not None and graph.dim == 3 and n > 1:
        component, low, high, counts = _grid_components(graph, slab)
    else:
        component, low, high, counts = _graph_components(graph, slab)
    # Number nodes by (slab, first cell) so that the numbering is deterministic.
    first_cell = np.full(component.max() + 1, n)
    np.minimum.at(first_cell, component, np.arange(n))
    comp_slab = slab[first_cell]
    order = np.lexsort((first_cell, comp_slab))
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    cell_node = rank[component]
    node_slab = comp_slab[order]
    na, nb = rank[low], rank[high]
    up = node_slab[na] <= node_slab[nb]
    pairs = np.column_stack([np.where(up, na, nb), np.where(up, nb, na)]).reshape(-1, 2)
    order = np.lexsort((pairs[:, 1], pairs[:, 0]))
    pairs, counts = pairs[order], counts[order]
    cost = counts * graph.cell_size ** (graph.dim - 1) / np.abs(d).sum()
    return SlabStructure(d, float(thickness), float(base), cell_node, node_slab, pairs,
                         counts, cost)


def _graph_components(graph: CellGraph, slab: np.ndarray):
    """Slab components by one scipy pass over the edges inside a slab; the touching
    component pairs and how many edges join them."""
    a, b = graph.edges[:, 0], graph.edges[:, 1]
    inside = slab[a] == slab[b]
    n = len(slab)
    within = coo_matrix((np.ones(inside.sum()), (a[inside], b[inside])), shape=(n, n))
    _, component = connected_components(within, directed=False)
    ca, cb = component[a[~inside]], component[b[~inside]]
    pairs, counts = np.unique(np.column_stack([np.minimum(ca, cb), np.maximum(ca, cb)]),
                              axis=0, return_counts=True)
    pairs = pairs.reshape(-1, 2)
    return component, pairs[:, 0], pairs[:, 1], counts


def _grid_components(graph: CellGraph, slab: np.ndarray):
    """The same for a 3D grid, in C: cc3d labels the volume of slab numbers (each slab
    its own label, 6-connected) and counts the faces between touching components."""
    import cc3d  # a dependency; imported here so that 2D use does not load it

    volume = np.zeros(graph.grid_shape, dtype=np.uint32)
    index = tuple(graph.grid_index.T)
    volume[index] = slab.astype(np.uint32) + 1
    labels = cc3d.connected_components(volume, connectivity=6, out_dtype=np.uint32)
    component = labels[index].astype(np.int64) - 1
    touching = cc3d.contacts(labels, connectivity=6, surface_area=True)
    keys = np.array(list(touching.keys()), dtype=np.int64).reshape(-1, 2) - 1
    counts = np.rint(np.array(list(touching.values()), dtype=float)).astype(np.int64)
    keep = (keys >= 0).all(axis=1)  # label 0 is the outside
    return component, keys[keep, 0], keys[keep, 1], counts[keep]
