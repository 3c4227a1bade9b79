"""The paper's solve-verify loop on one polygon without holes (DESIGN.md section 1,
steps 1-4).

1. Sweep the polygon in the base directions and the hull-edge normals of its pockets
   deeper than epsilon (so that the first round already sees them); collect the
   epsilon-mutex pairs (band test) and candidate chords.
2. Rows: for each pair, the chords that alone separate it (side tests in each chord's own
   sweep, an ancestor test on its trapezoid tree).
3. Solve the set cover (:mod:`convexdecomp.planar.rowgen`).
4. Split the polygon along the chosen chords and verify: a part whose depth concavity
   exceeds epsilon is swept again on its own, in every direction plus the normal of its
   deepest pocket's hull edge (also added to the directions of the whole polygon, with its
   chords); its mutex pairs become rows, each one violated by the current cuts (its two
   points lie in one part). Repeat until no part is too deep, or stop at once, and say so,
   when a deep part yields no new row.
"""

from __future__ import annotations

import numpy as np
from shapely.geometry import Polygon

from .. import _core
from ..directions import direction_of_normal
from ..metrics import deep_pockets
from ..mutex import MARGIN
from .candidates import Candidates
from .cutting import face_depths
from .pockets import POCKET_SETTINGS, pocket_pairs
from .rowgen import RoundCover, first_working_set
from .run import NO_CHORDS, Run
from .shape import PlanarShape

__all__ = ["solve_verify", "shape_mutex_pairs", "part_mutex_pairs", "turned"]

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


def solve_verify(run: Run, polygon: Polygon, rounds: int, eps_pairs: float):
    """The paper's loop on one polygon without holes: the chosen chords and the
    parts still deeper than epsilon when it stops."""
    clock, eps_abs, scale, spacing = run.clock, run.eps_abs, run.scale, run.spacing
    shape = PlanarShape(polygon)
    candidates = Candidates(shape, tolerance=1e-9 * scale, cost=run.price,
                            walls=(run.wall_edges(shape), run.walls.reshape(-1, 2),
                                   run.wall_reach))
    for d in run.directions:
        candidates.add_direction(d)
    normals, deepest = deep_pockets(polygon, spacing, eps_abs)
    for normal in normals:
        candidates.add_direction(direction_of_normal(normal))
    candidates.activate_from(deepest)
    clock.lap("sweep")
    pairs_a, pairs_b, windows, found_in = shape_mutex_pairs(
        shape, [s.direction for s in candidates.sweeps], eps_pairs,
        clock.checker("pairs"))
    usable = candidates.activate_pairs(found_in, pairs_a, pairs_b, windows,
                                       clock.checker("pairs"))
    pairs_a, pairs_b = pairs_a[usable], pairs_b[usable]
    clock.lap("pairs")
    chosen = NO_CHORDS
    faces, deep = None, np.empty(0, dtype=np.int64)
    working = first_working_set(len(pairs_a))
    for round_index in range(rounds):
        run.stats["rounds"] += 1
        candidates.refresh()
        # A round's cover only has to show which parts are still too deep, and its
        # cuts are thrown away when rows are added: the LP and its roundings do.
        cover = RoundCover(run, candidates, pairs_a, pairs_b, working)
        solution = cover.solve()
        chosen = candidates.chosen(solution.chosen)
        faces, depths, points, normals = face_depths(shape.polygon, chosen[0], scale, spacing)
        clock.lap("split")
        deep = np.nonzero(depths > run.limit)[0]
        new_a, new_b = [], []
        clock.check("verify")
        for face in deep if round_index < rounds - 1 else ():  # no round left to use pairs
            clock.check("verify")
            if faces.holes(face):  # chords from the boundary to the boundary enclose none
                raise AssertionError("a part of a polygon without holes has a hole")
            candidates.add_direction(direction_of_normal(normals[face]))
            candidates.activate_from(points[face][None])
            part_dirs = turned([s.direction for s in candidates.sweeps], PART_TURN)
            a, b, w, k = part_mutex_pairs(faces.outer_ring(face), part_dirs,
                                          VERIFY_FACTOR * eps_abs, clock.checker("verify"))
            ok = candidates.activate_pairs(k, a, b, w, clock.checker("verify"))
            new_a.append(a[ok])
            new_b.append(b[ok])
        clock.lap("verify")
        if not len(deep):
            # The rows now hold every part: only here does the exact cover decide
            # something, started from the rounding; it replaces it if its parts hold.
            chosen, solution = _exact(run, shape, cover, candidates, solution, chosen)
            break
        if not sum(len(a) for a in new_a):
            break
        # Every new pair lies inside one part of the current split, so each new row
        # is violated by the current cuts: every round makes progress.
        pairs_a = np.concatenate([pairs_a, *new_a])
        pairs_b = np.concatenate([pairs_b, *new_b])
        working = np.concatenate([cover.working, np.ones(len(pairs_a) - len(working), bool)])
    # the parts the rounds left deep, for bisection
    deep_parts: list[Polygon] = [] if faces is None else faces.polygons(deep)
    run.stats["gap"] = max(run.stats.get("gap", 0.0), solution.gap)
    run.stats["reduced_rows"] = run.stats.get("reduced_rows", 0) + solution.reduced_rows
    run.stats["reduced_cols"] = run.stats.get("reduced_cols", 0) + solution.reduced_cols
    run.stats["pairs"] += len(pairs_a)
    run.stats["candidate_cuts"] += len(candidates.lengths)
    return chosen, deep_parts


