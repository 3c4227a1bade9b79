"""What every stage of one polygon's decomposition shares: the bounds, the directions,
the solver's settings, the clock and the statistics (:class:`Run`), and chosen chords
as groups of (segments, lengths, directions)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely

from ..clock import Clock
from ..cover import CoverRows, solve_cover
from .shape import PlanarShape

__all__ = ["Run", "COUNTS", "NO_CHORDS", "stack_chords", "DEPTH_SPACING", "PINCH_SNAP"]

#: Boundary sampling step for the depth check, as a fraction of epsilon (exact to half).
DEPTH_SPACING = 0.02
#: A polygon that touches itself is decomposed opened by about 1e-7 R at the pinch
#: (:func:`convexdecomp.planar.shape.sweepable_pieces`); cut ends this near (in R) to a
#: vertex of the polygon itself are carried onto it.
PINCH_SNAP = 1e-6
#: The statistics every run counts (from 0; a part decomposed anew adds its own).
COUNTS = ("rounds", "pairs", "milp_calls", "candidate_cuts", "unresolved_parts", "bisections")
#: An empty group of chords: (segments, lengths, directions).
NO_CHORDS = (np.empty((0, 2, 2)), np.empty(0), np.empty((0, 2)))


def stack_chords(groups: list[tuple]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One (segments, lengths, directions) from groups of chords."""
    segments, lengths, directions = (np.concatenate(c) for c in zip(*groups, strict=True))
    return segments, lengths, directions


@dataclass
class Run:
    """What every polygon of one decomposition shares: bounds, directions, solver
    settings, the clock and the statistics."""

    eps_abs: float
    limit: float
    directions: np.ndarray
    scale: float
    price: object
    method: str
    node_limit: int
    rounds: int
    clock: Clock
    stats: dict
    #: The slits a polygon with holes was opened along, (K, 2, 2), and how near to one an
    #: edge is one of its walls.
    walls: np.ndarray = field(default_factory=lambda: NO_CHORDS[0])
    wall_reach: float = 0.0
    #: The engine's decomposition of a polygon with holes (set by the engine, which
    #: bisection may not import), for a deep part around a hole.
    with_holes: object = None

    def __post_init__(self):
        for key in COUNTS:
            self.stats.setdefault(key, 0)

    @property
    def spacing(self) -> float:
        """The boundary sampling step of every depth measured."""
        return DEPTH_SPACING * self.eps_abs

    def wall_edges(self, shape: PlanarShape) -> np.ndarray:
        """(E,) bool: the edges of `shape` along a slit's walls. No candidate ends on one
        (except at the slit's ends, vertices of the polygon itself): such a cut would end
        in the middle of an opening chord, and the cover, finding it cheap, would cut the
        corners of the slit's ends instead of cutting across the ring as a part needs."""
        if len(self.walls) == 0:
            return np.zeros(len(shape.edges), dtype=bool)
        walls = shapely.union_all(shapely.linestrings(self.walls))
        near = shapely.dwithin(walls, shapely.points(shape.vertices), self.wall_reach)
        return near[shape.edges].all(axis=1)

    def cover(self, matrix: CoverRows, costs: np.ndarray, *, exact: bool,
              start: np.ndarray | None = None, relaxed=None):
        """One cover's solution (HiGHS runs counted), stopped by the user's deadline;
        `relaxed` as :func:`~convexdecomp.cover.solve_cover` takes it."""
        solution = solve_cover(matrix, costs, method=self.method, node_limit=self.node_limit,
                               exact=exact, start=start, deadline=self.clock.deadline,
                               relaxed=relaxed)
        self.stats["milp_calls"] += solution.stats["milp_calls"]
        return solution
