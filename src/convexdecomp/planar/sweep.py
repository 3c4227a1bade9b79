"""Exact Reeb structure of a polygon (with holes) for one height function.

For a direction d, let h = <p, d> (height) and u = <p, d_perp> (position along the level
line). Sort the vertices by height; between two consecutive vertex heights (a *slab*) the
set of boundary edges crossing the level line is fixed, so the level set is a fixed list of
intervals whose ends move linearly. Each (slab, interval) is a trapezoid, a *node* here.
Nodes of adjacent slabs that share a piece of the level line between them are joined by an
*adjacency*; the piece they share is a chord of the polygon, and each adjacency is exactly
one candidate cut (DESIGN.md section 2, planar backend, steps 1-2):

- an interval that passes a vertex level unchanged gives one full chord;
- at a split (merge) vertex the interval below (above) meets two intervals on the other
  side, one on each side of the vertex: the two half-chords ending at the vertex.

Cutting a chord removes exactly its adjacency. Where the adjacency graph is a tree (no
holes) every chord separates the polygon, and "is p on the far side of chord c" is an
ancestor test on that tree. Where it has cycles (holes), chords on a cycle separate
nothing alone; :attr:`Sweep.chord_is_bridge` says which chords do.

Heights are broken by u where they tie (a symbolic tilt of the direction), so each vertex
level holds one vertex event. Everything is vectorised over vertices, nodes and queries;
the only Python loops walk the adjacency tree once (O(nodes)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mutex import tree_sides

__all__ = ["Sweep", "build_sweep", "SweepError"]


class SweepError(RuntimeError):
    """Raised when floating-point ties make a sweep inconsistent (odd crossing count)."""


@dataclass(frozen=True, eq=False)
class Sweep:
    """The trapezoid/Reeb structure of one polygon for one direction.

    Attributes
    ----------
    direction : (2,) float
        Unit direction d of the height function.
    level : (L,) float
        Sorted vertex heights; slab k lies between ``level[k]`` and ``level[k+1]``.
    node_slab, node_left, node_right : (N,) int
        Slab of each node and the boundary edges bounding it on the left and right.
    node_start : (L,) int
        Nodes of slab k are ``node_start[k]:node_start[k+1]`` (sorted by u).
    adjacency : (M, 2) int
        Adjacent nodes (lower, upper); adjacency m is chord m.
    chord_level : (M,) int
        Index into ``level`` of the height of each chord.
    chord_segment : (M, 2, 2) float
        Chord end points in input coordinates.
    chord_length : (M,) float
    chord_is_bridge : (M,) bool
        True where cutting this chord alone splits the polygon in two.
    chord_far_node : (M,) int
        For a tree adjacency, the node whose subtree lies on the far side of the chord.
    chord_end_edge : (M, 2) int
        The boundary edge each chord end lies on (left end, right end).
    """

    direction: np.ndarray
    level: np.ndarray
    vertex_rank: np.ndarray
    edge_h0: np.ndarray
    edge_u0: np.ndarray
    edge_dh: np.ndarray
    edge_du: np.ndarray
    edge_rank_lo: np.ndarray
    edge_rank_hi: np.ndarray
    cross_start: np.ndarray
    cross_edge: np.ndarray
    node_slab: np.ndarray
    node_left: np.ndarray
    node_right: np.ndarray
    node_start: np.ndarray
    adjacency: np.ndarray
    chord_level: np.ndarray
    chord_segment: np.ndarray
    chord_length: np.ndarray
    chord_is_bridge: np.ndarray
    chord_far_node: np.ndarray
    chord_end_edge: np.ndarray
    preorder_pos: np.ndarray
    subtree_size: np.ndarray

    @property
    def perp(self) -> np.ndarray:
        """Unit vector along the level lines (d turned by +90 degrees)."""
        return np.array([-self.direction[1], self.direction[0]])

    @property
    def node_lo(self) -> np.ndarray:
        """Lower height of each node's slab."""
        return self.level[self.node_slab]

    @property
    def node_hi(self) -> np.ndarray:
        """Upper height of each node's slab."""
        return self.level[self.node_slab + 1]

    @property
    def chord_height(self) -> np.ndarray:
        """Height of each chord (adjacency)."""
        return self.level[self.chord_level]

    def edge_u_at(self, edges: np.ndarray, height: np.ndarray, level_pos: np.ndarray):
        """Position u where boundary edges meet the level line at `height`.

        `level_pos` is the fractional index in ``level`` of that height; it is used only
        for edges of zero height extent (exact ties), whose u is then interpolated by rank.
        """
        return _edge_u_at(self._edge_params, edges, height, level_pos)

    @property
    def _edge_params(self):
        return (self.edge_h0, self.edge_u0, self.edge_dh, self.edge_du,
                self.edge_rank_lo, self.edge_rank_hi)

    def node_interval(self, nodes: np.ndarray, height: np.ndarray) -> np.ndarray:
        """Interval (u_left, u_right) of each node's level set at `height`, shape (K, 2)."""
        pos = self.node_slab[nodes] + 0.5
        left = self.edge_u_at(self.node_left[nodes], height, pos)
        right = self.edge_u_at(self.node_right[nodes], height, pos)
        return np.column_stack([left, right])

    def to_xy(self, height: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Map (height, u) coordinates back to input coordinates, shape (K, 2)."""
        return np.multiply.outer(height, self.direction) + np.multiply.outer(u, self.perp)

    def locate(self, points: np.ndarray) -> np.ndarray:
        """Node containing each point, or -1 for points outside the polygon.

        Binary search on the levels, then a count of the slab's crossings left of the
        point (odd = inside). O(Q log L + Q * B) for B the most crossings in a slab.
        """
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        h = points @ self.direction
        u = points @ self.perp
        last = len(self.level) - 2
        slab = np.searchsorted(self.level, h, side="right") - 1
        valid = (h >= self.level[0]) & (h <= self.level[-1])
        slab = np.clip(slab, 0, last)
        start = self.cross_start[slab]
        count = self.cross_start[slab + 1] - start
        width = int(count.max()) if len(count) else 0
        offsets = np.arange(width)
        mask = offsets < count[:, None]
        index = np.where(mask, start[:, None] + offsets, 0)
        edges = self.cross_edge[index]
        u_edges = self.edge_u_at(edges, h[:, None], (slab + 0.5)[:, None])
        left = np.sum((u_edges < u[:, None]) & mask, axis=1)
        inside = valid & (left % 2 == 1)
        return np.where(inside, self.node_start[slab] + left // 2, -1)

    def chords_at(self, corners: np.ndarray, tolerance: float) -> np.ndarray:
        """(M,) bool: the chords of positive length with an end within `tolerance` of one
        of `corners` (K, 2): the chords out of those vertices."""
        gap = np.linalg.norm(self.chord_segment[:, None] - corners[None, :, None], axis=3)
        return (gap.min(axis=(1, 2)) <= tolerance) & (self.chord_length > 0)

    def far_side(self, nodes: np.ndarray, chords: np.ndarray) -> np.ndarray:
        """(Q, K) bool: node q lies on the far side of tree chord k (the subtree beyond it)."""
        pos = self.preorder_pos[np.maximum(nodes, 0)][:, None]
        far = self.chord_far_node[chords]
        lo = self.preorder_pos[far]
        hi = lo + self.subtree_size[far]
        return (pos >= lo) & (pos < hi)

    def separates(self, nodes_a: np.ndarray, nodes_b: np.ndarray,
                  chords: np.ndarray | None = None) -> np.ndarray:
        """(P, K) bool: chord k alone puts node a and node b of pair p on different sides.

        `chords` selects the chords to test (all by default).
        """
        if chords is None:
            chords = np.arange(len(self.chord_length))
        sep = self.far_side(nodes_a, chords) ^ self.far_side(nodes_b, chords)
        sep &= self.chord_is_bridge[chords][None, :]
        sep[(nodes_a < 0) | (nodes_b < 0)] = False
        return sep


def build_sweep(vertices: np.ndarray, edges: np.ndarray, direction: np.ndarray) -> Sweep:
    """Build the exact trapezoid/Reeb structure of a connected polygon for one direction.

    Parameters
    ----------
    vertices : (V, 2) float
        All ring vertices of one connected polygon (outer ring and holes).
    edges : (E, 2) int
        Boundary edges as vertex index pairs (each ring closed).
    direction : (2,) float
        Unit direction of the height function.

    Returns
    -------
    Sweep

    Notes
    -----
    O(V log V + C) for C the total number of (edge, slab) crossings.
    """
    direction = np.asarray(direction, dtype=float)
    perp = np.array([-direction[1], direction[0]])
    h = vertices @ direction
    u = vertices @ perp
    order = np.lexsort((u, h))
    rank = np.empty(len(h), dtype=np.int64)
    rank[order] = np.arange(len(h))
    level = h[order]

    rank_a, rank_b = rank[edges[:, 0]], rank[edges[:, 1]]
    low_vertex = np.where(rank_a < rank_b, edges[:, 0], edges[:, 1])
    high_vertex = np.where(rank_a < rank_b, edges[:, 1], edges[:, 0])
    rank_lo, rank_hi = np.minimum(rank_a, rank_b), np.maximum(rank_a, rank_b)
    h0, u0 = h[low_vertex], u[low_vertex]
    dh, du = h[high_vertex] - h0, u[high_vertex] - u0

    # Every (edge, slab) pair the edge crosses, ordered by slab then by u at mid-slab.
    counts = rank_hi - rank_lo
    cross_edge = np.repeat(np.arange(len(edges)), counts)
    first = np.repeat(np.cumsum(counts) - counts, counts)
    cross_slab = rank_lo[cross_edge] + (np.arange(len(cross_edge)) - first)
    mid = 0.5 * (level[cross_slab] + level[cross_slab + 1])
    params = (h0, u0, dh, du, rank_lo, rank_hi)
    u_mid = _edge_u_at(params, cross_edge, mid, cross_slab + 0.5)
    by_slab = np.lexsort((u_mid, cross_slab))
    cross_edge, cross_slab = cross_edge[by_slab], cross_slab[by_slab]
    per_slab = np.bincount(cross_slab, minlength=len(level) - 1)
    if np.any(per_slab % 2):
        raise SweepError("odd number of boundary crossings in a slab (degenerate ties)")
    cross_start = np.concatenate([[0], np.cumsum(per_slab)])

    node_slab = cross_slab[0::2]
    node_left, node_right = cross_edge[0::2], cross_edge[1::2]
    node_start = np.concatenate([[0], np.cumsum(per_slab // 2)])
    n_nodes = len(node_slab)

    # Nodes of slabs k and k+1 touch where they share their left or their right edge:
    # an edge passing a vertex level keeps its parity, so it bounds the same side.
    n_edges = len(edges)
    adjacency = []
    for side in (node_left, node_right):
        key = node_slab * n_edges + side
        order_key = np.argsort(key)
        sorted_key = key[order_key]
        target = (node_slab + 1) * n_edges + side
        at = np.minimum(np.searchsorted(sorted_key, target), n_nodes - 1)
        hit = sorted_key[at] == target
        adjacency.append(np.column_stack([np.nonzero(hit)[0], order_key[at[hit]]]))
    adjacency = np.unique(np.concatenate(adjacency), axis=0)
    lower, upper = adjacency[:, 0], adjacency[:, 1]
    chord_level = node_slab[upper]

    chord_h = level[chord_level]
    pos = chord_level.astype(float)
    # A chord ends where the inner of the two nodes' bounding edges meets its level.
    left_lo = _edge_u_at(params, node_left[lower], chord_h, pos)
    left_up = _edge_u_at(params, node_left[upper], chord_h, pos)
    right_lo = _edge_u_at(params, node_right[lower], chord_h, pos)
    right_up = _edge_u_at(params, node_right[upper], chord_h, pos)
    u_left = np.maximum(left_lo, left_up)
    u_right = np.maximum(np.minimum(right_lo, right_up), u_left)
    end_edge = np.column_stack([
        np.where(left_lo >= left_up, node_left[lower], node_left[upper]),
        np.where(right_lo <= right_up, node_right[lower], node_right[upper]),
    ])
    segment = np.stack(
        [np.outer(chord_h, direction) + np.outer(u_left, perp),
         np.outer(chord_h, direction) + np.outer(u_right, perp)],
        axis=1,
    )

    try:
        preorder_pos, subtree_size, far_node, is_bridge = tree_sides(n_nodes, lower, upper)
    except ValueError as exc:
        raise SweepError(str(exc)) from None
    return Sweep(
        direction=direction, level=level, vertex_rank=rank,
        edge_h0=h0, edge_u0=u0, edge_dh=dh, edge_du=du,
        edge_rank_lo=rank_lo, edge_rank_hi=rank_hi,
        cross_start=cross_start, cross_edge=cross_edge,
        node_slab=node_slab, node_left=node_left, node_right=node_right,
        node_start=node_start, adjacency=adjacency, chord_level=chord_level,
        chord_segment=segment, chord_length=u_right - u_left,
        chord_is_bridge=is_bridge, chord_far_node=far_node, chord_end_edge=end_edge,
        preorder_pos=preorder_pos, subtree_size=subtree_size,
    )


def _edge_u_at(params, edges, height, level_pos):
    """u of `edges` at `height` (see :meth:`Sweep.edge_u_at`); `params` are the edge arrays."""
    h0, u0, dh_all, du, rank_lo, rank_hi = params
    dh = dh_all[edges]
    flat = dh <= 0.0
    t = (height - h0[edges]) / np.where(flat, 1.0, dh)
    if flat.any():
        lo = rank_lo[edges]
        span = np.maximum(rank_hi[edges] - lo, 1)
        t = np.where(flat, (level_pos - lo) / span, t)
    return u0[edges] + np.clip(t, 0.0, 1.0) * du[edges]
