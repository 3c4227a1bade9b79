"""The decomposition of one connected polygon (DESIGN.md section 1): what a caller passes
and gets.

A polygon already within epsilon is one part. A polygon with holes has them opened first
(:mod:`convexdecomp.planar.holes`): the cheapest chords joining every ring into one tree
are cuts, and the polygon minus thin slits along them has no holes, so in what follows
every chord separates and every row is exact. Each piece then goes through the paper's
solve-verify loop (:mod:`convexdecomp.planar.rounds`), and a part it leaves too deep is
bisected (:mod:`convexdecomp.planar.bisection`). The whole polygon is split along all
the chosen chords, and its parts are joined across weak cuts, slid along chains
(:mod:`convexdecomp.planar.merging`) and their cuts refined
(:mod:`convexdecomp.planar.refine`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import Polygon

from ..clock import Clock
from ..costs import cut_cost
from ..cover import NODE_LIMIT
from ..metrics import depth_concavity
from ..mutex import MARGIN
from .bisection import bisect, bisect_deep_parts
from .cutting import face_depths
from .holes import SLIT_WIDTH, opening_chords, slit_open
from .merging import merge_parts, shift_joins
from .parts import cut_owners, to_polygons
from .perceptual import join_limits
from .refine import refine_cuts
from .rounds import solve_verify
from .run import DEPTH_SPACING, NO_CHORDS, PINCH_SNAP, Run, stack_chords
from .shape import PlanarShape, sweepable_pieces
from .transfer import carry_cuts

__all__ = ["PolygonDecomposition", "decompose_polygon", "carry_back"]

#: Default most solve-verify rounds on the whole polygon, before the parts still too deep
#: are decomposed on their own.
MAX_ROUNDS = 5


@dataclass
class PolygonDecomposition:
    """Parts and cuts of one connected polygon, with the solver's record."""

    parts: list[Polygon]
    part_depths: np.ndarray  # depth concavity of each part, input units
    cut_segments: np.ndarray
    cut_lengths: np.ndarray
    cut_directions: np.ndarray
    cut_sides: np.ndarray  # (cuts, 2) the parts on either side of each cut
    stats: dict = field(default_factory=dict)


