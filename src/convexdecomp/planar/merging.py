"""Undo the cuts that the bound does not need: join parts across a cut while the union
stays within epsilon.

The cover minimises cut length for the rows it was given, and the rows are a sample of
the constraints: a cut can end up separating two parts whose union is itself within
epsilon (a sliver cut off a tip, two halves of a part split by a local fix-up). Removing
such a cut lowers both the number of parts and the cut length while every part still
holds, so it is always an improvement. Longest cuts are tried first.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon

from ..metrics import depth_concavity
from .cutting import chord_sides, part_index

__all__ = ["merge_parts"]


def merge_parts(parts: list[Polygon], depths: np.ndarray, segments: np.ndarray,
                lengths: np.ndarray, *, offset: float, spacing: float,
                limit: float | np.ndarray) -> tuple[list[Polygon], np.ndarray, int]:
    """Join the two parts on either side of a cut while their union is within `limit`.

    Parameters
    ----------
    parts : list of Polygon
        A partition of a polygon by the chords `segments`.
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
    >>> from shapely.geometry import box
    >>> halves = [box(0, 0, 1, 1), box(1, 0, 2, 1)]
    >>> cut = np.array([[[1.0, 0.0], [1.0, 1.0]]])
    >>> out, _, joined = merge_parts(halves, np.zeros(2), cut, np.ones(1), offset=1e-6,
    ...                              spacing=0.01, limit=0.1)
    >>> len(out), joined, out[0].area
    (1, 1, 2.0)
    """
    parts = list(parts)
    depths = np.asarray(depths, dtype=float).copy()
    if len(segments) == 0 or len(parts) < 2:
        return parts, depths, 0
    side_a, side_b = chord_sides(segments, offset)
    ia, ib = part_index(parts, side_a), part_index(parts, side_b)
    limits = np.broadcast_to(np.asarray(limit, dtype=float), (len(segments),))
    root = list(range(len(parts)))

    def find(i: int) -> int:
        while root[i] != i:
            root[i] = root[root[i]]
            i = root[i]
        return i

    version = [0] * len(parts)
    failed: set[tuple[int, int, int, int, float]] = set()
    joined = 0
    order = np.argsort(-lengths, kind="stable")
    changed = True
    while changed:
        changed = False
        for k in order.tolist():
            if ia[k] < 0 or ib[k] < 0:
                continue
            a, b = find(int(ia[k])), find(int(ib[k]))
            if a == b:
                continue
            a, b = min(a, b), max(a, b)
            key = (a, b, version[a], version[b], float(limits[k]))
            if key in failed:
                continue
            union = shapely.union(parts[a], parts[b])
            if union.geom_type != "Polygon":
                failed.add(key)
                continue
            depth = depth_concavity(union, spacing)[0]
            if depth > limits[k]:
                failed.add(key)
                continue
            parts[a], depths[a] = shapely.orient_polygons(union), depth
            root[b] = a
            version[a] += 1
            joined += 1
            changed = True
    keep = [i for i in range(len(parts)) if find(i) == i]
    order_parts = sorted(keep, key=lambda i: -parts[i].area)
    return [parts[i] for i in order_parts], depths[order_parts], joined
