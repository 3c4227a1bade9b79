"""Costs of candidate cuts: the objective the set cover minimises.

Only the objective changes with the cost; the rows (which pairs each cut separates), the
epsilon guarantee and the verification loop are the same for every cost.

- ``"length"`` (the paper, default): a cut costs its length.
- ``"minima"``: the *minima rule* (Hoffman & Richards 1984: people divide shapes at
  negative curvature minima of the boundary) combined with the *short-cut rule* (Singh,
  Seyranian & Hoffman 1999: of the cuts that would do, the shorter). A cut costs its length
  times ``1 - MINIMA_STRENGTH * (k(p) + k(q)) / 2``, where k of an end point is how concave
  the boundary is around it: the net turning of the boundary within epsilon of it along
  the boundary, clockwise counted positive, as a fraction of a right angle, clipped to
  [0, 1]. A cut between two deep concave corners thus costs (1 - MINIMA_STRENGTH) of its
  length; a cut ending on flat or convex boundary costs its full length. Net turning over
  a stretch of boundary cancels the zigzag of a traced pixel outline.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ._core import NearestPoints
from .errors import ParameterError

__all__ = ["COSTS", "MINIMA_STRENGTH", "cut_cost", "boundary_concavity", "concave_extremes",
           "end_concavity", "minima_price"]

COSTS = ("length", "minima")
#: How much cheaper a cut between two fully concave ends is (0: plain length).
MINIMA_STRENGTH = 0.8
#: Least concavity k of a concave extreme (a quarter of a right angle of net turning).
EXTREME_LEAST = 0.25


def check_cost(cost: str) -> str:
    if cost not in COSTS:
        raise ParameterError(f"cost {cost!r} is not known, must be one of {', '.join(COSTS)}")
    return cost


def boundary_concavity(vertices: np.ndarray, edges: np.ndarray, radius: float) -> np.ndarray:
    """Concavity k in [0, 1] of the boundary around each vertex (see the module notes).

    Parameters
    ----------
    vertices : (V, 2) float
        Ring vertices, rings oriented with the interior on the left (outer CCW, holes CW).
    edges : (V, 2) int
        Edge i runs from ``edges[i, 0]`` to ``edges[i, 1]``; every vertex starts one edge.
    radius : float
        Half-width, along the boundary, of the stretch whose turning is summed.

    Examples
    --------
    >>> square_notch = np.array([[0, 0], [3, 0], [3, 1], [2, 1], [2, 3], [0, 3]], float)
    >>> edges = np.column_stack([np.arange(6), (np.arange(6) + 1) % 6])
    >>> boundary_concavity(square_notch, edges, 0.1).round(2).tolist()  # (2, 1) is reflex
    [0.0, 0.0, 0.0, 1.0, 0.0, 0.0]
    """
    turn, arc = _turning(vertices, edges)
    concavity = np.zeros(len(vertices))
    for order, s, length in _rings(edges, arc):
        lo, hi = _windows(s, length, radius)
        cumulative = np.concatenate([[0.0], np.cumsum(np.tile(turn[order], 3))])
        net = cumulative[hi] - cumulative[lo]
        concavity[order] = np.clip(-net / (np.pi / 2), 0.0, 1.0)
    return concavity


def concave_extremes(vertices: np.ndarray, edges: np.ndarray, radius: float,
                     least: float = EXTREME_LEAST,
                     concavity: np.ndarray | None = None) -> np.ndarray:
    """Indices of the vertices at the boundary's concave extremes: where the concavity
    k (:func:`boundary_concavity`, over `radius`) is largest within `radius` along the
    boundary and at least `least`; of a run of vertices sharing the largest value, the
    middle one (a traced pixel outline has such plateaus). These are the negative
    curvature minima of the smoothed outline, where the minima rule places part ends.

    Examples
    --------
    >>> notch = np.array([[0, 0], [3, 0], [3, 1], [2, 1], [2, 3], [0, 3]], float)
    >>> edges = np.column_stack([np.arange(6), (np.arange(6) + 1) % 6])
    >>> concave_extremes(notch, edges, 0.1).tolist()
    [3]
    """
    if concavity is None:  # else the caller's boundary_concavity over the same radius
        concavity = boundary_concavity(vertices, edges, radius)
    _, arc = _turning(vertices, edges)
    found = []
    for order, s, length in _rings(edges, arc):
        k = concavity[order]
        n = len(order)
        lo, hi = _windows(s, length, radius)
        # Largest k over each window [lo, hi) at once (a sentinel closes the last one).
        bounds = np.column_stack([lo, hi]).ravel()
        peak = np.maximum.reduceat(np.append(np.tile(k, 3), 0.0), bounds)[::2]
        top = np.nonzero((k >= peak - 1e-12) & (k >= least))[0]
        if len(top) == 0:
            continue
        # Runs of consecutive top vertices (around the ring): keep each run's middle.
        breaks = np.nonzero(np.diff(top) != 1)[0]
        runs = np.split(top, breaks + 1)
        if len(runs) > 1 and runs[0][0] == 0 and runs[-1][-1] == n - 1:
            runs = [np.concatenate([runs[-1] - n, runs[0]]), *runs[1:-1]]
        found += [order[run[len(run) // 2] % n] for run in runs]
    return np.sort(np.array(found, dtype=int))


def _windows(s: np.ndarray, length: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """For each vertex of a ring (arc lengths `s`, ring `length`), the index range
    [lo, hi) of the vertices within `radius` along the ring, in three copies of the ring
    laid end to end (so that every window is one contiguous run)."""
    s3 = np.concatenate([s - length, s, s + length])
    return (np.searchsorted(s3, s - radius, side="left"),
            np.searchsorted(s3, s + radius, side="right"))


def minima_price(lengths: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """The minima cost of cuts: their `lengths` times ``1 - MINIMA_STRENGTH`` times the
    mean concavity k of their two `ends` ((M, 2) or (2M,), pairs in order).

    Examples
    --------
    >>> minima_price(np.array([1.0, 2.0]), np.array([[1.0, 1.0], [0.0, 0.5]])).round(3)
    array([0.2, 1.6])
    """
    mean = np.asarray(ends, dtype=float).reshape(-1, 2).mean(axis=1)
    return np.asarray(lengths, dtype=float) * (1.0 - MINIMA_STRENGTH * mean)


def _turning(vertices: np.ndarray, edges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Turning angle at each vertex (> 0 convex, < 0 reflex) and its outgoing edge's
    length."""
    nxt = edges[:, 1]
    prv = np.empty_like(nxt)
    prv[nxt] = edges[:, 0]
    incoming = vertices - vertices[prv]
    outgoing = vertices[nxt] - vertices
    turn = np.arctan2(incoming[:, 0] * outgoing[:, 1] - incoming[:, 1] * outgoing[:, 0],
                      (incoming * outgoing).sum(axis=1))
    return turn, np.linalg.norm(outgoing, axis=1)