def decompose_polygon(
    polygon: Polygon,
    eps_abs: float,
    directions: np.ndarray,
    *,
    scale: float,
    method: str = "ilp",
    node_limit: int = NODE_LIMIT,
    max_rounds: int | None = None,
    deadline: float | None = None,
    cost: str = "length",
    refine: bool = True,
    parts_mode: str = "epsilon",
) -> PolygonDecomposition:
    """Decompose one connected polygon into parts of depth concavity at most `eps_abs`.

    Parameters
    ----------
    polygon : shapely.Polygon
        Valid, connected, holes allowed.
    eps_abs : float
        Concavity bound in the polygon's units.
    directions : (t, 2) float
        Unit directions of the height functions.
    scale : float
        R of the whole object (for tolerances).
    method, node_limit
        Passed to :func:`convexdecomp.cover.solve_cover`.
    max_rounds : int
        Most solve-verify rounds.
    cost : {"length", "minima"}
        What a cut costs the cover (:mod:`convexdecomp.costs`); rows and verification
        do not depend on it.
    refine : bool
        Move the chosen cuts towards concave extremes while every part holds
        (:mod:`convexdecomp.planar.refine`); False keeps the cover's cuts.
    parts_mode : {"epsilon", "perceptual"}
        "perceptual" then joins parts across weak cuts
        (:mod:`convexdecomp.planar.perceptual`); the joined parts may exceed epsilon.
    deadline : float, optional
        A ``time.perf_counter()`` value; past it the run raises
        :class:`~convexdecomp.errors.DecompositionTimeout` at the end of the current stage.
    """
    clock = Clock(deadline)
    spacing = DEPTH_SPACING * eps_abs
    # Accept a part only if its sampled depth is within epsilon: the figure reported
    # (part_depth) uses the same sampler, and the true depth is within spacing / 2 of it.
    bound = eps_abs * (1 + MARGIN)
    limit = bound
    depth = depth_concavity(polygon, spacing)[0]
    clock.lap("verify")
    if depth <= limit:  # already convex enough: one part, nothing to sweep
        return PolygonDecomposition(
            parts=[shapely.orient_polygons(polygon)], part_depths=np.array([depth]),
            cut_segments=np.empty((0, 2, 2)), cut_lengths=np.empty(0),
            cut_directions=np.empty((0, 2)), cut_sides=np.empty((0, 2), dtype=int),
            stats={"rounds": 0, "pairs": 0, "deep_parts_left": 0, "seconds": clock.totals})
    shape = PlanarShape(polygon)
    # None for the default: the candidates then read each chord's length in the core.
    price = None if cost == "length" else cut_cost(cost, shape.vertices, shape.edges, eps_abs)
    pieces = [polygon]
    opened = NO_CHORDS
    width = SLIT_WIDTH * scale
    if shape.holes:
        opened = opening_chords(shape, directions, price)
        pieces = slit_open(shape.polygon, opened[0], width)
        # A part of the slit polygon and the same part of the polygon differ by half a
        # slit along its edge: hold the former to epsilon less that, so the latter holds.
        limit -= width
        clock.lap("holes")
    run = Run(eps_abs, limit, directions, scale, price, method, node_limit,
              max_rounds or MAX_ROUNDS, clock, {"holes_opened": len(opened[0])},
              walls=opened[0], wall_reach=3 * width)
    run.with_holes = lambda part: decompose_polygon(
        part, eps_abs, directions, scale=scale, method=method, node_limit=node_limit,
        max_rounds=run.rounds, deadline=deadline, cost=cost, refine=False)
    chosen = [opened]
    for piece in pieces:
        for simple in sweepable_pieces(piece, scale):
            chosen += _decompose_piece(run, simple)
    stats = run.stats
    segments, lengths, cut_dirs = stack_chords(chosen)
    # From here on the parts are rings (planar/parts.py); polygons only for the result.
    faces, part_depths, _, _ = face_depths(shape.polygon, segments, scale, spacing,
                                           extend=3 * width)
    parts = faces.parts()
    clock.lap("split")
    # A chord that ends on another chord or on a slit can fail to node when the whole
    # polygon is split at once, leaving a part no stage verified.
    parts, part_depths, chosen = bisect_deep_parts(run, parts, part_depths, chosen)
    segments, lengths, cut_dirs = stack_chords(chosen)
    parts, part_depths, stats["joined"] = merge_parts(
        parts, part_depths, segments, lengths, offset=1e-6 * scale, spacing=spacing,
        limit=bound)
    # Chains of parts (around a hole, along a limb) that hold with one part fewer once
    # their cuts slide along them.
    shifted = shift_joins(shape.vertices[shape.edges], parts, part_depths, segments,
                          lengths, cut_dirs, spacing=spacing, limit=bound, scale=scale)
    parts, part_depths = shifted.parts, shifted.depths
    segments, lengths, cut_dirs = shifted.segments, shifted.lengths, shifted.directions
    stats["joined"] += shifted.joined
    clock.lap("merge")
    if refine:
        refined = refine_cuts(parts, part_depths, segments, lengths, cut_dirs,
                              vertices=shape.vertices, edges=shape.edges, eps_abs=eps_abs,
                              spacing=spacing, limit=bound, scale=scale)
        parts, part_depths = refined.parts, refined.depths
        segments, lengths, cut_dirs = refined.segments, refined.lengths, refined.directions
        stats.update(cuts_refined=refined.moved, refine_shift=refined.shift / scale)
        clock.lap("refine")
    if parts_mode == "perceptual":
        limits = join_limits(segments, shape.vertices, shape.edges, eps_abs, bound,
                             1e-6 * scale)
        parts, part_depths, stats["perceptual_joins"] = merge_parts(
            parts, part_depths, segments, lengths, offset=1e-6 * scale, spacing=spacing,
            limit=limits)
        clock.lap("merge")
    return _finish(parts, part_depths, (segments, lengths, cut_dirs), run, bound)


