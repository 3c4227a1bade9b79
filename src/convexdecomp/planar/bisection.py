"""Bisection of a part the solve-verify rounds leave deeper than epsilon (DESIGN.md
section 1): the shortest chord out of its deepest point after which both sides hold, or
else the one that leaves the shallower worst side, again on any side still too deep."""

from __future__ import annotations

import numpy as np
from shapely.geometry import Polygon

from ..directions import direction_of_normal
from ..metrics import depth_concavity
from .cutting import split_polygon, split_with_depths
from .parts import Part, of_polygon, part_areas, part_depths, to_polygons
from .rounds import solve_verify
from .run import COUNTS, NO_CHORDS, PINCH_SNAP, Run, stack_chords
from .shape import PlanarShape, sweepable_pieces
from .sweep import SweepError
from .transfer import carry_cuts

__all__ = ["bisect", "bisect_deep_parts"]

#: Most levels of bisecting a deep part.
MAX_LOCAL_DEPTH = 12


def bisect_deep_parts(run: Run, parts: list[Part], depths: np.ndarray, chosen: list[tuple]):
    """`parts` (rings: :mod:`convexdecomp.planar.parts`) with each one deeper than the
    limit bisected until it holds: the parts (exactly as bisection judged them, largest
    first), their depths and `chosen` with the bisecting chords added."""
    if not np.any(depths > run.limit):
        return parts, depths, chosen
    kept: list[Part] = []
    for part, part_depth in zip(parts, depths, strict=True):
        if part_depth <= run.limit:
            kept.append(part)
            continue
        pieces: list[Polygon] = []
        chosen = chosen + bisect(run, to_polygons([part])[0], pieces=pieces)
        kept += [of_polygon(p) for p in pieces]
    kept = [kept[i] for i in np.argsort(-part_areas(kept), kind="stable")]
    run.clock.lap("bisect")
    return kept, part_depths(kept, run.spacing), chosen


def bisect(run: Run, part: Polygon, level: int = 0,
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
    spacing = run.spacing
    depth, point, normal = depth_concavity(part, spacing)
    if depth <= run.limit:
        if pieces is not None:
            pieces.append(part)
        return []
    run.stats["bisections"] += 1
    shape = PlanarShape(part)
    corner = shape.nearest_vertices(point)
    tried = []
    directions = np.vstack([run.directions, direction_of_normal(normal)[None]])
    for d in directions:
        try:
            sweep = shape.sweep(d)
        except SweepError:
            continue
        for k in np.nonzero(sweep.chords_at(corner, 1e-9 * run.scale))[0]:
            tried.append((float(sweep.chord_length[k]), sweep.chord_segment[k],
                          sweep.direction))
    tried.sort(key=lambda t: t[0])
    best = None
    for length, segment, direction in tried:
        run.clock.check("bisect")
        sides, depths, _, _ = split_with_depths(shape.polygon, segment[None], run.scale,
                                                spacing)
        if len(sides) != 2:
            continue
        depths = depths.tolist()
        if best is None or max(depths) < best[0]:
            best = (max(depths), length, segment, direction, sides, depths)
        if max(depths) <= run.limit:
            break
    if best is None or best[0] >= depth or level >= MAX_LOCAL_DEPTH:
        return _on_its_own(run, shape.polygon, pieces)
    _, length, segment, direction, sides, depths = best
    out = [(segment[None], np.array([length]), direction[None])]
    for side, side_depth in zip(sides, depths, strict=True):
        if side_depth <= run.limit:
            if pieces is not None:
                pieces.append(side)
            continue
        work = sweepable_pieces(side, run.scale)
        if len(work) == 1 and work[0] is side:
            out += bisect(run, side, level + 1, pieces)
            continue
        # A side that touches itself is bisected opened at the pinch (by 1e-7 R);
        # its pieces are then the side itself split along those chords.
        found = [c for piece in work for c in bisect(run, piece, level + 1)]
        out += found
        if pieces is not None:
            cuts = stack_chords([NO_CHORDS, *found])[0]
            snap = PINCH_SNAP * run.scale
            pieces += split_polygon(side, carry_cuts(cuts, side, snap, snap), run.scale)
    return out


def _on_its_own(run: Run, part: Polygon, pieces: list[Polygon] | None) -> list[tuple]:
    """Cuts of a part that no chord out of its deepest point improves: the whole loop
    on the part alone (its own pairs, candidates and cover). Measured, a 640-vertex
    jagged star left one such part 1.2 epsilon deep, which the loop cuts in three.
    A part that does not hold even so is kept as it is and counted in
    ``unresolved_parts``."""
    if part.interiors and run.with_holes is not None:
        return _around_holes(run, part, pieces)
    chosen, deep = (NO_CHORDS, [part])
    if run.rounds > 0:
        chosen, deep = solve_verify(run, part, run.rounds, run.eps_abs)
    if deep:
        run.stats["unresolved_parts"] += 1
        if pieces is not None:
            pieces.append(part)
        return []
    if pieces is not None:
        pieces += split_polygon(part, chosen[0], run.scale)
    return [chosen]


def _around_holes(run: Run, part: Polygon, pieces: list[Polygon] | None) -> list[tuple]:
    """Cuts of a deep part around a hole. No one chord cuts a ring in two, and the loop
    takes polygons without holes: such a part (a face of the whole polygon's split whose
    opening chord failed to node, found by a property test on discs and bars) goes
    through the engine's own path for a polygon with holes (``run.with_holes``), on the
    part alone, its holes opened first, its cuts not refined."""
    found = run.with_holes(part)
    for key in COUNTS:
        run.stats[key] += found.stats.get(key, 0)
    if pieces is not None:
        pieces += found.parts
    return [(found.cut_segments, found.cut_lengths, found.cut_directions)]
