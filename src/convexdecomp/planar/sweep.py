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
level holds one vertex event. The structure is built, and points located in it, by the
compiled core (``cpp/sweep.cpp``): crossings are ordered in floating point and, where two
are too close for that, by the exact orientation of their end points (Shewchuk's adaptive
predicate); what still cannot be ordered raises :class:`SweepError`, never a wrong node.
"""

from __future__ import annotations

import numpy as np

from .. import _core
from .._core import SweepError

__all__ = ["Sweep", "build_sweep", "SweepError"]

#: The arrays of a sweep, as the compiled core holds them (read-only views).
_FIELDS = (
    "level", "vertex_rank", "edge_h0", "edge_u0", "edge_dh", "edge_du", "edge_rank_lo",
    "edge_rank_hi", "cross_start", "cross_edge", "node_slab", "node_left", "node_right",
    "node_start", "adjacency", "chord_level", "chord_segment", "chord_length",
    "chord_is_bridge", "chord_far_node", "chord_end_edge", "preorder_pos", "subtree_size",
)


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

    def __init__(self, core: _core.Sweep, direction: np.ndarray):
        self.core = core
        self.direction = direction

    def __getattr__(self, name: str):
        # The core's arrays are viewed on first use only: most sweeps of a round are
        # read by the compiled core alone, and 23 views a sweep were 7 ms a silhouette.
        if name not in _FIELDS:
            raise AttributeError(f"'Sweep' object has no attribute {name!r}")
        value = getattr(self.core, name)
        if name == "chord_is_bridge":
            value = value.view(bool)
        self.__dict__[name] = value
        return value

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
        edges, height, level_pos = np.broadcast_arrays(edges, height, level_pos)
        u = _core.edge_u_at(self.core, np.ascontiguousarray(edges, dtype=np.int64).ravel(),
                            np.ascontiguousarray(height, dtype=float).ravel(),
                            np.ascontiguousarray(level_pos, dtype=float).ravel())
        return u.reshape(edges.shape)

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

        Binary search on the levels, then on the slab's crossings (odd count on the left
        = inside). O(Q log V).
        """
        points = np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
        return _core.locate(self.core, points)

    def chords_at(self, corners: np.ndarray, tolerance: float) -> np.ndarray:
        """(M,) bool: the chords of positive length with an end within `tolerance` of one
        of `corners` (K, 2): the chords out of those vertices."""
        corners = np.ascontiguousarray(corners, dtype=float).reshape(-1, 2)
        return _core.chords_at(self.core, corners, float(tolerance)).view(bool)

    def separates(self, nodes_a: np.ndarray, nodes_b: np.ndarray,
                  chords: np.ndarray | None = None) -> np.ndarray:
        """(P, K) bool: chord k alone puts node a and node b of pair p on different sides
        (a bridge on their tree path, as the compiled core finds the cover's rows).

        `chords` selects the chords to test (all by default).
        """
        chords = np.arange(len(self.chord_length)) if chords is None else np.asarray(chords)
        column_of = np.full(len(self.chord_length), -1, dtype=np.int64)
        column_of[chords] = np.arange(len(chords))
        indptr, indices, row_of = _core.cover_rows(
            [self.core], [np.ascontiguousarray(nodes_a, dtype=np.int64)],
            [np.ascontiguousarray(nodes_b, dtype=np.int64)], [column_of], len(chords),
            len(nodes_a) * len(chords))  # at most every entry: no budget to stop at
        out = np.zeros((len(indptr) - 1, len(chords)), dtype=bool)
        out[np.repeat(np.arange(len(out)), np.diff(indptr)), indices] = True
        return out[row_of]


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

    Raises
    ------
    SweepError
        Where ties make the structure inconsistent (the caller turns the direction).

    Notes
    -----
    O(V log V + C) for C the total number of (edge, slab) crossings.
    """
    direction = np.asarray(direction, dtype=float)
    core = _core.build_sweep(np.ascontiguousarray(vertices, dtype=float),
                             np.ascontiguousarray(edges, dtype=np.int64),
                             float(direction[0]), float(direction[1]))
    return Sweep(core, direction)
