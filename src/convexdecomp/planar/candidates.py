"""The candidate cuts of one polygon without holes and the cover's rows over them
(DESIGN.md section 3, "Size"): for each mutex pair, the cheapest chord on each of its two
branches within the pair's height window, and the chords, in every direction, out of the
deepest point of each pocket deeper than epsilon (the short cuts; the best cut for a pair
seen in one direction is often a chord of another, as at the corner of an L).

The compiled core (``cpp/candidates.cpp``) holds the sweeps' candidate flags, the
columns, and every pair's node in every sweep (located once, kept across rounds); Python
adds the sweeps, with what each chord costs and which may not be cut.
"""

from __future__ import annotations

import numpy as np

from .. import _core
from .._core import NearestPoints
from ..cover import CoverRows
from ..memory import MemoryBudgetError, current_budget, format_bytes
from .shape import PlanarShape
from .sweep import Sweep

__all__ = ["Candidates", "COVER_ENTRY_BYTES", "ROW_BLOCK"]

#: Bytes one cover entry costs at its peak: its 32-bit column in the rows, in the rows as
#: they grow (a vector doubles) and in the reduction's transposed copy.
COVER_ENTRY_BYTES = 16
#: Pairs whose cover rows the compiled core builds at once (the deadline is checked
#: between blocks; a block of a detailed silhouette's rows takes about a second at most).
ROW_BLOCK = 2_000


