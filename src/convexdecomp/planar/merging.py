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
from .parts import Part, _flat, _unflat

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
    segments = np.ascontiguousarray(segments, dtype=float).reshape(-1, 2, 2)
    lengths = np.ascontiguousarray(lengths, dtype=float)
    directions = np.ascontiguousarray(directions, dtype=float).reshape(-1, 2)
    depths = np.ascontiguousarray(depths, dtype=float)
    if not parts:
        return ShiftedCuts([], depths, segments, lengths, directions, 0, 0)
    # The walk is one call of the core (``cpp/chains.cpp``): the chains, each walk's joins
    # and slides (``cpp/slide.cpp``), until no walk removes a part.
    flat, depths, segments, lengths, directions, joined, moved = _core.shift_joins(
        np.ascontiguousarray(boundary, dtype=float).reshape(-1, 2, 2), *_flat(parts), depths,
        segments, lengths, directions, float(spacing), SHIFT_TARGET * limit, 1e-6 * scale,
        EXACT_HULL_VERTICES, SLIDE_TOLERANCE, SLIDE_EVALS, ROOM, bool(closed_only))
    return ShiftedCuts(_unflat(*flat), depths, segments, lengths, directions, joined, moved)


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
#: part (``has_room`` in ``cpp/chains.cpp``). Measured on 120 random coarse rings: every
#: walk that removed a part had a room of 1.02 or more, and three in four of those that
#: removed none had less than 0.8, which they now skip.
ROOM = 0.8
