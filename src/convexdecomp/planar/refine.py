"""Cut refinement: move each chosen cut to where people would put it, keeping the bound.

The paper leaves this out (section 3.3, end: "we can adjust their positions according to
the local structure of the shape"). The cover picks cuts among level lines of a few
height functions; a level line that starts at a concave corner ends wherever it meets
the far side, not at the opposite concave corner where people end the cut. Here each
cut's ends slide along the boundary to the concave extremes near them (the minima rule,
:func:`convexdecomp.costs.concave_extremes`), which also turns the cut, and the cut is
moved to the candidate of least *minima cost* (length times one less 0.8 of its ends'
mean concavity, :mod:`convexdecomp.costs`: shorter, and ending at concave extremes)
that

- lies inside the union of the two parts it separates and cuts it in exactly two, and
- leaves both new parts within the bound, measured exactly as every part is measured.

One cut at a time, each judged on the parts as they stand after the moves before it.
Ends that lie on another cut (T-junctions), and cuts another cut ends on, stay where
they are, so the other cuts remain valid. A local search: it never adds or removes a
part, and every part it leaves was verified.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._core import NearestPoints
from ..costs import boundary_concavity, concave_extremes, end_concavity, minima_price
from .cutting import chord_sides, split_in_two
from .merging import join_parts
from .parts import Part, part_index, ring_segments, segment_distances

__all__ = ["RefinedCuts", "refine_cuts"]

#: How far along the boundary (straight-line distance) an end may slide, as a fraction
#: of the cut's length, and at least epsilon.
SLIDE_FRACTION = 0.75
#: A move must lower the minima cost by at least this fraction.
GAIN = 1e-3


@dataclass
class RefinedCuts:
    """Parts and cuts after refinement, and what moved."""

    parts: list[Part]
    depths: np.ndarray
    segments: np.ndarray
    lengths: np.ndarray
    directions: np.ndarray
    moved: int
    shift: float  # largest distance an end moved, input units
    tried: int  # candidate cuts whose parts were measured


def refine_cuts(
    parts: list[Part], depths: np.ndarray, segments: np.ndarray, lengths: np.ndarray,
    directions: np.ndarray, *, vertices: np.ndarray, edges: np.ndarray, eps_abs: float,
    spacing: float, limit: float, scale: float,
) -> RefinedCuts:
    """Slide and turn each cut towards concave extremes while its parts stay within
    `limit` (see the module notes).

    Parameters
    ----------
    parts, depths
        The parts of a polygon, each as its rings (:mod:`convexdecomp.planar.parts`),
        and their depth concavity (input units).
    segments, lengths, directions
        The cuts: (K, 2, 2), (K,), (K, 2).
    vertices, edges
        The polygon's boundary (:class:`~convexdecomp.planar.shape.PlanarShape`): the
        polygon that `parts` partition.
    eps_abs : float
        Epsilon in input units: the radius over which boundary concavity is measured.
    spacing, limit
        The depth measure's sampling step and the bound every part must keep.
    scale : float
        R of the shape (for tolerances).

    Examples
    --------
    A bar with a notch in each side, cut beside the notches: the cut moves to join them.

    >>> from shapely.geometry import Polygon
    >>> from convexdecomp.planar.cutting import face_depths
    >>> from convexdecomp.planar.shape import PlanarShape
    >>> bar = Polygon([(0, 0), (4, 0), (4.5, 0.5), (5, 0), (9, 0), (9, 2), (5, 2),
    ...                (4.5, 1.5), (4, 2), (0, 2)])
    >>> cut = np.array([[[5.2, 0.0], [5.2, 2.0]]])
    >>> faces, depths, _, _ = face_depths(bar, cut, 9.0, 0.01)
    >>> shape = PlanarShape(bar)
    >>> out = refine_cuts(faces.parts(), depths, cut, np.array([2.0]), np.array([[1.0, 0]]),
    ...                   vertices=shape.vertices, edges=shape.edges, eps_abs=0.6,
    ...                   spacing=0.01, limit=0.6, scale=9.0)
    >>> out.moved, out.segments[0].tolist()
    (1, [[4.5, 0.5], [4.5, 1.5]])
    """
    segments = np.array(segments, dtype=float).reshape(-1, 2, 2)
    lengths = np.array(lengths, dtype=float)
    directions = np.array(directions, dtype=float).reshape(-1, 2)
    parts, depths = list(parts), np.array(depths, dtype=float)
    out = RefinedCuts(parts, depths, segments, lengths, directions, 0, 0.0, 0)
    if len(segments) == 0:
        return out
    tol = 1e-6 * scale
    concavity = boundary_concavity(vertices, edges, eps_abs)
    extremes = concave_extremes(vertices, edges, eps_abs, concavity=concavity)
    ends = segments.reshape(-1, 2)
    on_boundary = segment_distances(ends, vertices[edges]) < tol
    on_boundary = on_boundary.reshape(-1, 2)
    # A cut that another cut ends on holds that cut up: it stays.
    held = np.zeros(len(segments), dtype=bool)
    for k in range(len(segments)):
        near = segment_distances(ends, segments[k]) < tol
        near[2 * k:2 * k + 2] = False
        # Ends shared with this cut's own ends are a corner both leave from, not a T.
        own = np.linalg.norm(ends[:, None] - segments[k][None],
                             axis=2).min(axis=1) < tol
        held[k] = bool(np.any(near & ~own))

    tree = NearestPoints(vertices)
    extreme_points = vertices[extremes]

    def owners() -> np.ndarray:
        """(K, 2): the parts on either side of each cut."""
        side_a, side_b = chord_sides(segments, 1e-6 * scale)
        return np.column_stack([part_index(parts, side_a), part_index(parts, side_b)])

    owner = owners()
    for k in np.argsort(-lengths, kind="stable").tolist():
        a, b = (int(i) for i in owner[k])
        if held[k] or a < 0 or b < 0 or a == b or not on_boundary[k].any():
            continue
        joined = join_parts(parts[a], parts[b])
        if joined is None:
            continue
        # the union's ring as GEOS's union returns it (clockwise), which the pieces are
        # measured and noded on, as before the joins were compiled
        union_ring = joined[0][0][::-1].copy()
        p, q = segments[k]
        reach = max(SLIDE_FRACTION * lengths[k], eps_abs)
        union_edge = ring_segments(joined[0][0])
        options = []
        for end, other, free in ((p, q, on_boundary[k, 0]), (q, p, on_boundary[k, 1])):
            here = [end]
            if free and len(extreme_points):
                v = extreme_points
                to_end = np.linalg.norm(v - end, axis=1)
                v = v[(to_end <= reach) & (to_end < np.linalg.norm(v - other, axis=1))]
                if len(v):
                    v = v[segment_distances(v, union_edge) < tol]
                here += list(v)
            options.append(np.array(here))
        ends_p, ends_q = options
        pairs_p = np.repeat(ends_p, len(ends_q), axis=0)
        pairs_q = np.tile(ends_q, (len(ends_p), 1))
        ends_k = np.column_stack([end_concavity(pairs_p, tree, concavity, tol),
                                  end_concavity(pairs_q, tree, concavity, tol)])
        scores = minima_price(np.linalg.norm(pairs_q - pairs_p, axis=1), ends_k)
        now = scores[0]  # the cut as it is: the first option of each end
        for i in np.argsort(scores, kind="stable").tolist():
            if scores[i] >= now * (1 - GAIN):
                break
            pa, pb = pairs_p[i], pairs_q[i]
            split = split_in_two(union_ring, pa, pb, scale, tol, spacing)
            if split is None:
                continue
            pieces, piece_depths = split
            out.tried += 1
            if max(piece_depths) > limit:
                continue
            parts[a], parts[b] = pieces
            depths[a], depths[b] = piece_depths
            out.shift = max(out.shift, float(np.linalg.norm(pa - p)),
                            float(np.linalg.norm(pb - q)))
            segments[k] = (pa, pb)
            lengths[k] = float(np.linalg.norm(pb - pa))
            step = (pb - pa) / max(lengths[k], 1e-300)
            directions[k] = (-step[1], step[0])  # the cut is a level line of its normal
            out.moved += 1
            owner = owners()
            break
    out.parts, out.depths = parts, depths
    return out