def _rings(edges: np.ndarray, step: np.ndarray):
    """Each ring (a cycle of the edges) once: its vertices in order, the arc length at
    each, and its length."""
    nxt = edges[:, 1]
    # Rings as PlanarShape lists them: each a block of vertices in order, its last edge
    # back to its first (read at once; else the edges are followed one by one).
    ends = np.nonzero(nxt != np.arange(1, len(nxt) + 1))[0]
    starts = np.concatenate([[0], ends[:-1] + 1])
    if len(ends) and ends[-1] == len(nxt) - 1 and np.array_equal(nxt[ends], starts):
        for start, end in zip(starts.tolist(), ends.tolist(), strict=True):
            order = np.arange(start, end + 1)
            s = np.concatenate([[0.0], np.cumsum(step[order])])
            yield order, s[:-1], s[-1]
        return
    seen = np.zeros(len(nxt), dtype=bool)
    for start in range(len(nxt)):
        if seen[start]:
            continue
        order = [start]
        while nxt[order[-1]] != start:
            order.append(nxt[order[-1]])
        order = np.array(order)
        seen[order] = True
        s = np.concatenate([[0.0], np.cumsum(step[order])])
        yield order, s[:-1], s[-1]


def cut_cost(cost: str, vertices: np.ndarray, edges: np.ndarray,
             eps_abs: float) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """A function (segments (M, 2, 2), lengths (M,)) -> cost (M,) for one polygon.

    Examples
    --------
    >>> square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    >>> edges = np.column_stack([np.arange(4), (np.arange(4) + 1) % 4])
    >>> f = cut_cost("length", square, edges, 0.1)
    >>> f(np.zeros((1, 2, 2)), np.array([2.0])).tolist()
    [2.0]
    """
    check_cost(cost)
    if cost == "length":
        return lambda segments, lengths: np.asarray(lengths, dtype=float)
    concavity = boundary_concavity(vertices, edges, eps_abs)
    tree = NearestPoints(vertices)

    def minima(segments: np.ndarray, lengths: np.ndarray) -> np.ndarray:
        if len(lengths) == 0:
            return np.asarray(lengths, dtype=float)
        # An end in the middle of a long edge is on straight boundary, whatever the
        # edge's corners are.
        ends = end_concavity(np.asarray(segments).reshape(-1, 2), tree, concavity, eps_abs)
        return minima_price(lengths, ends)

    return minima


def end_concavity(points: np.ndarray, tree: NearestPoints, concavity: np.ndarray,
                  within: float) -> np.ndarray:
    """Concavity k of the boundary at each point: that of the nearest vertex (`tree`, a
    :class:`~convexdecomp._core.NearestPoints` of the vertices), if one is within
    `within`, else 0.

    Examples
    --------
    >>> tree = NearestPoints(np.array([[0.0, 0.0], [1.0, 0.0]]))
    >>> end_concavity(np.array([[0.0, 0.1], [0.5, 0.0]]), tree, np.array([1.0, 0.5]),
    ...               0.2).tolist()
    [1.0, 0.0]
    """
    distance, nearest = tree.query(np.asarray(points, dtype=float).reshape(-1, 2))
    return np.where(distance <= within, concavity[nearest], 0.0)
