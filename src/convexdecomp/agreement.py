"""Agreement between two part decompositions of the same triangulated shape.

The measures of the shape-structure benchmark (``benchmarks/shape_structure.py``):

- :func:`rand_index`: the area-weighted Rand index. Pick two points of the shape at random
  (uniformly by area, independently); it is the probability that both partitions agree on
  whether the two points lie in the same part. 1 for identical partitions; one part against
  k parts of equal area scores 1/k.
- :func:`endpoint_scores`: precision, recall and F1 of cut end points, matched one to one
  when they lie within a tolerance of each other measured along the contour.

Parts of a human annotation come from per-triangle hierarchy labels by
:func:`parts_from_labels` (fine: every level-2/3 piece is a part of its own) and
:func:`coarse_parts` (each level-2/3 piece joins the part it hangs from).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["rand_index", "endpoint_scores", "triangle_adjacency", "parts_from_labels",
           "coarse_parts", "cut_vertices"]


def rand_index(parts_a: np.ndarray, parts_b: np.ndarray, weights: np.ndarray) -> float:
    """Area-weighted Rand index of two labelings of the same cells.

    Parameters
    ----------
    parts_a, parts_b : (T,) int
        Part id of each cell (triangle) in each partition.
    weights : (T,) float
        Area of each cell.

    Examples
    --------
    >>> w = np.ones(4)
    >>> rand_index(np.array([0, 0, 1, 1]), np.array([5, 5, 7, 7]), w)
    1.0
    >>> rand_index(np.zeros(4, int), np.arange(4), w)  # one part against four
    0.25
    """
    weights = np.asarray(weights, dtype=float)
    p = weights / weights.sum()
    _, a = np.unique(parts_a, return_inverse=True)
    _, b = np.unique(parts_b, return_inverse=True)
    joint = coo_matrix((p, (a, b))).tocsr()  # duplicates are summed
    joint.sum_duplicates()
    same_a = np.square(np.bincount(a, weights=p)).sum()
    same_b = np.square(np.bincount(b, weights=p)).sum()
    same_both = np.square(joint.data).sum()
    return float(1.0 - same_a - same_b + 2.0 * same_both)


def endpoint_scores(ours: np.ndarray, theirs: np.ndarray, perimeter: float,
                    tolerance: float = 0.02) -> tuple[float, float, float]:
    """(precision, recall, F1) of cut end points given as arc-length positions.

    Two end points match when they lie within ``tolerance * perimeter`` of each other
    along the (closed) contour; each end point matches at most one (an optimal
    assignment). With no end points on either side the score is 1; with none on one
    side only, 0.

    Examples
    --------
    >>> endpoint_scores(np.array([0.0, 0.5]), np.array([0.01, 0.3]), 1.0)
    (0.5, 0.5, 0.5)
    >>> endpoint_scores(np.array([0.995]), np.array([0.005]), 1.0)  # across the seam
    (1.0, 1.0, 1.0)
    """
    ours, theirs = np.unique(ours), np.unique(theirs)
    if len(ours) == 0 and len(theirs) == 0:
        return 1.0, 1.0, 1.0
    if len(ours) == 0 or len(theirs) == 0:
        return 0.0, 0.0, 0.0
    gap = np.abs(ours[:, None] - theirs[None, :]) % perimeter
    gap = np.minimum(gap, perimeter - gap)
    limit = tolerance * perimeter
    cost = np.where(gap <= limit, gap, limit * 1e3 + 1.0)
    rows, cols = linear_sum_assignment(cost)
    matched = int(np.sum(gap[rows, cols] <= limit))
    precision, recall = matched / len(ours), matched / len(theirs)
    f1 = 2 * precision * recall / (precision + recall) if matched else 0.0
    return precision, recall, f1


def triangle_adjacency(triangles: np.ndarray) -> np.ndarray:
    """(E, 4) int: triangle t1, triangle t2, and the two vertices of the edge they share.

    Triangles sharing only a vertex are not adjacent.

    Examples
    --------
    >>> triangle_adjacency(np.array([[0, 1, 2], [0, 2, 3]])).tolist()
    [[0, 1, 0, 2]]
    """
    triangles = np.asarray(triangles)
    edges = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    edges.sort(axis=1)
    owner = np.tile(np.arange(len(triangles)), 3)
    order = np.lexsort((edges[:, 1], edges[:, 0]))
    edges, owner = edges[order], owner[order]
    same = np.all(edges[1:] == edges[:-1], axis=1)
    k = np.nonzero(same)[0]
    pairs = np.sort(np.column_stack([owner[k], owner[k + 1]]), axis=1)
    return np.column_stack([pairs, edges[k]]).astype(int)


def parts_from_labels(triangles: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """(T,) part id of each triangle: connected runs of edge-adjacent equal labels.

    Examples
    --------
    >>> tris = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4]])
    >>> parts_from_labels(tris, np.array([0, 1, 0])).tolist()  # label 0 twice, not touching
    [0, 1, 2]
    """
    labels = np.asarray(labels)
    adjacency = triangle_adjacency(triangles)
    keep = labels[adjacency[:, 0]] == labels[adjacency[:, 1]]
    n = len(labels)
    graph = coo_matrix((np.ones(keep.sum()), (adjacency[keep, 0], adjacency[keep, 1])),
                       shape=(n, n))
    return connected_components(graph, directed=False)[1]


def coarse_parts(triangles: np.ndarray, labels: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Parts with every level-2 and level-3 piece merged into the part it hangs from.

    A piece's parent is the neighbouring part of a lower level with which it shares the
    longest boundary (the dataset's hierarchy: main shape 0, parts 1, sub-parts 2, 3).
    Pieces are merged from the highest level down, so a level-3 tip on a level-2 toe on a
    level-1 leg ends in the leg.

    Examples
    --------
    >>> tris = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4]])
    >>> pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [-1, 1]], float)
    >>> coarse_parts(tris, np.array([0, 1, 2]), pts).tolist()  # the tip joins its part
    [0, 1, 1]
    """
    labels = np.asarray(labels)
    part = parts_from_labels(triangles, labels).copy()
    adjacency = triangle_adjacency(triangles)
    length = np.linalg.norm(points[adjacency[:, 2]] - points[adjacency[:, 3]], axis=1)
    level = {int(p): int(labels[part == p][0]) for p in np.unique(part)}
    for piece in sorted((p for p, lv in level.items() if lv >= 2), key=lambda p: -level[p]):
        here = part == piece
        t1, t2 = adjacency[:, 0], adjacency[:, 1]
        across = here[t1] != here[t2]
        other = np.where(here[t1[across]], part[t2[across]], part[t1[across]])
        lower = np.array([level[int(o)] < level[piece] for o in other], dtype=bool)
        if not lower.any():
            continue
        shared = np.bincount(np.searchsorted(np.unique(other[lower]), other[lower]),
                             weights=length[across][lower])
        parent = int(np.unique(other[lower])[np.argmax(shared)])
        part[here] = parent
    return np.unique(part, return_inverse=True)[1]


def cut_vertices(triangles: np.ndarray, parts: np.ndarray) -> np.ndarray:
    """Contour vertex indices at the ends of the cuts: edges between different parts."""
    adjacency = triangle_adjacency(triangles)
    cut = parts[adjacency[:, 0]] != parts[adjacency[:, 1]]
    return np.unique(adjacency[cut, 2:])