def _exact(run: Run, shape: PlanarShape, cover: RoundCover, candidates: Candidates,
           rounded, chosen: tuple):
    """The cover's exact solution over the final rows, started from the round's
    rounding `rounded` (whose cuts `chosen` left every part within the limit): kept
    when it is cheaper and its parts hold too, else the rounding stands."""
    if rounded.optimal or run.method != "ilp":
        return chosen, rounded
    # The same rows and costs as the round's solve: its reduction and LP stand.
    solution = run.cover(cover.built, candidates.costs, exact=True, start=rounded.chosen,
                         relaxed=rounded.relaxation)
    run.clock.lap("solve")
    if solution.cost >= rounded.cost * (1 - 1e-9):
        return chosen, rounded
    if len(cover.unseparated(solution.chosen)):  # pairs outside the working set too
        return chosen, rounded
    exact = candidates.chosen(solution.chosen)
    run.clock.check("verify")
    _, depths, _, _ = face_depths(shape.polygon, exact[0], run.scale, run.spacing)
    run.clock.lap("verify")
    if np.any(depths > run.limit):
        return chosen, rounded
    return exact, solution


def shape_mutex_pairs(shape: PlanarShape, directions, eps: float, check=None):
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
    # Critical levels, band pairs, a point at the middle of each node's interval, and of
    # the nodes crossing a level only the pairs of neighbours along it: at a level
    # crossing k branches that are all apart, the k - 1 neighbours' pairs instead of all
    # k (k - 1) / 2 (a jagged outline has hundreds of branches at a level, and its rows
    # grew with the cube of its pockets). A part that keeps two branches apart only
    # through a third one cut out between them is too deep, and verification gives it
    # pairs of its own. One call of the core for every direction.
    found = [_core.sweeps_mutex_pairs([shape.sweep(d).core for d in directions], float(eps),
                                      MARGIN, check)]
    if not shape.holes:  # and the pairs along its pockets' arcs, each in its nearest one
        found.append(pocket_pairs(shape.polygon, eps, np.asarray(directions), POCKET_FACTOR))
    return tuple(np.concatenate(parts) for parts in zip(*found, strict=True))


def part_mutex_pairs(ring: np.ndarray, directions: np.ndarray, eps: float,
                     check=None):
    """:func:`shape_mutex_pairs` of the part whose outer ring is `ring` (closed,
    counter-clockwise; no holes), in one call of the core (``cpp/partpairs.cpp``): the
    part prepared as :class:`PlanarShape` prepares a polygon, swept in every direction
    (`check` before each) and along its pockets; no pairs at all where a sweep fails (as
    a :class:`~convexdecomp.planar.sweep.SweepError` out of its shape).

    Examples
    --------
    >>> ring = np.array([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3),
    ...                  (0, 0)], dtype=float)  # a U, its notch 2 deep
    >>> a, b, windows, k = part_mutex_pairs(ring, np.array([[0.0, 1.0], [1.0, 0.0]]), 0.5)
    >>> a[0].round(3).tolist(), b[0].round(3).tolist(), int(k[0])  # the posts, at one height
    ([2.5, 1.5], [0.5, 1.5], 0)
    >>> len(a)  # and 21 along the notch's sides, from its pockets
    22
    """
    return _core.part_pairs(np.ascontiguousarray(ring, dtype=float),
                            np.ascontiguousarray(directions, dtype=float).reshape(-1, 2),
                            float(eps), MARGIN, POCKET_FACTOR, *POCKET_SETTINGS, check)


def turned(directions, angle: float) -> np.ndarray:
    """`directions` (unit vectors) turned by `angle` radians."""
    c, s = np.cos(angle), np.sin(angle)
    # Elementwise, not a matrix product: BLAS may fuse the multiply-adds, and which it
    # does depends on the processor (and its worker threads then spin on the cores).
    d = np.asarray(directions, dtype=float).reshape(-1, 2)
    return np.column_stack([d[:, 0] * c - d[:, 1] * s, d[:, 0] * s + d[:, 1] * c])
