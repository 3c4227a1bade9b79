"""Holes cut open: the shortest chords that join every ring of a polygon into one tree.

A part that keeps a hole is as deep as the hole is far from the part's hull, so every
hole of a shape that is not already within epsilon must end up joined by cuts to the
outer ring or to another hole. With holes, though, one chord no longer separates a pair
alone (DESIGN.md section 1, "Holes"), and constraint generation with path rows converges
slowly. So holes are opened first: with the rings as the nodes of a graph and every
candidate chord that joins two different rings as an edge, the chords of a minimum
spanning tree (Kruskal, skipping a chord that crosses one already taken) are the cheapest
set of chords after which the shape is simply connected. The shape minus thin slits along
those chords is then a polygon without holes, where every chord separates and every row
is exact (the tree case of :mod:`convexdecomp.planar.sweep`). The opening chords are
cuts like any other: they are part of the result and of its cut length.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon

from .shape import PlanarShape
from .unionfind import UnionFind

__all__ = ["SLIT_WIDTH", "opening_chords", "slit_open"]

#: Width of the slit cut along an opening chord, as a fraction of R: far below any
#: concavity that matters, far above the 1e-9 R at which vertices are merged.
SLIT_WIDTH = 1e-7


def opening_chords(shape: PlanarShape, directions: np.ndarray, cost=None):
    """The chords, one per hole, that join all rings of `shape` at the least cost.

    Parameters
    ----------
    shape : PlanarShape
        A connected polygon with holes.
    directions : (t, 2) float
        Directions whose chords are the candidates.
    cost : callable, optional
        ``cost(segments, lengths)`` of each candidate (default: its length).

    Returns
    -------
    segments : (K, 2, 2) float
    lengths : (K,) float
    directions : (K, 2) float
        K <= holes; fewer only if no candidate chord joins some ring to the rest.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> from convexdecomp.directions import half_circle_directions
    >>> frame = PlanarShape(box(0, 0, 4, 4).difference(box(1, 1, 3, 3)))
    >>> segments, lengths, _ = opening_chords(frame, half_circle_directions(16))
    >>> len(segments), round(float(lengths[0]), 4)  # across one side of the frame
    (1, 1.0)
    """
    ring_of_edge = shape.ring_of_vertex[shape.edges[:, 0]]
    found = []
    for d in directions:
        sweep = shape.sweep(d)
        rings = ring_of_edge[sweep.chord_end_edge]
        joins = (rings[:, 0] != rings[:, 1]) & (sweep.chord_length > 0)
        for k in np.nonzero(joins)[0]:
            found.append((sweep.chord_segment[k], sweep.chord_length[k], sweep.direction,
                          int(rings[k, 0]), int(rings[k, 1])))
    if not found:
        return np.empty((0, 2, 2)), np.empty(0), np.empty((0, 2))
    segments = np.array([f[0] for f in found])
    lengths = np.array([f[1] for f in found])
    price = lengths if cost is None else cost(segments, lengths)
    tree = UnionFind(shape.holes + 1)
    taken: list[int] = []
    for k in np.lexsort((lengths, price)).tolist():
        a, b = found[k][3], found[k][4]
        if tree.connected(a, b) or _crosses_any(segments[k], segments[taken]):
            continue
        tree.join(a, b)
        taken.append(k)
        if len(taken) == shape.holes:
            break
    return segments[taken], lengths[taken], np.array([found[k][2] for k in taken]).reshape(-1, 2)


def slit_open(polygon: Polygon, segments: np.ndarray, width: float) -> list[Polygon]:
    """`polygon` minus a slit of `width` along each chord: its pieces, largest first.

    Each slit runs a little past the chord's ends so that it cuts cleanly through the
    boundary the chord ends on.
    """
    if len(segments) == 0:
        return [polygon]
    a, b = segments[:, 0], segments[:, 1]
    unit = (b - a) / np.linalg.norm(b - a, axis=1, keepdims=True)
    lines = shapely.linestrings(np.stack([a - 2 * width * unit, b + 2 * width * unit], axis=1))
    slits = shapely.union_all(shapely.buffer(lines, width / 2, cap_style="flat"))
    pieces = [p for p in shapely.get_parts(polygon.difference(slits))
              if p.geom_type == "Polygon" and p.area > 0]
    return sorted(pieces, key=lambda p: -p.area)


def _crosses_any(segment: np.ndarray, others: np.ndarray) -> bool:
    """True where `segment` crosses (or touches) one of `others` inside the polygon."""
    if len(others) == 0:
        return False
    return bool(shapely.intersects(shapely.linestrings(segment),
                                   shapely.linestrings(others)).any())
