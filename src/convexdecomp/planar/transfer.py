"""Cuts found on a working copy of a polygon, carried back onto the polygon itself.

The engine may decompose a simplified copy of the user's polygon (boundary detail far
below epsilon removed, :mod:`convexdecomp.planar.simplify`) or one opened by a hair at a
pinch (:func:`convexdecomp.planar.shape.sweepable_pieces`). Its cuts end on the copy's
boundary, which lies within the copy's deviation of the polygon's. Each cut is a segment
of a line that crosses the polygon's boundary near each of its ends, so the cut is moved
along its own line to the crossing nearest each end: the parts are then the user's own
polygon split along straight chords, every vertex of the input on some part, and their
union the input up to floating point.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from .cutting import snap_to_vertices

__all__ = ["carry_cuts"]


def carry_cuts(segments: np.ndarray, polygon: Polygon | MultiPolygon, reach: float,
               snap: float = 0.0) -> np.ndarray:
    """Move each cut's ends along its line onto the boundary of `polygon`.

    Parameters
    ----------
    segments : (K, 2, 2) float
        Cuts whose ends lie within `reach` of the boundary of `polygon`.
    polygon : shapely.Polygon or MultiPolygon
    reach : float
        How far past (or short of) an end to look for the boundary: a few times the
        deviation between the two boundaries.
    snap : float
        An end that lands this near a vertex of `polygon` is put on the vertex: a cut the
        copy ended at a pinch (opened there by a hair) ends at the pinch itself.

    Returns
    -------
    (K, 2, 2) float
        The cuts, each end at the crossing of its line with the boundary nearest to it
        (an end with no crossing within `reach` stays where it was).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> cut = np.array([[[0.0, 0.999], [2.0, 1.0]]])  # across a 2 x 2 square, ends inside
    >>> carry_cuts(cut, box(-0.001, 0, 2.001, 2), 0.01).round(6).tolist()
    [[[-0.001, 0.999], [2.001, 1.000001]]]
    """
    segments = np.array(segments, dtype=float).reshape(-1, 2, 2)
    if len(segments) == 0:
        return segments
    a, b = segments[:, 0], segments[:, 1]
    length = np.linalg.norm(b - a, axis=1)
    unit = (b - a) / np.where(length > 0, length, 1.0)[:, None]
    # Look from the middle of each cut to `reach` past each end: a crossing there is
    # the boundary this end stood for (a shorter cut keeps the middle as the divide).
    lines = shapely.linestrings(np.stack([a - reach * unit, b + reach * unit], axis=1))
    crossings = shapely.intersection(lines, polygon.boundary)
    points, owner = shapely.get_coordinates(crossings, return_index=True)
    t = np.einsum("ij,ij->i", points - a[owner], unit[owner])  # along each cut from a
    out = segments.copy()
    # Walking out from the middle of a cut, the first crossing on each side is where
    # its line leaves the polygon: the end it stands for, if it is within `reach`.
    half = length[owner] / 2
    for end, side in ((0, t < half), (1, t >= half)):
        first = _first_per_owner(owner[side], np.abs(t[side] - half[side]))
        hit = np.nonzero(side)[0][first]
        near = np.abs(t[hit] - (length[owner[hit]] if end else 0.0)) <= reach
        out[owner[hit[near]], end] = points[hit[near]]
    if snap > 0:
        snap_to_vertices(out, polygon, snap)
    return out


def _first_per_owner(owner: np.ndarray, distance: np.ndarray) -> np.ndarray:
    """Index of the smallest `distance` for each distinct `owner`."""
    if len(owner) == 0:
        return np.empty(0, dtype=int)
    order = np.lexsort((distance, owner))
    return order[np.r_[True, owner[order][1:] != owner[order][:-1]]]
