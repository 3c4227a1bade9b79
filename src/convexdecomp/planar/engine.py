"""The decomposition loop for one connected polygon (DESIGN.md section 1, steps 1-6).

1. Sweep the polygon in every direction; collect epsilon-mutex pairs (band test) and
   candidate chords (every adjacency of every sweep).
2. Rows: for each pair, the chords that alone separate it (side tests in each chord's own
   sweep); for each recorded path, the chords that cross it.
3. Solve the set cover.
4. Split the polygon along the chosen chords and verify:
   - a pair still inside one part (it needed more than one chord: holes) gets a *path
     row*, a path between its points inside that part, which some chord must cross;
   - a part whose depth concavity exceeds epsilon is swept again on its own, in every
     direction plus the normal of its deepest pocket's hull edge (also added to the
     directions of the whole polygon, with its chords); its mutex pairs become rows.
   Repeat until nothing is added.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import Polygon

from ..clock import Clock
from ..costs import cut_cost
from ..cover import solve_cover
from ..directions import direction_of_normal
from ..metrics import depth_concavity
from ..mutex import MARGIN, mutex_node_pairs
from .cutting import (
    TriangulatedRegion,
    chord_sides,
    part_index,
    segments_cross,
    split_polygon,
)
from .shape import PlanarShape, sweepable_pieces
from .sweep import Sweep, SweepError

__all__ = ["PolygonDecomposition", "decompose_polygon", "shape_mutex_pairs"]

#: Boundary sampling step for the depth check, as a fraction of epsilon (exact to half).
DEPTH_SPACING = 0.02
#: Default most solve-verify rounds.
MAX_ROUNDS = 16
#: A part found deeper than epsilon is swept again with this smaller bound, so that the
#: cuts its pairs call for leave a margin instead of landing just short again.
VERIFY_FACTOR = 0.85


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


def shape_mutex_pairs(shape: PlanarShape, directions, eps: float):
    """Epsilon-mutex point pairs of `shape` over all `directions`.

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
        sweep = shape.sweep(d)
        a, b, w = mutex_node_pairs(sweep, eps, _midpoints(sweep))
        found.append((a, b, w, np.full(len(a), k)))
    return tuple(np.concatenate(parts) for parts in zip(*found, strict=True))


def _midpoints(sweep: Sweep):
    def representative(nodes: np.ndarray, height: float) -> np.ndarray:
        interval = sweep.node_interval(nodes, np.full(len(nodes), height))
        return sweep.to_xy(np.full(len(nodes), height), interval.mean(axis=1))

    return representative


