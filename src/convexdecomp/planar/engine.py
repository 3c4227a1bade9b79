"""The decomposition loop for one connected polygon (DESIGN.md section 1, steps 1-6).

0. A polygon already within epsilon is one part. A polygon with holes has them opened
   first (:mod:`convexdecomp.planar.holes`): the cheapest chords joining every ring into
   one tree are cuts, and the polygon minus thin slits along them has no holes, so in
   what follows every chord separates and every row is exact.
1. Sweep the polygon in the base directions and the hull-edge normals of its pockets
   deeper than epsilon (so that the first round already sees them); collect the
   epsilon-mutex pairs (band test) and candidate chords.
2. Rows: for each pair, the chords that alone separate it (side tests in each chord's own
   sweep, an ancestor test on its trapezoid tree).
3. Solve the set cover.
4. Split the polygon along the chosen chords and verify: a part whose depth concavity
   exceeds epsilon is swept again on its own, in every direction plus the normal of its
   deepest pocket's hull edge (also added to the directions of the whole polygon, with its
   chords); its mutex pairs become rows, each one violated by the current cuts (its two
   points lie in one part). Repeat until no part is too deep, or stop at once, and say so,
   when a deep part yields no new row.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import Polygon

from .. import _core
from ..clock import Clock
from ..costs import cut_cost
from ..cover import NODE_LIMIT, CoverRows, solve_cover
from ..directions import direction_of_normal
from ..metrics import deep_pockets, depth_concavity
from ..mutex import MARGIN
from .candidates import Candidates
from .cutting import chord_sides, part_index, split_polygon, split_with_depths
from .holes import SLIT_WIDTH, opening_chords, slit_open
from .merging import merge_parts, shift_joins
from .perceptual import join_limits
from .pockets import pocket_pairs
from .refine import refine_cuts
from .shape import PlanarShape, sweepable_pieces
from .sweep import SweepError
from .transfer import carry_cuts

__all__ = ["PolygonDecomposition", "decompose_polygon", "carry_back", "shape_mutex_pairs"]

#: Boundary sampling step for the depth check, as a fraction of epsilon (exact to half).
DEPTH_SPACING = 0.02
#: Default most solve-verify rounds on the whole polygon, before the parts still too deep
#: are decomposed on their own.
MAX_ROUNDS = 5
#: Most levels of bisecting a deep part.
MAX_LOCAL_DEPTH = 12
#: A part found deeper than epsilon is swept again with this smaller bound, so that the
#: cuts its pairs call for leave a margin instead of landing just short again.
VERIFY_FACTOR = 0.85
#: Pocket pairs (:mod:`convexdecomp.planar.pockets`) are found with this smaller bound:
#: cuts placed one such sub-arc apart then leave every part a margin below epsilon.
POCKET_FACTOR = 0.95
#: A part's edges along a cut are level lines of the cut's direction: swept in it, the
#: two ends tie, and a rounding decided whether a reflex end was a split (and so which
#: pairs the part had: the same shape moved or scaled got other parts). A deep part is
#: swept in the directions turned by this much (radians), where nothing ties; its pairs
#: serve the untouched directions of the whole polygon all the same.
PART_TURN = 1e-5
#: A polygon that touches itself is decomposed opened by about 1e-7 R at the pinch
#: (:func:`convexdecomp.planar.shape.sweepable_pieces`); cut ends this near (in R) to a
#: vertex of the polygon itself are carried onto it.
PINCH_SNAP = 1e-6
#: A cover of more pairs than this starts from this many of them, spread evenly, and
#: takes the rest only where its cuts leave them unseparated (row generation).
WORKING_PAIRS = 3_000
#: Pairs added to a cover's working set at once, at least (or half the working set).
ROW_BATCH = 1_000
#: An empty group of chords: (segments, lengths, directions).
_NO_CHORDS = (np.empty((0, 2, 2)), np.empty(0), np.empty((0, 2)))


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


def shape_mutex_pairs(shape: PlanarShape, directions, eps: float, check=lambda: None):
    """Epsilon-mutex point pairs of `shape` over all `directions` (`check` is called
    between directions: the deadline).

    Returns
    -------
    points_a, points_b : (P, 2) float
    windows : (P, 2) float
        Height window (in its direction) of the cuts that matter for each pair.
    direction_index : (P,) int
        Index into `directions` of the height function that found each pair.
    """
    found = []
    for k, d in enumerate(directions):
        check()
        # Critical levels, band pairs, a point at the middle of each node's interval,
        # and of the nodes crossing a level only the pairs of neighbours along it: at a
        # level crossing k branches that are all apart, the k - 1 neighbours' pairs
        # instead of all k (k - 1) / 2 (a jagged outline has hundreds of branches at a
        # level, and its rows grew with the cube of its pockets). A part that keeps two
        # branches apart only through a third one cut out between them is too deep, and
        # verification gives it pairs of its own.
        a, b, w = _core.sweep_mutex_pairs(shape.sweep(d).core, float(eps), MARGIN)
        found.append((a, b, w, np.full(len(a), k)))
    if not shape.holes:  # and the pairs along its pockets' arcs, each in its nearest one
        found.append(pocket_pairs(shape.polygon, eps, np.asarray(directions), POCKET_FACTOR))
    return tuple(np.concatenate(parts) for parts in zip(*found, strict=True))


def _turned(directions, angle: float) -> np.ndarray:
    """`directions` (unit vectors) turned by `angle` radians."""
    c, s = np.cos(angle), np.sin(angle)
    # Elementwise, not a matrix product: BLAS may fuse the multiply-adds, and which it
    # does depends on the processor (and its worker threads then spin on the cores).
    d = np.asarray(directions, dtype=float).reshape(-1, 2)
    return np.column_stack([d[:, 0] * c - d[:, 1] * s, d[:, 0] * s + d[:, 1] * c])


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
    price = cut_cost(cost, shape.vertices, shape.edges, eps_abs)
    pieces = [polygon]
    opened = _NO_CHORDS
    width = SLIT_WIDTH * scale
    if shape.holes:
        opened = opening_chords(shape, directions, price)
        pieces = slit_open(shape.polygon, opened[0], width)
        # A part of the slit polygon and the same part of the polygon differ by half a
        # slit along its edge: hold the former to epsilon less that, so the latter holds.
        limit -= width
        clock.lap("holes")
    run = _Run(eps_abs, limit, directions, scale, price, method, node_limit,
               max_rounds or MAX_ROUNDS, clock, {"holes_opened": len(opened[0])},
               walls=opened[0], wall_reach=3 * width)
    chosen = [opened]
    for piece in pieces:
        for simple in sweepable_pieces(piece, scale):
            chosen += run.decompose(simple)
    stats = run.stats
    segments, lengths, cut_dirs = _stack(chosen)
    parts, part_depths, _, _ = split_with_depths(shape.polygon, segments, scale, spacing,
                                                 extend=3 * width)
    clock.lap("split")
    # A chord that ends on another chord or on a slit can fail to node when the whole
    # polygon is split at once, leaving a part no stage verified.
    parts, part_depths, chosen = run.hold(parts, part_depths, chosen)
    segments, lengths, cut_dirs = _stack(chosen)
    parts, part_depths, stats["joined"] = merge_parts(
        parts, part_depths, segments, lengths, offset=1e-6 * scale, spacing=spacing,
        limit=bound)
    # Chains of parts (around a hole, along a limb) that hold with one part fewer once
    # their cuts slide along them.
    shifted = shift_joins(shape.polygon, parts, part_depths, segments, lengths, cut_dirs,
                          spacing=spacing, limit=bound, scale=scale)
    parts, part_depths = shifted.parts, shifted.depths
    segments, lengths, cut_dirs = shifted.segments, shifted.lengths, shifted.directions
    stats["joined"] += shifted.joined
    clock.lap("merge")
    if refine:
        refined = refine_cuts(shape.polygon, parts, part_depths, segments, lengths, cut_dirs,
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
    run = _Run(eps_abs, bound, directions, scale, None, "ilp", NODE_LIMIT, MAX_ROUNDS,
               clock, {})
    segments, lengths, cut_dirs = _stack(
        [_NO_CHORDS] + [(p.cut_segments, p.cut_lengths, p.cut_directions) for p in pieces])
    segments = carry_cuts(segments, polygon, reach, snap=PINCH_SNAP * scale)
    lengths = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
    parts, part_depths, _, _ = split_with_depths(polygon, segments, scale, spacing)
    chosen = [(segments, lengths, cut_dirs)]
    if hold:
        parts, part_depths, chosen = run.hold(parts, part_depths, chosen)
    clock.lap("carry")
    return _finish(parts, part_depths, _stack(chosen), run, bound)


def _finish(parts, part_depths, cuts, run: _Run, bound: float) -> PolygonDecomposition:
    """The decomposition, with only the cuts that really separate two parts."""
    segments, lengths, cut_dirs = cuts
    side_a, side_b = chord_sides(segments, 1e-6 * run.scale)
    ia, ib = part_index(parts, side_a), part_index(parts, side_b)
    keep = (ia != ib) & (ia >= 0) & (ib >= 0)
    run.stats["deep_parts_left"] = int(np.sum(part_depths > bound))
    run.clock.lap("split")
    run.stats["seconds"] = run.clock.totals
    return PolygonDecomposition(
        parts=parts, part_depths=part_depths, cut_segments=segments[keep],
        cut_lengths=lengths[keep], cut_directions=cut_dirs[keep],
        cut_sides=np.column_stack([ia[keep], ib[keep]]).reshape(-1, 2), stats=run.stats,
    )


def _stack(groups: list[tuple]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One (segments, lengths, directions) from groups of chords."""
    segments, lengths, directions = (np.concatenate(c) for c in zip(*groups, strict=True))
    return segments, lengths, directions


