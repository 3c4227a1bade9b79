"""Undo the cuts that the bound does not need: join parts across a cut while the union
stays within epsilon.

The cover minimises cut length for the rows it was given, and the rows are a sample of
the constraints: a cut can end up separating two parts whose union is itself within
epsilon (a sliver cut off a tip, two halves of a part split by a local fix-up). Removing
such a cut lowers both the number of parts and the cut length while every part still
holds, so it is always an improvement. Longest cuts are tried first.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _core
from ..metrics import EXACT_HULL_VERTICES
from .cutting import chord_sides
from .parts import Part, _flat, _unflat, part_index, segment_distances

__all__ = ["ShiftedCuts", "join_parts", "merge_parts", "shift_joins"]


def merge_parts(parts: list[Part], depths: np.ndarray, segments: np.ndarray,
                lengths: np.ndarray, *, offset: float, spacing: float,
                limit: float | np.ndarray) -> tuple[list[Part], np.ndarray, int]:
    """Join the two parts on either side of a cut while their union is within `limit`.

    Parameters
    ----------
    parts : list of Part
        A partition of a polygon by the chords `segments`, each part as its rings
        (:mod:`convexdecomp.planar.parts`).
    depths : (q,) float
        Depth concavity of each part.
    segments : (K, 2, 2) float
    lengths : (K,) float
    offset : float
        How far beside a chord's midpoint to look for the parts it separates.
    spacing : float
        Boundary sampling step of the depth measure.
    limit : float or (K,) float
        Largest depth a part joined across each cut may have (one for all, or one per
        cut: the perceptual mode allows more across weak cuts).

    Returns
    -------
    parts, depths, joined
        The parts after joining (largest first), their depths, and how many joins.

    Examples
    --------
    >>> from convexdecomp.planar.parts import part_areas
    >>> square = np.array([(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)], dtype=float)
    >>> halves = [[square], [square + (1, 0)]]
    >>> cut = np.array([[[1.0, 0.0], [1.0, 1.0]]])
    >>> out, _, joined = merge_parts(halves, np.zeros(2), cut, np.ones(1), offset=1e-6,
    ...                              spacing=0.01, limit=0.1)
    >>> len(out), joined, part_areas(out).tolist()
    (1, 1, [2.0])
    """
    parts = list(parts)
    depths = np.asarray(depths, dtype=float).copy()
    if len(segments) == 0 or len(parts) < 2:
        return parts, depths, 0
    # The core joins, longest cut first and again until none holds (``cpp/merge.cpp``):
    # the parts on either side of each cut, its union's depth against its limit, the
    # pairs that failed remembered until one of them grows; then the parts by area.
    limits = np.broadcast_to(np.asarray(limit, dtype=float), (len(segments),))
    flat, depths, joined = _core.merge_parts(
        *_flat(parts), depths, np.ascontiguousarray(segments, dtype=float).reshape(-1, 2, 2),
        np.ascontiguousarray(lengths, dtype=float), np.ascontiguousarray(limits),
        float(offset), float(spacing), EXACT_HULL_VERTICES)
    return _unflat(*flat), depths, joined


def join_parts(a: Part, b: Part, spacing: float = 0.0) -> tuple[Part, float] | None:
    """The union of two parts across their cut (counter-clockwise) and its depth
    concavity sampled at `spacing` (NaN for 0: not measured), or None where they share no
    stretch of boundary or the union would not be one polygon without holes (they meet
    elsewhere too).

    Parts of a partition share their cuts' points exactly, so the union is the two
    boundaries spliced along the shared stretch (``cpp/slide.cpp``), measured as GEOS's
    union would be.

    Examples
    --------
    >>> from convexdecomp.planar.parts import part_areas
    >>> square = np.array([(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)], dtype=float)
    >>> joined, depth = join_parts([square], [square + (1, 0)], 0.01)
    >>> part_areas([joined]).tolist(), depth
    ([2.0], 0.0)
    """
    if len(a) > 1 or len(b) > 1:
        return None  # a part around a hole joins nothing (no partition part has one)
    found = _core.join_rings(a[0], b[0], float(spacing), EXACT_HULL_VERTICES)
    return None if found is None else ([found[0]], found[1])


@dataclass
class ShiftedCuts:
    """Parts and cuts after :func:`shift_joins`: the cuts it removed are gone, the cuts it
    slid are in their new places."""

    parts: list[Part]
    depths: np.ndarray
    segments: np.ndarray
    lengths: np.ndarray
    directions: np.ndarray
    joined: int  # parts removed
    moved: int  # cuts slid (of the chains that removed a part)


def shift_joins(boundary: np.ndarray, parts: list[Part], depths: np.ndarray,
                segments: np.ndarray, lengths: np.ndarray, directions: np.ndarray, *,
                spacing: float, limit: float, scale: float,
                closed_only: bool = False) -> ShiftedCuts:
    """Remove parts from chains of parts by sliding their cuts along the chain.

    A *chain* is a run of parts each of which has two cuts, one to the part before it and
    one to the part after it (the parts around a ring, along a bent limb); it ends at a
    part with one cut or more than two, or closes on itself. Where the join of
    :func:`merge_parts` finds no two neighbours whose union holds, the chain may still
    hold with one part fewer: the cover places its cuts among the few chords it has and
    leaves each part short of the bound by a little, and the little adds up along the
    chain. So the chain is walked from one end (from its shallowest part, around a ring):
    the part in hand is joined with the next one if their union holds, else the cut
    between them slides into the next part, both its ends along the boundary at the same
    pace (a radial cut stays radial on a ring), as far as the part in hand still holds
    (a root search on its exact depth), and the rest of the next part is the part in
    hand. The slack gathers ahead until a union holds. The walk is kept only if it joined
    parts; else every cut goes back. Every part it leaves is measured as every part is,
    and held to SHIFT_TARGET of `limit`.

    Parameters are those of :func:`convexdecomp.planar.refine.refine_cuts`, `boundary`
    the edges (E, 2, 2) of the polygon that `parts` partition; `closed_only` walks only
    the chains that close on themselves (around a hole).

    Examples
    --------
    A ring of 4 cut in 4 quarters whose corner cut leaves room: sliding the cuts along,
    three parts hold it.

    >>> from shapely.geometry import Point
    >>> ring = Point(0, 0).buffer(1, 64).difference(Point(0, 0).buffer(0.5, 64))
    >>> angles = np.radians([0, 90, 180, 270])
    >>> rays = np.column_stack([np.cos(angles), np.sin(angles)])
    >>> cuts = np.stack([0.5 * rays, rays], axis=1)
    >>> from convexdecomp.planar.cutting import face_depths
    >>> from convexdecomp.planar.parts import of_polygon, ring_segments
    >>> faces, depths, _, _ = face_depths(ring, cuts, 1.0, 0.005)
    >>> boundary = np.concatenate([ring_segments(r) for r in of_polygon(ring)])
    >>> out = shift_joins(boundary, faces.parts(), depths, cuts, np.full(4, 0.5), rays,
    ...                   spacing=0.005, limit=0.26, scale=1.0)
    >>> len(out.parts), out.joined, bool(np.all(out.depths <= 0.26))
    (3, 1, True)
    """
    shifter = _Shifter(boundary, parts, depths, segments, lengths, directions,
                       spacing=spacing, limit=limit, scale=scale, closed_only=closed_only)
    shifter.run()
    return shifter.result()


#: A slid cut is placed to this fraction of the chains it slides along, in at most
#: SLIDE_EVALS measures of the part it grows.
SLIDE_TOLERANCE = 2 ** -8
SLIDE_EVALS = 8
#: The parts a walk makes are held to this fraction of the limit. The engine works on
#: the input simplified by up to 1 % of epsilon, and its parts are then measured on the
#: input itself, where a part the walk filled to the bound came out a hair deeper and was
#: bisected (a 256-gon ring at 0.03 got two parts more that way).
SHIFT_TARGET = 0.98
#: A closed chain is walked only if its parts' room to grow adds up to this share of a
#: part (:meth:`_Shifter._room`). Measured on 120 random coarse rings: every walk that
#: removed a part had a room of 1.02 or more, and three in four of those that removed
#: none had less than 0.8, which they now skip.
ROOM = 0.8


class _Shifter:
    """The walk of :func:`shift_joins` over every chain, until none joins more."""

    def __init__(self, boundary, parts, depths, segments, lengths, directions, *, spacing,
                 limit, scale, closed_only=False):
        self.boundary = np.asarray(boundary, dtype=float).reshape(-1, 2, 2)
        self.closed_only = closed_only
        self.parts: list[Part | None] = list(parts)
        self.depths = np.array(depths, dtype=float)
        self.segments = np.array(segments, dtype=float).reshape(-1, 2, 2)
        self.lengths = np.array(lengths, dtype=float)
        self.directions = np.array(directions, dtype=float).reshape(-1, 2)
        self.alive = np.ones(len(self.segments), dtype=bool)
        self.spacing, self.scale = spacing, scale
        self.limit = SHIFT_TARGET * limit
        self.tol = 1e-6 * scale
        self.joined = self.moved = 0

    def run(self) -> None:
        if len(self.segments) < 2:
            return
        while self._one_pass():
            pass

    def result(self) -> ShiftedCuts:
        keep = [i for i, p in enumerate(self.parts) if p is not None]
        return ShiftedCuts([self.parts[i] for i in keep], self.depths[keep],
                           self.segments[self.alive], self.lengths[self.alive],
                           self.directions[self.alive], self.joined, self.moved)

    def _graph(self):
        """The parts on either side of each live cut, and each part's live cuts."""
        side_a, side_b = chord_sides(self.segments, self.tol)
        owner = np.column_stack([part_index(self.parts, side_a),
                                 part_index(self.parts, side_b)])
        valid = self.alive & (owner[:, 0] >= 0) & (owner[:, 1] >= 0) & (owner[:, 0] != owner[:, 1])
        cuts_of: dict[int, list[int]] = {}
        for k in np.nonzero(valid)[0].tolist():
            for i in owner[k]:
                cuts_of.setdefault(int(i), []).append(k)
        return owner, valid, cuts_of

    def _slidable(self, valid: np.ndarray) -> np.ndarray:
        """Cuts whose two ends lie on the polygon's boundary and on which no other cut
        ends (a cut another one ends on holds it up)."""
        ends = self.segments.reshape(-1, 2)
        on_boundary = segment_distances(ends, self.boundary) < self.tol
        ok = on_boundary.reshape(-1, 2).all(axis=1) & valid
        live_ends = ends[np.repeat(valid, 2)]
        for k in np.nonzero(ok)[0].tolist():
            near = segment_distances(live_ends, self.segments[k]) < self.tol
            # its own two ends, and ends shared with them (a corner both leave from)
            own = np.linalg.norm(live_ends[:, None] - self.segments[k][None],
                                 axis=2).min(axis=1) < self.tol
            ok[k] = not np.any(near & ~own)
        return ok

    def _chains(self, owner, cuts_of):
        """Each chain as its parts in order and the cuts between them (a closed chain
        repeats no part: its last cut, back to the first part, is left out)."""
        def other(k: int, i: int) -> int:
            a, b = (int(x) for x in owner[k])
            return b if a == i else a

        link = {i for i, ks in cuts_of.items()
                if len(ks) == 2 and other(ks[0], i) != other(ks[1], i)}
        seen: set[int] = set()
        chains = []
        for start in sorted(link):
            if start in seen:
                continue
            # walk both ways from `start` to the chain's ends
            sides = []
            closed = False
            for k0 in cuts_of[start]:
                walk_parts, walk_cuts = [], []
                i, k = start, k0
                while True:
                    j = other(k, i)
                    walk_cuts.append(k)
                    walk_parts.append(j)
                    if j == start:
                        closed = True
                        break
                    if j not in link:
                        break
                    k = next(c for c in cuts_of[j] if c != k)
                    i = j
                sides.append((walk_parts, walk_cuts))
                if closed:
                    break
            if closed:
                parts_, cuts_ = sides[0]
                ring_parts = [start] + parts_[:-1]
                seen.update(ring_parts)
                chains.append((ring_parts, cuts_[:-1], cuts_[-1]))
                continue
            (left_parts, left_cuts), (right_parts, right_cuts) = sides
            order = left_parts[::-1] + [start] + right_parts
            cut_order = left_cuts[::-1] + right_cuts
            seen.update(p for p in order if p in link)
            chains.append((order, cut_order, None))
        return chains

    def _one_pass(self) -> bool:
        owner, valid, cuts_of = self._graph()
        slidable = self._slidable(valid)
        for order, cuts, closing in self._chains(owner, cuts_of):
            if len(order) < 3 or (self.closed_only and closing is None):
                continue
            if closing is not None:
                if not self._room(order, cuts + [closing]):
                    continue
                # around a ring: start at its shallowest part, towards its shallower side
                n = len(order)
                s = int(np.argmin([self.depths[i] for i in order]))
                ring_cuts = cuts + [closing]  # ring_cuts[i] joins order[i] and order[i+1]
                forward = self.depths[order[(s + 1) % n]] <= self.depths[order[s - 1]]
                if forward:
                    seq = [order[(s + t) % n] for t in range(n)]
                    seq_cuts = [ring_cuts[(s + t) % n] for t in range(n - 1)]
                else:
                    seq = [order[(s - t) % n] for t in range(n)]
                    seq_cuts = [ring_cuts[(s - t - 1) % n] for t in range(n - 1)]
                tries = [(seq, seq_cuts)]
            else:
                tries = [(order, cuts), (order[::-1], cuts[::-1])]
            for seq, seq_cuts in tries:
                if self._walk(seq, seq_cuts, slidable):
                    return True
        return False

    def _room(self, order: list[int], ring_cuts: list[int]) -> bool:
        """Whether a closed chain may hold with one part fewer, by a rough measure: a
        part whose pocket is an arc (its depth a sagitta, as the square of the arc's
        length) between cuts e apart and d deep could span e * sqrt(limit / d); the
        parts' room to grow must add up to about one part (ROOM of the mean span)."""
        mids = self.segments[ring_cuts].mean(axis=1)
        extent = np.linalg.norm(mids - np.roll(mids, 1, axis=0), axis=1)  # order[i]'s
        depth = np.maximum(self.depths[order], 1e-6 * self.limit)
        span = extent * np.sqrt(self.limit / depth)
        return bool(np.sum(span - extent) >= ROOM * np.mean(span))

    def _walk(self, seq: list[int], cuts: list[int], slidable: np.ndarray) -> bool:
        """Walk one chain; True (and the changes kept) if it joined parts."""
        parts = {i: self.parts[i] for i in seq}
        depths = {i: float(self.depths[i]) for i in seq}
        moved: dict[int, np.ndarray] = {}
        removed: list[int] = []
        here = seq[0]  # the index the part in hand is kept under
        for step, k in enumerate(cuts):
            ahead = seq[step + 1]
            union = join_parts(parts[here], parts[ahead], self.spacing)
            depth = np.inf
            if union is not None:
                depth = union[1]
                if depth <= self.limit:
                    parts[here], depths[here] = union
                    parts[ahead] = None
                    removed.append(k)
                    continue
            if step + 1 >= len(cuts) or not slidable[k] or not np.isfinite(depth):
                break
            slid = self._slide(parts[here], parts[ahead], self.segments[k],
                               self.segments[cuts[step + 1]], depth)
            if slid is None:
                here = ahead
                continue
            chord, grown, grown_depth, rest, rest_depth = slid
            parts[here], depths[here] = grown, grown_depth
            parts[ahead], depths[ahead] = rest, rest_depth
            moved[k] = chord
            here = ahead
        if not removed:
            return False
        for i in seq:
            self.parts[i] = parts[i]
            if parts[i] is not None:
                self.depths[i] = depths[i]
        for k, chord in moved.items():
            self.segments[k] = chord
            self.lengths[k] = float(np.linalg.norm(chord[1] - chord[0]))
            step = (chord[1] - chord[0]) / max(self.lengths[k], 1e-300)
            self.directions[k] = (-step[1], step[0])  # the cut is a level line of its normal
        self.alive[removed] = False
        self.joined += len(removed)
        self.moved += len(moved)
        return True

    def _slide(self, behind: Part, part: Part, cut: np.ndarray, far: np.ndarray,
               union_depth: float):
        """`cut` (between `behind` and `part`) slid into `part` towards its other cut
        `far`, as far as `behind` grown by the slice still holds: the new chord, the grown
        part and its depth, the rest of `part` and its depth; None if it cannot move.

        Both ends move along the part's boundary chains between the two cuts, each the
        same fraction t of its chain. The depth of the grown part rises with t from that
        of `behind` (t = 0) to `union_depth` (t = 1, the whole union, too deep); the root
        is found by regula falsi on the square root of the depth (a sagitta grows as the
        square of its arc, so that is nearly linear in t), bracketed, to SLIDE_TOLERANCE.
        The compiled core does it on the two rings (``cpp/slide.cpp``).
        """
        slid = _core.slide_cut(
            behind[0], part[0],
            np.ascontiguousarray(cut, dtype=float), np.ascontiguousarray(far, dtype=float),
            float(union_depth), self.limit, self.tol, self.spacing, EXACT_HULL_VERTICES,
            SLIDE_TOLERANCE, SLIDE_EVALS)
        if slid is None:
            return None
        chord, grown, grown_depth, rest, rest_depth = slid
        return chord, [grown], grown_depth, [rest], rest_depth