class Candidates:
    """The candidate chords of `shape` over the sweeps added, and the cover's rows.

    Parameters
    ----------
    shape : PlanarShape
    tolerance : float
        How near a chord's end must be to a corner to be a chord out of it.
    cost : callable, optional
        ``cost(segments, lengths)``: what each chord costs the cover (its length).
    walls : (edges, ends, reach), optional
        No candidate may end on a slit's wall (but it may at the slit's ends): the wall
        edges, (E,) bool over ``shape.edges``, the slits' end points and how near is at
        one.

    Examples
    --------
    >>> from shapely.geometry import Polygon
    >>> ell = PlanarShape(Polygon([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]))
    >>> candidates = Candidates(ell, tolerance=1e-9)
    >>> candidates.add_direction(np.array([0.0, 1.0]))
    0
    >>> candidates.activate_from(np.array([[1.0, 1.0]]))  # the chord out of the notch
    >>> candidates.refresh()
    >>> candidates.segments.tolist()
    [[[1.0, 1.0], [0.0, 1.0]]]
    """

    def __init__(self, shape: PlanarShape, tolerance: float, cost=None,
                 walls: tuple[np.ndarray, np.ndarray, float] | None = None):
        self.shape = shape
        self.walls = walls or (np.zeros(len(shape.edges), dtype=bool), np.empty((0, 2)), 0.0)
        self.cost = cost  # None: the chords' lengths, which the core reads itself
        self._walled = bool(np.any(self.walls[0]))
        self.sweeps: list[Sweep] = []
        self.core = _core.Candidates(float(tolerance))
        self.refresh()

    def add_direction(self, direction: np.ndarray) -> int:
        """Index of `direction`, added unless one within 1e-6 rad is already there."""
        found = self.core.find_direction(float(direction[0]), float(direction[1]), 1e-6)
        if found >= 0:
            return found
        sweep = self.shape.sweep(direction)
        self.sweeps.append(sweep)
        if not self._walled and self.cost is None:  # most polygons: costs are lengths
            return self.core.add_sweep(sweep.core, None, None)
        wall_edges, wall_ends, reach = self.walls
        on_wall = wall_edges[sweep.chord_end_edge].ravel()  # which chord ends lie on a wall
        if len(wall_ends) and on_wall.any():
            ends = np.nonzero(on_wall)[0]
            distance, _ = NearestPoints(wall_ends).query(sweep.chord_segment.reshape(-1, 2)[ends])
            on_wall[ends[distance <= reach]] = False  # at a slit's end: a polygon vertex
        blocked = on_wall.reshape(-1, 2).any(axis=1)
        # A blocked chord costs infinity: the core picks the cheapest chord it may use.
        cost = sweep.chord_length if self.cost is None else np.asarray(
            self.cost(sweep.chord_segment, sweep.chord_length), dtype=float)
        return self.core.add_sweep(sweep.core, np.where(blocked, np.inf, cost), blocked)

    def activate_pairs(self, direction_index: np.ndarray, points_a: np.ndarray,
                       points_b: np.ndarray, windows: np.ndarray,
                       check=None) -> np.ndarray:
        """Make candidates of the cheapest chords that separate each pair within its
        height window, in the direction that found the pair: one on each of the pair's
        two branches (DESIGN.md section 2: the cheapest chord of an arc in a window).

        A pair that no chord of its window separates gets the cheapest chord of its
        direction that does. Returns which pairs some chord separates at all (a pair
        without one cannot be a row); `check` is called between directions.
        """
        return self.core.activate_pairs(
            np.ascontiguousarray(direction_index, dtype=np.int64), _points(points_a),
            _points(points_b), np.ascontiguousarray(windows, dtype=float), check).view(bool)

    def activate_from(self, points: np.ndarray) -> None:
        """Make candidates of the chords, in every direction, that start at the polygon
        vertex nearest to each point: the short cuts out of a pocket's deepest point
        (the chord along the pocket's own normal is often the best, and it is a level
        line of some other direction)."""
        if len(points):
            self.core.activate_from(_points(self.shape.nearest_vertices(points)))

    def refresh(self) -> None:
        """Freeze the current candidate list as columns (their order is the column order:
        sweep by sweep, chords by index)."""
        self.segments, self.lengths, self.costs, self.directions = self.core.refresh()

    def chosen(self, columns: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The chords of `columns`: (segments, lengths, directions)."""
        return self.segments[columns], self.lengths[columns], self.directions[columns]

    def rows(self, points_a: np.ndarray, points_b: np.ndarray,
             pairs: np.ndarray | None = None, check=None) -> tuple[CoverRows, np.ndarray]:
        """The cover's rows of `pairs` (indices into the pair arrays; all by default) by
        columns (the candidates in column order), and each of those pairs' row: a row
        lists the candidates that alone separate a pair (the bridges on its tree path in
        each candidate's own sweep); pairs in the same nodes of every sweep share a row.

        The pair arrays only ever grow by appending, and a sweep never changes, so the
        core locates each pair once per sweep and keeps its nodes for later rounds.
        """
        # The rows' size is known only as they are built: the core stops at the budget.
        max_entries = int(current_budget() // COVER_ENTRY_BYTES)
        try:
            indptr, indices, row_of = self.core.rows(
                _points(points_a), _points(points_b),
                None if pairs is None else np.ascontiguousarray(pairs, dtype=np.int64),
                max_entries, ROW_BLOCK, check)
        except _core.CoverTooLarge:
            n_pairs = len(points_a) if pairs is None else len(pairs)
            raise MemoryBudgetError(
                f"the cover's rows ({n_pairs:,} pairs x {self.core.n_columns:,} candidate "
                f"cuts) need more than the memory budget of "
                f"{format_bytes(current_budget())}; raise epsilon, or raise the budget "
                "(--max-memory, max_memory=)") from None
        return CoverRows(indptr, indices, self.core.n_columns), row_of

    def separated(self, points_a: np.ndarray, points_b: np.ndarray, columns: np.ndarray,
                  check=None) -> np.ndarray:
        """(P,) bool: the pairs that some of `columns` alone separates (per sweep, the
        nearest chosen bridge above either node: a few look-ups a pair)."""
        return self.core.separated(_points(points_a), _points(points_b),
                                   np.ascontiguousarray(columns, dtype=np.int64),
                                   check).view(bool)


def _points(points: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