def carry_back(polygon: Polygon, pieces: list[PolygonDecomposition], eps_abs: float,
               directions: np.ndarray, *, scale: float, reach: float,
               deadline: float | None = None, hold: bool = True) -> PolygonDecomposition:
    """Parts of `polygon` itself, from the decompositions of its working copy's pieces.

    The cuts are carried onto the boundary of `polygon` along their own lines
    (:func:`convexdecomp.planar.transfer.carry_cuts`), `polygon` is split along them, and
    each part's depth is measured on it. The copy's parts were held to epsilon and its
    boundary lies within the copy's deviation (1 % of epsilon) of the input's, so the parts
    mostly hold with the engine's slack; one that does not is bisected on `polygon` like
    any deep part. `hold` False (perceptual parts) keeps the parts as split.

    Examples
    --------
    >>> from convexdecomp.directions import half_circle_directions
    >>> u = Polygon([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)])
    >>> wiggly = Polygon([(0, 0), (1.5, -1e-4), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1),
    ...                   (1, 3), (0, 3)])
    >>> dirs = half_circle_directions(16)
    >>> copy = decompose_polygon(u, 0.5, dirs, scale=2.5)
    >>> exact = carry_back(wiggly, [copy], 0.5, dirs, scale=2.5, reach=1e-3)
    >>> len(exact.parts), abs(sum(p.area for p in exact.parts) - wiggly.area) < 1e-12
    (2, True)
    """
    clock = Clock(deadline)
    spacing = DEPTH_SPACING * eps_abs
    bound = eps_abs * (1 + MARGIN)
    run = Run(eps_abs, bound, directions, scale, None, "ilp", NODE_LIMIT, MAX_ROUNDS,
              clock, {})
    run.with_holes = lambda part: decompose_polygon(part, eps_abs, directions, scale=scale,
                                                    deadline=deadline, refine=False)
    segments, lengths, cut_dirs = stack_chords(
        [NO_CHORDS] + [(p.cut_segments, p.cut_lengths, p.cut_directions) for p in pieces])
    segments = carry_cuts(segments, polygon, reach, snap=PINCH_SNAP * scale)
    lengths = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
    faces, part_depths, _, _ = face_depths(polygon, segments, scale, spacing)
    parts = faces.parts()
    chosen = [(segments, lengths, cut_dirs)]
    if hold:
        parts, part_depths, chosen = bisect_deep_parts(run, parts, part_depths, chosen)
    clock.lap("carry")
    return _finish(parts, part_depths, stack_chords(chosen), run, bound)


def _finish(parts, part_depths, cuts, run: Run, bound: float) -> PolygonDecomposition:
    """The decomposition of `parts` (rings), with only the cuts that really separate
    two parts."""
    segments, lengths, cut_dirs = cuts
    ia, ib = cut_owners(parts, segments, 1e-6 * run.scale).T
    keep = (ia != ib) & (ia >= 0) & (ib >= 0)
    run.stats["deep_parts_left"] = int(np.sum(part_depths > bound))
    run.clock.lap("split")
    run.stats["seconds"] = run.clock.totals
    return PolygonDecomposition(
        parts=to_polygons(parts), part_depths=part_depths, cut_segments=segments[keep],
        cut_lengths=lengths[keep], cut_directions=cut_dirs[keep],
        cut_sides=np.column_stack([ia[keep], ib[keep]]).reshape(-1, 2), stats=run.stats,
    )


def _decompose_piece(run: Run, polygon: Polygon) -> list[tuple]:
    """Chosen chords (segments, lengths, directions), in groups, that cut `polygon`
    (no holes) into parts within epsilon.

    The whole polygon goes through the solve-verify loop, where the rows of a deep
    part's pairs can move every earlier cut, for at most ``rounds`` rounds. A part
    still too deep after that is bisected (:func:`convexdecomp.planar.bisection.bisect`).
    """
    if depth_concavity(polygon, run.spacing)[0] <= run.limit:
        return []
    chosen, deep_parts = solve_verify(run, polygon, run.rounds, run.eps_abs)
    out = [chosen]
    for part in deep_parts:
        for piece in sweepable_pieces(part, run.scale):
            out += bisect(run, piece)
    run.clock.lap("bisect")
    return out
