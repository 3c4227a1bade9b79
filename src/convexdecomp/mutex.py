"""Epsilon-mutex pairs from a Reeb structure (DESIGN.md section 1 step 3, section 2 step 3).

Backend-independent: a Reeb structure here is any object with

- ``node_lo``, ``node_hi`` : (N,) heights spanned by each node (a slab component);
- ``adjacency`` : (M, 2) node pairs (lower, upper) and ``chord_height`` : (M,) the height
  of the level they share;

and a callable that returns one representative point for each node at a given height.

Two nodes that both span height L are an epsilon-mutex pair when they are in different
connected components of the structure clipped to the open band (L - eps, L + eps): every
path between them then leaves the band, so their directional concavity exceeds eps.
The levels L tested are the first ones where a pair can become mutex: just over eps above
each split, just over eps below each merge, and, when the structure has cycles (holes),
the middle of each split-merge span longer than 2 eps.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from . import _core

__all__ = ["critical_levels", "mutex_node_pairs", "directional_concavity", "tree_sides",
           "MARGIN"]

#: Levels are placed eps * (1 + MARGIN) from an event, so a pair found there has
#: concavity strictly above eps, and parts at exactly eps are accepted.
MARGIN = 1e-6


def critical_levels(structure, eps: float) -> tuple[np.ndarray, np.ndarray]:
    """Heights at which to look for mutex pairs, and the window of cut heights for each.

    A node with two or more neighbours above is a split at its top; with two or more
    below, a merge at its bottom. The window of a level runs from its event to the level:
    the cheapest cut separating the pairs found there lies in it (DESIGN.md section 3).
    With cycles (holes), the middle of each split-merge span longer than 2 eps is a level
    too; many splits and merges (pixel or voxel noise) make many nearly equal middles, so
    one level per eps / 4 of height is kept, with the union of their windows. Computed by
    the compiled core (``cpp/band.cpp``), which the planar sweeps use directly.

    Returns
    -------
    levels : (L,) float
    windows : (L, 2) float
        Lowest and highest height of the cuts that matter for each level.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> y = SimpleNamespace(node_lo=np.array([0., 1, 1]), node_hi=np.array([1., 3, 3]),
    ...                     adjacency=np.array([[0, 1], [0, 2]]))
    >>> levels, windows = critical_levels(y, 0.5)
    >>> levels.round(3), windows.round(3)
    (array([1.5]), array([[1. , 1.5]]))
    """
    levels, windows = _core.critical_levels(
        np.ascontiguousarray(structure.node_lo, dtype=float),
        np.ascontiguousarray(structure.node_hi, dtype=float),
        np.ascontiguousarray(structure.adjacency, dtype=np.int64).reshape(-1, 2),
        float(eps), MARGIN)
    return levels, windows


def mutex_node_pairs(
    structure,
    eps: float,
    representative: Callable[[np.ndarray, np.ndarray], np.ndarray],
    levels: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Representative point pairs that are epsilon-mutex for this height function.

    Parameters
    ----------
    structure
        A Reeb structure (see module docstring).
    eps : float
        Concavity bound, in the structure's height units.
    representative : callable
        ``representative(nodes, heights)`` returns a (K, D) array of points, one inside
        each node at its height.
    levels : (levels, windows), optional
        Heights to test and their cut windows; :func:`critical_levels` by default.
    Returns
    -------
    points_a, points_b : (P, D) float
        Pair p is (points_a[p], points_b[p]).
    windows : (P, 2) float
        Heights between which the cuts that matter for pair p lie.

    Notes
    -----
    The compiled core (``cpp/band.cpp``) runs one union-find per level over the
    adjacencies inside its band and the nodes crossing it: linear in what the bands hold.
    """
    levels, windows = critical_levels(structure, eps) if levels is None else levels
    levels = np.ascontiguousarray(levels, dtype=float)
    if len(levels) == 0:
        return np.empty((0, 2)), np.empty((0, 2)), np.empty((0, 2))
    level_of, first, second = _core.band_pairs(
        np.ascontiguousarray(structure.node_lo, dtype=float),
        np.ascontiguousarray(structure.node_hi, dtype=float),
        np.ascontiguousarray(structure.chord_height, dtype=float),
        np.ascontiguousarray(structure.adjacency, dtype=np.int64), levels, float(eps))
    if not len(first):
        return np.empty((0, 2)), np.empty((0, 2)), np.empty((0, 2))
    # One representative per (node, level) that takes part in a pair.
    keys = np.concatenate([level_of * len(structure.node_lo) + first,
                           level_of * len(structure.node_lo) + second])
    used, where = np.unique(keys, return_inverse=True)
    node, at = used % len(structure.node_lo), used // len(structure.node_lo)
    points = representative(node, levels[at])
    k = len(first)
    return points[where[:k]], points[where[k:]], np.asarray(windows)[level_of]


def directional_concavity(structure) -> float:
    """Largest directional concavity of a shape for one height function.

    For a split at height h_s, each branch above it reaches some top without coming back
    below h_s; two points at the same height in the two highest branches must dip to h_s
    to meet, so the split's concavity is the second-highest top minus h_s (merges the
    same way downwards). Branches that meet again above the split (around a hole) are one
    branch here, which makes this a lower bound for shapes with holes.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> u = SimpleNamespace(node_lo=np.array([0., 1, 1]), node_hi=np.array([1., 3, 2]),
    ...                     adjacency=np.array([[0, 1], [0, 2]]))
    >>> directional_concavity(u)
    1.0
    """
    return float(_core.directional_concavity(
        np.ascontiguousarray(structure.node_lo, dtype=float),
        np.ascontiguousarray(structure.node_hi, dtype=float),
        np.ascontiguousarray(structure.adjacency, dtype=np.int64).reshape(-1, 2)))


def tree_sides(n_nodes: int, lower: np.ndarray, upper: np.ndarray):
    """Depth-first tree of the adjacency graph, its Euler intervals, and its bridges.

    Returns the preorder position and subtree size of every node, for each adjacency the
    node on its far side (the child, for tree adjacencies), and whether it is a bridge (a
    tree adjacency that no cycle passes through). Node x is on the far side of a bridge
    j when ``preorder[far[j]] <= preorder[x] < preorder[far[j]] + size[far[j]]``.

    Examples
    --------
    >>> pos, size, far, bridge = tree_sides(4, np.array([0, 0, 1, 2]), np.array([1, 2, 3, 3]))
    >>> bridge.tolist()  # one cycle 0-1-3-2-0: no adjacency separates alone
    [False, False, False, False]
    >>> tree_sides(3, np.array([0, 0]), np.array([1, 2]))[3].tolist()
    [True, True]
    """
    pos, size, far, bridge = _core.tree_sides(
        int(n_nodes), np.ascontiguousarray(lower, dtype=np.int64),
        np.ascontiguousarray(upper, dtype=np.int64))
    if n_nodes and (pos < 0).any():
        raise ValueError("the level-set graph is not connected")
    return pos, size, far, bridge.view(bool)
