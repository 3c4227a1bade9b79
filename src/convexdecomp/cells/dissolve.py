"""Dissolve small parts into the parts around them (a cut moved, in 3D and n-D).

Cuts of neighbouring rounds can run close to each other and leave a small part between
two large ones (a sliver at the inner rim of a torus between two wedges): its union with
either neighbour is too concave, so the join keeps it, yet the two neighbours could each
take half of it. Here a part much smaller than its largest neighbour hands each of its
cells to the neighbouring part nearest it (graph distance from the faces they share,
one multi-source Dijkstra in scipy); the change is kept only when every part that grows
is still within the bound, measured as every part is
(:func:`~convexdecomp.cells.concavity.part_concavity`). It is the 3D counterpart of
moving a cut in the plane: the cuts around the part move to a line through it.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from ..threads import thread_map
from .concavity import SolidField, cells_concavity
from .graph import CellGraph

__all__ = ["dissolve_small_parts"]

#: A part is dissolved only when it has at most this share of its largest neighbour's
#: cells (larger parts are not slivers, and their cells rarely fit elsewhere).
SMALL_SHARE = 0.5


def dissolve_small_parts(graph: CellGraph, part_of: np.ndarray, concavity: np.ndarray,
                         bound: float, field: SolidField | None = None
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hand the cells of small parts to their neighbours while those stay within `bound`.

    Parts are tried once each, smallest first (ties by id).

    Parameters
    ----------
    graph : CellGraph
    part_of : (N,) int
        Part of each cell, parts numbered 0..P-1.
    concavity : (P,) float
        Each part's concavity (:func:`part_concavity`).
    bound : float
        Most concavity a grown part may have.
    field : SolidField, optional
        Measure it to this solid (the collision-aware fit), not to the part.

    Returns
    -------
    part_of, concavity, dissolved
        The parts after the change (dissolved parts left out, the rest numbered in
        their old order), their concavity, and the old ids of the dissolved parts.

    Examples
    --------
    >>> graph = CellGraph.from_mask(np.ones((12, 3, 3), bool))
    >>> part_of = np.repeat([0, 1, 2], [45, 18, 45])  # two slices between two blocks
    >>> new, depth, gone = dissolve_small_parts(graph, part_of, np.zeros(3), 0.5)
    >>> gone.tolist(), np.bincount(new).tolist()  # a slice went to each block
    ([1], [54, 54])
    """
    part_of = np.asarray(part_of, dtype=np.int64).copy()
    concavity = np.asarray(concavity, dtype=float).copy()
    count = len(concavity)
    n = len(part_of)
    a, b = graph.edges[:, 0], graph.edges[:, 1]
    both = np.concatenate([graph.edges, graph.edges[:, ::-1]])
    adjacency = coo_matrix((np.ones(len(both)), (both[:, 0], both[:, 1])),
                           shape=(n, n)).tocsr()
    sizes = np.bincount(part_of, minlength=count)
    apart = part_of[a] != part_of[b]
    contact = np.unique(np.column_stack([part_of[a][apart], part_of[b][apart]]), axis=0)
    contact = np.concatenate([contact, contact[:, ::-1]])
    largest = np.zeros(count, dtype=np.int64)
    np.maximum.at(largest, contact[:, 0], sizes[contact[:, 1]])
    alive = np.ones(count, dtype=bool)
    for part in np.lexsort((np.arange(count), sizes)).tolist():
        if sizes[part] > SMALL_SHARE * largest[part]:
            continue
        region = np.nonzero(part_of == part)[0]
        gained = _nearest_neighbour_part(adjacency, part_of, region)
        if gained is None:
            continue

        def grown_depth(other: int, region=region, gained=gained) -> float:
            # The neighbour with its share of the region.
            cells = np.sort(np.concatenate([np.nonzero(part_of == other)[0],
                                            region[gained == other]]))  # disjoint
            return cells_concavity(graph, cells, field).depth

        others = np.unique(gained).tolist()
        grown = dict(zip(others, thread_map(grown_depth, others), strict=True))
        if max(grown.values()) <= bound:
            part_of[region] = gained
            alive[part] = False
            for other, depth in grown.items():
                concavity[other] = depth
                sizes[other] += int(np.count_nonzero(gained == other))
            sizes[part] = 0
    rank = np.cumsum(alive) - 1
    return rank[part_of], concavity[alive], np.nonzero(~alive)[0]


def _nearest_neighbour_part(adjacency, part_of: np.ndarray, region: np.ndarray):
    """For each cell of `region` (one part), the part of the nearest cell outside it that
    touches it (fewest steps through the region); None if the region touches no part."""
    rows = adjacency[region]
    outside = np.setdiff1d(rows.indices, region)
    outside = outside[part_of[outside] != part_of[region[0]]]
    if not len(outside):
        return None
    cells = np.concatenate([region, outside])
    local = adjacency[cells][:, cells]
    k = len(region)
    # Only steps into the region count: edges among the outside cells are dropped, so a
    # cell's nearest source is the part it is fewest steps from.
    local = local.tocoo()
    keep = (local.row < k) | (local.col < k)
    local = coo_matrix((local.data[keep], (local.row[keep], local.col[keep])),
                       shape=local.shape).tocsr()
    _, _, source = dijkstra(local, directed=False, indices=np.arange(k, len(cells)),
                            min_only=True, return_predecessors=True)
    if (source[:k] < 0).any():  # a cell no outside part reaches (not one piece)
        return None
    return part_of[cells[source[:k]]]