@dataclass
class _Run:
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
    walls: np.ndarray = field(default_factory=lambda: _NO_CHORDS[0])
    wall_reach: float = 0.0

    def __post_init__(self):
        for key in ("rounds", "pairs", "milp_calls", "candidate_cuts", "unresolved_parts",
                    "bisections"):
            self.stats.setdefault(key, 0)

    def decompose(self, polygon: Polygon) -> list[tuple]:
        """Chosen chords (segments, lengths, directions), in groups, that cut `polygon`
        (no holes) into parts within epsilon.

        The whole polygon goes through the solve-verify loop, where the rows of a deep
        part's pairs can move every earlier cut, for at most ``rounds`` rounds. A part
        still too deep after that is bisected (:meth:`bisect`).
        """
        spacing = DEPTH_SPACING * self.eps_abs
        if depth_concavity(polygon, spacing)[0] <= self.limit:
            return []
        chosen, deep_parts = self._solve_verify(polygon, self.rounds, self.eps_abs)
        out = [chosen]
        for part in deep_parts:
            for piece in sweepable_pieces(part, self.scale):
                out += self.bisect(piece)
        self.clock.lap("bisect")
        return out

    def hold(self, parts: list[Polygon], depths: np.ndarray, chosen: list[tuple]):
        """`parts` with each one deeper than the limit bisected until it holds: the parts
        (exactly as bisection judged them, largest first), their depths and `chosen` with
        the bisecting chords added."""
        if not np.any(depths > self.limit):
            return parts, depths, chosen
        kept: list[Polygon] = []
        for part, part_depth in zip(parts, depths, strict=True):
            if part_depth <= self.limit:
                kept.append(part)
                continue
            chosen = chosen + self.bisect(part, pieces=kept)
        kept.sort(key=lambda p: -p.area)
        spacing = DEPTH_SPACING * self.eps_abs
        self.clock.lap("bisect")
        return kept, np.array([depth_concavity(p, spacing)[0] for p in kept]), chosen

    def bisect(self, part: Polygon, level: int = 0,
               pieces: list[Polygon] | None = None) -> list[tuple]:
        """Cut a deep part in two by the shortest chord out of its deepest point after
        which both sides hold, or else the one that leaves the shallower worst side, and
        go on with any side still too deep.

        The chords tried are those out of the part's vertex nearest its deepest boundary
        point, in every direction and along its pocket's normal: the short cuts of that
        pocket. Each is judged by the exact depth of the two sides, so this converges
        where sampled mutex pairs would need many rounds (a ring's arcs near epsilon).
        `pieces`, if given, receives the resulting parts, exactly as they were judged.
        """
        spacing = DEPTH_SPACING * self.eps_abs
        depth, point, normal = depth_concavity(part, spacing)
        if depth <= self.limit:
            if pieces is not None:
                pieces.append(part)
            return []
        self.stats["bisections"] += 1
        shape = PlanarShape(part)
        corner = shape.nearest_vertices(point)
        tried = []
        directions = np.vstack([self.directions, direction_of_normal(normal)[None]])
        for d in directions:
            try:
                sweep = shape.sweep(d)
            except SweepError:
                continue
            for k in np.nonzero(sweep.chords_at(corner, 1e-9 * self.scale))[0]:
                tried.append((float(sweep.chord_length[k]), sweep.chord_segment[k],
                              sweep.direction))
        tried.sort(key=lambda t: t[0])
        best = None
        for length, segment, direction in tried:
            self.clock.check("bisect")
            sides, depths, _, _ = split_with_depths(shape.polygon, segment[None], self.scale,
                                                    spacing)
            if len(sides) != 2:
                continue
            depths = depths.tolist()
            if best is None or max(depths) < best[0]:
                best = (max(depths), length, segment, direction, sides, depths)
            if max(depths) <= self.limit:
                break
        if best is None or best[0] >= depth or level >= MAX_LOCAL_DEPTH:
            return self._on_its_own(shape.polygon, pieces)
        _, length, segment, direction, sides, depths = best
        out = [(segment[None], np.array([length]), direction[None])]
        for side, side_depth in zip(sides, depths, strict=True):
            if side_depth <= self.limit:
                if pieces is not None:
                    pieces.append(side)
                continue
            work = sweepable_pieces(side, self.scale)
            if len(work) == 1 and work[0] is side:
                out += self.bisect(side, level + 1, pieces)
                continue
            # A side that touches itself is bisected opened at the pinch (by 1e-7 R);
            # its pieces are then the side itself split along those chords.
            found = [c for piece in work for c in self.bisect(piece, level + 1)]
            out += found
            if pieces is not None:
                cuts = _stack([_NO_CHORDS, *found])[0]
                snap = PINCH_SNAP * self.scale
                pieces += split_polygon(side, carry_cuts(cuts, side, snap, snap), self.scale)
        return out

    def _on_its_own(self, part: Polygon, pieces: list[Polygon] | None) -> list[tuple]:
        """Cuts of a part that no chord out of its deepest point improves: the whole loop
        on the part alone (its own pairs, candidates and cover). Measured, a 640-vertex
        jagged star left one such part 1.2 epsilon deep, which the loop cuts in three.
        A part that does not hold even so is kept as it is and counted in
        ``unresolved_parts``."""
        chosen, deep = (_NO_CHORDS, [part])
        if self.rounds > 0:
            chosen, deep = self._solve_verify(part, self.rounds, self.eps_abs)
        if deep:
            self.stats["unresolved_parts"] += 1
            if pieces is not None:
                pieces.append(part)
            return []
        if pieces is not None:
            pieces += split_polygon(part, chosen[0], self.scale)
        return [chosen]

    def _wall_edges(self, shape: PlanarShape) -> np.ndarray:
        """(E,) bool: the edges of `shape` along a slit's walls. No candidate ends on one
        (except at the slit's ends, vertices of the polygon itself): such a cut would end
        in the middle of an opening chord, and the cover, finding it cheap, would cut the
        corners of the slit's ends instead of cutting across the ring as a part needs."""
        if len(self.walls) == 0:
            return np.zeros(len(shape.edges), dtype=bool)
        walls = shapely.union_all(shapely.linestrings(self.walls))
        near = shapely.dwithin(walls, shapely.points(shape.vertices), self.wall_reach)
        return near[shape.edges].all(axis=1)

    def _cover(self, matrix: CoverRows, costs: np.ndarray, *, exact: bool,
               start: np.ndarray | None = None):
        """One cover's solution (HiGHS runs counted), stopped by the user's deadline."""
        solution = solve_cover(matrix, costs, method=self.method, node_limit=self.node_limit,
                               exact=exact, start=start, deadline=self.clock.deadline)
        self.stats["milp_calls"] += solution.stats["milp_calls"]
        return solution

    def _exact(self, shape: PlanarShape, cover: _RoundCover, candidates: Candidates,
               rounded, chosen: tuple):
        """The cover's exact solution over the final rows, started from the round's
        rounding `rounded` (whose cuts `chosen` left every part within the limit): kept
        when it is cheaper and its parts hold too, else the rounding stands."""
        if rounded.optimal or self.method != "ilp":
            return chosen, rounded
        solution = self._cover(cover.built, candidates.costs, exact=True,
                               start=rounded.chosen)
        self.clock.lap("solve")
        if solution.cost >= rounded.cost * (1 - 1e-9):
            return chosen, rounded
        if len(cover.unseparated(solution.chosen)):  # pairs outside the working set too
            return chosen, rounded
        exact = candidates.chosen(solution.chosen)
        spacing = DEPTH_SPACING * self.eps_abs
        self.clock.check("verify")
        _, depths, _, _ = split_with_depths(shape.polygon, exact[0], self.scale, spacing)
        self.clock.lap("verify")
        if np.any(depths > self.limit):
            return chosen, rounded
        return exact, solution

    def _solve_verify(self, polygon: Polygon, rounds: int, eps_pairs: float):
        """The paper's loop on one polygon without holes: the chosen chords and the
        parts still deeper than epsilon when it stops."""
        clock, eps_abs, scale = self.clock, self.eps_abs, self.scale
        spacing = DEPTH_SPACING * eps_abs
        shape = PlanarShape(polygon)
        candidates = Candidates(shape, tolerance=1e-9 * scale, cost=self.price,
                                 walls=(self._wall_edges(shape), self.walls.reshape(-1, 2),
                                        self.wall_reach))
        for d in self.directions:
            candidates.add_direction(d)
        normals, deepest = deep_pockets(polygon, spacing, eps_abs)
        for normal in normals:
            candidates.add_direction(direction_of_normal(normal))
        candidates.activate_from(deepest)
        clock.lap("sweep")
        pairs_a, pairs_b, windows, found_in = shape_mutex_pairs(
            shape, [s.direction for s in candidates.sweeps], eps_pairs,
            lambda: clock.check("pairs"))
        usable = candidates.activate_pairs(found_in, pairs_a, pairs_b, windows,
                                           lambda: clock.check("pairs"))
        pairs_a, pairs_b = pairs_a[usable], pairs_b[usable]
        clock.lap("pairs")
        chosen = _NO_CHORDS
        deep_parts: list[Polygon] = []
        working = _first_working_set(len(pairs_a))
        for round_index in range(rounds):
            self.stats["rounds"] += 1
            candidates.refresh()
            # A round's cover only has to show which parts are still too deep, and its
            # cuts are thrown away when rows are added: the LP and its roundings do.
            cover = _RoundCover(self, candidates, pairs_a, pairs_b, working)
            solution = cover.solve()
            chosen = candidates.chosen(solution.chosen)
            parts, depths, points, normals = split_with_depths(shape.polygon, chosen[0],
                                                               scale, spacing)
            clock.lap("split")
            deep_parts, new_a, new_b = [], [], []
            for part, depth, point, normal in zip(parts, depths, points, normals, strict=True):
                clock.check("verify")
                if depth <= self.limit:
                    continue
                deep_parts.append(part)
                if round_index == rounds - 1:
                    continue  # no round left to use its pairs
                candidates.add_direction(direction_of_normal(normal))
                candidates.activate_from(point[None])
                part_dirs = _turned([s.direction for s in candidates.sweeps], PART_TURN)
                for piece in sweepable_pieces(part, scale):  # a part may touch itself
                    try:
                        a, b, w, k = shape_mutex_pairs(PlanarShape(piece), part_dirs,
                                                       VERIFY_FACTOR * eps_abs,
                                                       lambda: clock.check("verify"))
                    except SweepError:
                        continue
                    ok = candidates.activate_pairs(k, a, b, w, lambda: clock.check("verify"))
                    new_a.append(a[ok])
                    new_b.append(b[ok])
            clock.lap("verify")
            if not deep_parts:
                # The rows now hold every part: only here does the exact cover decide
                # something, started from the rounding; it replaces it if its parts hold.
                chosen, solution = self._exact(shape, cover, candidates, solution, chosen)
                break
            if not sum(len(a) for a in new_a):
                break
            # Every new pair lies inside one part of the current split, so each new row
            # is violated by the current cuts: every round makes progress.
            pairs_a = np.concatenate([pairs_a, *new_a])
            pairs_b = np.concatenate([pairs_b, *new_b])
            working = np.concatenate([cover.working, np.ones(len(pairs_a) - len(working), bool)])
        self.stats["gap"] = max(self.stats.get("gap", 0.0), solution.gap)
        self.stats["reduced_rows"] = self.stats.get("reduced_rows", 0) + solution.reduced_rows
        self.stats["reduced_cols"] = self.stats.get("reduced_cols", 0) + solution.reduced_cols
        self.stats["pairs"] += len(pairs_a)
        self.stats["candidate_cuts"] += len(candidates.lengths)
        return chosen, deep_parts