class _Candidates:
    """Candidate chords of the whole polygon: per direction, the chords whose height lies
    in a window where some mutex pair was found (DESIGN.md section 3, "Size"), plus any
    chord activated because it crosses a path row."""

    def __init__(self, shape: PlanarShape, tolerance: float, cost=None):
        self.shape = shape
        self.tolerance = tolerance
        # cost(segments, lengths) -> what each chord costs the cover (default: its length)
        self.cost = cost or (lambda segments, lengths: lengths)
        self.sweeps: list[Sweep] = []
        self._chord_cost: list[np.ndarray] = []
        self._active: list[np.ndarray] = []
        self._located: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self.refresh()

    def add_direction(self, direction: np.ndarray) -> int:
        """Index of `direction`, added unless one within 1e-6 rad is already there."""
        for k, s in enumerate(self.sweeps):
            d = s.direction
            if abs(d[0] * direction[1] - d[1] * direction[0]) < 1e-6:
                return k
        sweep = self.shape.sweep(direction)
        self.sweeps.append(sweep)
        self._chord_cost.append(np.asarray(self.cost(sweep.chord_segment, sweep.chord_length),
                                           dtype=float))
        self._active.append(np.zeros(len(sweep.chord_length), dtype=bool))
        # The half-chords at every split and merge of this direction, pairs or not: the
        # best cut for a pair seen in one direction is often a chord of another (the
        # corner of an L is a split only for directions in which no pair shows up).
        n = len(sweep.node_slab)
        lower, upper = sweep.adjacency[:, 0], sweep.adjacency[:, 1]
        split = np.bincount(lower, minlength=n) >= 2
        merge = np.bincount(upper, minlength=n) >= 2
        self._active[-1] |= (split[lower] | merge[upper]) & (sweep.chord_length > 0)
        return len(self.sweeps) - 1

    def activate_pairs(self, direction_index, points_a, points_b, windows) -> None:
        """Make candidates of the cheapest chords that separate each pair within its
        height window, in the direction that found the pair: one on each of the pair's
        two branches (DESIGN.md section 2: the cheapest chord of an arc in a window).

        With holes a chord on a cycle separates nothing alone, so there every chord in
        the window stays a candidate (path rows pick among them).
        """
        for k in np.unique(direction_index):
            sweep = self.sweeps[k]
            mine = direction_index == k
            w = windows[mine]
            h = sweep.chord_height[None, :]
            usable = (h >= w[:, :1] - self.tolerance) & (h <= w[:, 1:] + self.tolerance)
            usable &= (sweep.chord_length > 0)[None, :]
            if self.shape.holes:
                self._active[k] |= usable.any(axis=0)
                continue
            nodes_a = sweep.locate(points_a[mine])
            nodes_b = sweep.locate(points_b[mine])
            everything = np.arange(len(sweep.chord_length))
            beyond_a = sweep.far_side(nodes_a, everything)
            sep = sweep.separates(nodes_a, nodes_b) & usable
            for branch in (beyond_a, ~beyond_a):
                cost = np.where(sep & branch, self._chord_cost[k][None, :], np.inf)
                best = cost.argmin(axis=1)
                found = np.isfinite(cost[np.arange(len(best)), best])
                self._active[k][best[found]] = True

    def activate_crossing(self, path: np.ndarray) -> bool:
        """Make every chord crossing `path` a candidate; False if none does."""
        found = False
        for k, sweep in enumerate(self.sweeps):
            hit = segments_cross([path], sweep.chord_segment)[0] & (sweep.chord_length > 0)
            self._active[k] |= hit
            found |= bool(hit.any())
        return found

    def refresh(self) -> None:
        """Freeze the current candidate list as columns (their order is the column order)."""
        self.columns = [np.nonzero(a)[0] for a in self._active]
        self.segments = self._gather(lambda s: s.chord_segment, (0, 2, 2))
        self.lengths = self._gather(lambda s: s.chord_length, (0,))
        blocks = [w[c] for w, c in zip(self._chord_cost, self.columns, strict=True)]
        self.costs = np.concatenate(blocks) if blocks else np.empty(0)
        self.directions = self._gather(
            lambda s: np.repeat(s.direction[None], len(s.chord_length), axis=0), (0, 2))

    def _gather(self, field, empty_shape):
        blocks = [field(s)[c] for s, c in zip(self.sweeps, self.columns, strict=True)]
        return np.concatenate(blocks) if blocks else np.empty(empty_shape)

    def separation(self, points_a: np.ndarray, points_b: np.ndarray,
                   rows: np.ndarray) -> np.ndarray:
        """(len(rows), C) bool: candidate chord c alone separates pair rows[r].

        The pair arrays only ever grow by appending, and a sweep never changes, so each
        pair is located once per sweep and the nodes are kept (by prefix) for later rounds.
        """
        blocks = [np.zeros((len(rows), 0), dtype=bool)]
        for k, (s, c) in enumerate(zip(self.sweeps, self.columns, strict=True)):
            if not len(c):
                continue
            known_a, known_b = self._located.get(k, (np.empty(0, int), np.empty(0, int)))
            if len(known_a) < len(points_a):
                tail = slice(len(known_a), len(points_a))
                known_a = np.concatenate([known_a, s.locate(points_a[tail])])
                known_b = np.concatenate([known_b, s.locate(points_b[tail])])
                self._located[k] = (known_a, known_b)
            blocks.append(s.separates(known_a[rows], known_b[rows], c))
        return np.concatenate(blocks, axis=1)


