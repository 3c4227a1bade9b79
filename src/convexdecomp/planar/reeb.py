"""The Reeb graph of a polygon for one height function, as geometry to draw (paper fig. 3).

The sweep's trapezoids already are the Reeb graph, refined: a chain of trapezoids joined
one-to-one (each passes a vertex level into exactly one trapezoid) is one Reeb arc, and
the arcs meet at split and merge vertices (where one trapezoid meets two through the two
half-chords at the vertex) or end at the minima and maxima of the height.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from shapely.geometry import Polygon

from .shape import PlanarShape

__all__ = ["ReebGraph", "reeb_graph"]


@dataclass(frozen=True)
class ReebGraph:
    """Arcs (polylines through the middle of the level sets) and critical points.

    Attributes
    ----------
    direction : (2,) float
    arcs : list of (k, 2) float
        One polyline per Reeb arc, from its lowest to its highest point.
    critical_points : (c, 2) float
        Minima, maxima, split and merge vertices: the Reeb graph's nodes.
    """

    direction: np.ndarray
    arcs: list[np.ndarray]
    critical_points: np.ndarray


def reeb_graph(polygon: Polygon, direction, prune: float = 0.0) -> ReebGraph:
    """The Reeb graph of `polygon` for the height function along `direction`.

    Parameters
    ----------
    polygon : shapely.Polygon
    direction : (2,) float
        Unit direction of the height function.
    prune : float
        Drop leaf arcs (ending at a minimum or maximum) that span less height than this:
        the bumps of a traced pixel boundary, which hide the shape's structure in a figure.

    Examples
    --------
    >>> from shapely.geometry import Polygon
    >>> u = Polygon([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)])
    >>> graph = reeb_graph(u, (0.0, 1.0))
    >>> len(graph.arcs), len(graph.critical_points)  # a Y: base, two arms; 1 min, 2 max, 1 split
    (3, 4)
    """
    shape = PlanarShape(polygon)
    sweep = shape.sweep(np.asarray(direction, dtype=float))
    n = len(sweep.node_slab)
    lower, upper = sweep.adjacency[:, 0], sweep.adjacency[:, 1]
    ups = np.bincount(lower, minlength=n)  # adjacencies above each node
    downs = np.bincount(upper, minlength=n)
    one_to_one = (ups[lower] == 1) & (downs[upper] == 1)
    graph = coo_matrix((np.ones(one_to_one.sum()), (lower[one_to_one], upper[one_to_one])),
                       shape=(n, n))
    _, arc_of_node = connected_components(graph, directed=False)

    nodes = np.arange(n)
    lo, hi = sweep.node_lo, sweep.node_hi
    mid_lo = sweep.to_xy(lo, sweep.node_interval(nodes, lo).mean(axis=1))
    mid_hi = sweep.to_xy(hi, sweep.node_interval(nodes, hi).mean(axis=1))
    # The vertex where a branching adjacency's half-chord ends: the end shared by the two
    # half-chords of that split or merge.
    branch_point = np.full((n, 2, 2), np.nan)  # per node: point below, point above
    for m in np.nonzero(~one_to_one)[0]:
        a, b = lower[m], upper[m]
        point = _branch_vertex(sweep.chord_segment[m], sweep.chord_segment[
            _sibling(m, lower, upper, ups, downs)])
        branch_point[a, 1] = point
        branch_point[b, 0] = point

    arcs, leaf, plain_ends = [], [], []
    for arc in range(arc_of_node.max() + 1 if n else 0):
        members = nodes[arc_of_node == arc]
        members = members[np.argsort(sweep.node_slab[members])]
        first, last = members[0], members[-1]
        start = branch_point[first, 0] if downs[first] else mid_lo[first]
        end = branch_point[last, 1] if ups[last] else mid_hi[last]
        arcs.append(np.vstack([start, mid_hi[members[:-1]], end]))
        plain_ends.append((mid_lo[first], mid_hi[last]))
        leaf.append((downs[first] == 0 or ups[last] == 0) and hi[last] - lo[first] < prune)
    if any(leaf) and not all(leaf):
        keep = [k for k, drop in enumerate(leaf) if not drop]
        arcs, plain_ends = [arcs[k] for k in keep], [plain_ends[k] for k in keep]
    return _join_through_pruned(np.asarray(direction, dtype=float), arcs, plain_ends)


def _join_through_pruned(direction, arcs, plain_ends) -> ReebGraph:
    """Join the arcs that meet where a pruned bump used to branch off.

    Nodes are the arc ends met by one arc (extrema) or three (splits and merges). Where
    exactly two meet, one arriving from below and one leaving upwards, the pruned bump was
    the third: the two become one arc, run through the middle of the level set there
    rather than out to the bump's vertex.
    """
    if not arcs:
        return ReebGraph(direction, [], np.empty((0, 2)))
    ends = np.round(np.vstack([[a[0], a[-1]] for a in arcs]), 9)
    points, inverse, degree = np.unique(ends, axis=0, return_inverse=True,
                                        return_counts=True)
    inverse = inverse.reshape(-1, 2)
    arriving = {int(inverse[k, 1]): k for k in range(len(arcs))}
    leaving = {int(inverse[k, 0]): k for k in range(len(arcs))}
    joints = {p for p in np.nonzero(degree == 2)[0] if p in arriving and p in leaving}
    following = {arriving[p]: leaving[p] for p in joints}
    preceded = set(following.values())
    joined = []
    for k in range(len(arcs)):
        if k in preceded:
            continue
        chain, pieces = k, []
        while True:
            arc = arcs[chain].copy()
            if int(inverse[chain, 0]) in joints:
                arc[0] = plain_ends[chain][0]
            if int(inverse[chain, 1]) in joints:
                arc[-1] = plain_ends[chain][1]
            pieces.append(arc)
            if chain not in following:
                break
            chain = following[chain]
        joined.append(np.vstack(pieces))
    nodes = np.array([p for p in range(len(points)) if p not in joints], dtype=int)
    return ReebGraph(direction, joined, points[nodes])


def _sibling(m, lower, upper, ups, downs) -> int:
    """The other half-chord of the split or merge that adjacency `m` belongs to."""
    if ups[lower[m]] == 2:
        same = np.nonzero((lower == lower[m]) & (np.arange(len(lower)) != m))[0]
    else:
        same = np.nonzero((upper == upper[m]) & (np.arange(len(upper)) != m))[0]
    return int(same[0]) if len(same) else m


def _branch_vertex(segment: np.ndarray, other: np.ndarray) -> np.ndarray:
    """The end of `segment` nearest to `other` (the vertex two half-chords share)."""
    gaps = np.linalg.norm(segment[:, None, :] - other[None, :, :], axis=2)
    return segment[np.unravel_index(np.argmin(gaps), gaps.shape)[0]]