def _first_working_set(n_pairs: int) -> np.ndarray:
    """(n,) bool: the pairs whose rows the first round's cover starts from: all of a
    cover of at most WORKING_PAIRS pairs, else that many spread evenly over the pairs
    (they come by direction and level, so every part of the shape has some)."""
    working = np.zeros(n_pairs, dtype=bool)
    if n_pairs <= WORKING_PAIRS:
        working[:] = True
    else:
        working[np.linspace(0, n_pairs - 1, WORKING_PAIRS).astype(np.int64)] = True
    return working


class _RoundCover:
    """One round's cover by row generation: the rows of a working set of pairs only,
    solved; the pairs its cuts leave unseparated (a test against the chosen chords
    alone: a few entries a pair) join the working set, at least ROW_BATCH at a time,
    until none is left. The rows of a detailed shape are mostly implied by a few (a gear-like
    silhouette has 33,000 pairs and 17,000 candidates, tens of millions of entries):
    building and checking all of them each round was most of its time."""

    def __init__(self, run: _Run, candidates: Candidates, points_a: np.ndarray,
                 points_b: np.ndarray, working: np.ndarray):
        self.run, self.candidates = run, candidates
        self.points_a, self.points_b = points_a, points_b
        self.working = working.copy()
        # Pairs whose row is empty: every chord that separates them is barred (a slit's
        # wall), so no cover can serve them and they are left to verification.
        self.unservable = np.zeros(len(points_a), dtype=bool)
        self.built = CoverRows(np.zeros(1, dtype=np.int64), np.empty(0, dtype=np.int32),
                               len(candidates.costs))

    def _check(self) -> None:
        self.run.clock.check("matrix")

    def _add_rows(self, pairs: np.ndarray) -> None:
        rows, row_of = self.candidates.rows(self.points_a, self.points_b, pairs,
                                            check=self._check)
        sizes = np.diff(rows.indptr)
        self.unservable[pairs[sizes[row_of] == 0]] = True
        rows = rows.take(np.nonzero(sizes)[0])
        built = self.built
        self.built = CoverRows(
            np.concatenate([built.indptr, rows.indptr[1:] + built.indptr[-1]]),
            np.concatenate([built.indices, rows.indices.astype(built.indices.dtype)]),
            built.n_cols)

    def _record(self) -> None:
        """The largest cover the rounds solved: ``solver["cover_rows"]``, its entries."""
        stats = self.run.stats
        stats["cover_rows"] = max(stats.get("cover_rows", 0), self.built.shape[0])
        stats["cover_entries"] = max(stats.get("cover_entries", 0), len(self.built.indices))

    def unseparated(self, columns: np.ndarray) -> np.ndarray:
        """The pairs that `columns` leave unseparated, of those some candidate can serve
        (a working pair with a row is covered by any cover of the rows built)."""
        separated = self.candidates.separated(self.points_a, self.points_b, columns,
                                              self._check)
        return np.nonzero(~separated & ~self.unservable)[0]

    def solve(self):
        """The rounding of the cover of every pair, with the rows that it took."""
        clock = self.run.clock
        self._add_rows(np.nonzero(self.working)[0])
        clock.lap("matrix")
        while True:
            solution = self.run._cover(self.built, self.candidates.costs, exact=False)
            clock.lap("solve")
            self._record()
            if self.working.all():
                return solution
            missing = self.unseparated(solution.chosen)
            if not len(missing):
                clock.lap("matrix")
                return solution
            # At least ROW_BATCH, and half the working set: a handful of solves a round.
            missing = missing[:max(ROW_BATCH, int(self.working.sum()) // 2)]
            self.working[missing] = True
            self._add_rows(missing)
            clock.lap("matrix")