def decompose_polygon(
    polygon: Polygon,
    eps_abs: float,
    directions: np.ndarray,
    *,
    scale: float,
    method: str = "ilp",
    time_limit: float = 2.0,
    max_rounds: int | None = None,
    deadline: float | None = None,
    cost: str = "length",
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
    method, time_limit
        Passed to :func:`convexdecomp.cover.solve_cover`.
    max_rounds : int
        Most solve-verify rounds.
    cost : {"length", "minima"}
        What a cut costs the cover (:mod:`convexdecomp.costs`); rows and verification
        do not depend on it.
    deadline : float, optional
        A ``time.perf_counter()`` value; past it the run raises
        :class:`~convexdecomp.errors.DecompositionTimeout` at the end of the current stage.

    Notes
    -----
    Without holes every chord separates, so a pair's row is exact: the chords whose side
    test puts its two points apart. With holes a pair may need several chords, so every
    pair gets *path rows* instead (some chosen chord must cross this path between its
    points), one per round in which it is still not separated: constraint generation.
    """
    clock = Clock(deadline)
    shape = PlanarShape(polygon)
    holey = shape.holes > 0
    candidates = _Candidates(shape, tolerance=1e-9 * scale,
                             cost=cut_cost(cost, shape.vertices, shape.edges, eps_abs))
    for d in directions:
        candidates.add_direction(d)
    clock.lap("sweep")
    pairs_a, pairs_b, windows, found_in = shape_mutex_pairs(
        shape, [s.direction for s in candidates.sweeps], eps_abs)
    candidates.activate_pairs(found_in, pairs_a, pairs_b, windows)
    clock.lap("pairs")
    dropped = np.zeros(len(pairs_a), dtype=bool)
    paths: list[np.ndarray] = []
    path_pair: list[int] = []
    spacing = DEPTH_SPACING * eps_abs
    # Accept a part only if its sampled depth is within epsilon: the figure reported
    # (part_depth) uses the same sampler, and the true depth is within spacing / 2 of it.
    limit = eps_abs * (1 + MARGIN)
    stats = {"initial_pairs": len(pairs_a), "rounds": 0, "path_rows": 0,
             "unresolved_pairs": 0, "milp_calls": 0, "deep_parts_left": 0}
    parts = [shape.polygon]
    # The chosen chords, captured when solved (the candidate list grows afterwards).
    chosen_segments, chosen_lengths = np.empty((0, 2, 2)), np.empty(0)
    chosen_directions = np.empty((0, 2))
    solution = None
    solved_pairs = 0
    rounds = max_rounds or MAX_ROUNDS
    # Constraint generation only needs a good feasible cover per round; the exact MILP
    # is kept for when the rows have settled.
    greedy_rounds = method == "ilp" and not holey
    for round_index in range(rounds):
        # 1. Pairs that the current cuts leave in one part get a path row there.
        live = np.nonzero(~dropped)[0]
        check = live if holey else live[live < solved_pairs]
        in_a = part_index(parts, pairs_a[check])
        in_b = part_index(parts, pairs_b[check])
        same = (in_a == in_b) & (in_a >= 0)
        slits = shapely.union_all(shapely.linestrings(chosen_segments)).buffer(
            1e-6 * scale) if len(chosen_segments) else None
        added = _add_paths(parts, in_a[same], check[same],
                           pairs_a, pairs_b, paths, path_pair, dropped, candidates, slits)
        stats["unresolved_pairs"] = int(dropped.sum())
        clock.lap("paths")
        settled = round_index > 0 and not added and solved_pairs == len(pairs_a)
        if settled and not greedy_rounds:
            break
        if settled or round_index == rounds - 1:
            # Rows stopped changing under the cheap LP+greedy cover: solve exactly now
            # (and verify that solution too).
            greedy_rounds = False
        stats["rounds"] = round_index + 1

        # 2. Rows, solve, split.
        candidates.refresh()
        segments, lengths = candidates.segments, candidates.lengths
        rows = []
        if not holey:
            rows.append(candidates.separation(pairs_a, pairs_b, np.nonzero(~dropped)[0]))
        if paths:
            rows.append(segments_cross(paths, segments))
        matrix = np.concatenate(rows) if rows else np.zeros((0, len(lengths)), dtype=bool)
        matrix = matrix[matrix.any(axis=1)]
        clock.lap("matrix")
        round_method = "lp-greedy" if greedy_rounds else method
        solution = solve_cover(matrix, candidates.costs, method=round_method,
                               time_limit=time_limit)
        stats["milp_calls"] += solution.stats["milp_calls"]
        chosen = solution.chosen
        chosen_segments, chosen_lengths = segments[chosen], lengths[chosen]
        chosen_directions = candidates.directions[chosen]
        solved_pairs = len(pairs_a)
        clock.lap("solve")
        parts = split_polygon(shape.polygon, chosen_segments, scale)
        clock.lap("split")

        # 3. Parts deeper than epsilon: their own mutex pairs become new pairs.
        deep = 0
        part_depths = []  # of the parts as they stand: the loop ends on verified parts
        for part in parts:
            clock.check("verify")
            depth, _, normal = depth_concavity(part, spacing)
            part_depths.append(depth)
            if depth <= limit:
                continue
            deep += 1
            candidates.add_direction(direction_of_normal(normal))
            part_dirs = [s.direction for s in candidates.sweeps]
            for piece in sweepable_pieces(part, scale):  # a part may touch itself
                try:
                    part_shape = PlanarShape(piece)
                    a, b, w, k = shape_mutex_pairs(part_shape, part_dirs,
                                                   VERIFY_FACTOR * eps_abs)
                    if len(a) == 0 and part_shape.holes:
                        # A hole under 2 eps across shows no mutex pair, yet it is a
                        # concavity no part can keep: ask for its two sides to be apart.
                        a, b, w, k = _hole_pairs(part_shape, part_dirs[0])
                except SweepError:
                    stats["unsweepable_parts"] = stats.get("unsweepable_parts", 0) + 1
                    continue
                candidates.activate_pairs(k, a, b, w)
                if len(a):
                    pairs_a = np.concatenate([pairs_a, a])
                    pairs_b = np.concatenate([pairs_b, b])
                    dropped = np.concatenate([dropped, np.zeros(len(a), dtype=bool)])
        stats["deep_parts_left"] = deep
        clock.lap("verify")

    # Keep only chords that really separate two parts (a chord on a cycle may not).
    side_a, side_b = chord_sides(chosen_segments, 1e-6 * scale)
    ia, ib = part_index(parts, side_a), part_index(parts, side_b)
    keep = (ia != ib) & (ia >= 0) & (ib >= 0)
    stats["path_rows"] = len(paths)
    stats.update(
        pairs=len(pairs_a), candidate_cuts=len(candidates.lengths),
        directions=len(candidates.sweeps),
        rows=solution.rows, rows_reduced=solution.reduced_rows,
        cols_reduced=solution.reduced_cols, blocks=solution.blocks,
        optimal=bool(solution.optimal), gap=float(solution.gap),
        lower_bound=float(solution.lower_bound), seconds=clock.totals,
    )
    return PolygonDecomposition(
        parts=parts,
        part_depths=np.array(part_depths),
        cut_segments=chosen_segments[keep],
        cut_lengths=chosen_lengths[keep],
        cut_directions=chosen_directions[keep],
        cut_sides=np.column_stack([ia[keep], ib[keep]]).reshape(-1, 2),
        stats=stats,
    )


def _hole_pairs(shape: PlanarShape, direction: np.ndarray):
    """One pair per hole: the two level-set intervals beside it at its mid-height."""
    sweep = shape.sweep(direction)
    found_a, found_b, windows = [], [], []
    for hole, (lo, hi) in zip(shape.polygon.interiors, shape.hole_height_ranges(sweep),
                              strict=True):
        level = 0.5 * (lo + hi)
        inside_hole = np.asarray(Polygon(hole).representative_point().coords[0])
        u_hole = inside_hole @ sweep.perp
        nodes = np.nonzero((sweep.node_lo < level) & (sweep.node_hi > level))[0]
        interval = sweep.node_interval(nodes, np.full(len(nodes), level))
        left = np.nonzero(interval[:, 1] <= u_hole)[0]
        right = np.nonzero(interval[:, 0] >= u_hole)[0]
        if len(left) == 0 or len(right) == 0:
            continue
        pick = [left[np.argmax(interval[left, 1])], right[np.argmin(interval[right, 0])]]
        points = sweep.to_xy(np.full(2, level), interval[pick].mean(axis=1))
        found_a.append(points[0])
        found_b.append(points[1])
        windows.append([lo, hi])
    n = len(found_a)
    return (np.array(found_a).reshape(n, 2), np.array(found_b).reshape(n, 2),
            np.array(windows).reshape(n, 2), np.zeros(n, dtype=int))


def _add_paths(parts, part_of, pair_ids, pairs_a, pairs_b, paths, path_pair, dropped,
               candidates, slits) -> bool:
    """Append one path row per pair, inside the part that holds both of its points and
    avoiding the chosen chords (a chosen chord on a cycle lies inside a part as a slit;
    a path through it would only repeat a row the solution already meets).

    A path that no candidate chord crosses activates every chord that does; a pair with
    no such chord at all cannot be separated and is dropped (reported as unresolved).
    """
    added = False
    candidates.refresh()
    for part in np.unique(part_of):
        ids = pair_ids[part_of == part]
        region_shape = parts[part] if slits is None else parts[part].difference(slits)
        pieces = [g for g in shapely.get_parts(region_shape) if g.geom_type == "Polygon"]
        if not pieces:
            continue
        region = TriangulatedRegion(max(pieces, key=lambda g: g.area) if len(pieces) == 1
                                    else shapely.MultiPolygon(pieces))
        for k, path in zip(ids, region.paths(pairs_a[ids], pairs_b[ids]), strict=True):
            crossed = path is not None and (
                segments_cross([path], candidates.segments).any()
                or candidates.activate_crossing(path)
            )
            if not crossed:
                dropped[k] = True
                continue
            paths.append(path)
            path_pair.append(int(k))
            added = True
    return added
