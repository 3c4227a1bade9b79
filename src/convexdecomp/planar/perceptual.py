"""The perceptual mode: join parts across the cuts people would not make.

Measured on the 2D Shape Structure Dataset (``benchmarks/shape_structure.py``), the cuts
people's annotations do not place are mostly *weak* ones: neither end sits in concave
boundary (a long body cut in two, a limb cut along its length) and the two parts joined
are only a little deeper than epsilon. Parts are joined across such a cut while the
union is within ``WEAK_SLACK`` times the bound, by the same join as the epsilon mode
(:func:`~convexdecomp.planar.merging.merge_parts`) with a larger limit across weak cuts.
The parts then no longer all hold epsilon: ``part_depth`` reports each one's depth as it
is.
"""

from __future__ import annotations

import numpy as np

from .._core import NearestPoints
from ..costs import boundary_concavity, end_concavity

__all__ = ["join_limits", "WEAK_CONCAVITY", "WEAK_SLACK"]

#: A cut is weak when the mean concavity k of its two ends is at most this.
WEAK_CONCAVITY = 0.5
#: Across a weak cut, parts are joined while the union is within this many bounds.
WEAK_SLACK = 2.0


def join_limits(segments: np.ndarray, vertices: np.ndarray, edges: np.ndarray,
                eps_abs: float, bound: float, tolerance: float) -> np.ndarray:
    """Largest depth a part joined across each cut may have: ``WEAK_SLACK * bound``
    across weak cuts, `bound` across the others.

    Examples
    --------
    >>> bar = np.array([(0, 0), (4, 0), (4.5, 0.5), (5, 0), (9, 0), (9, 2), (5, 2),
    ...                 (4.5, 1.5), (4, 2), (0, 2)], float)  # a notch in either side
    >>> edges = np.column_stack([np.arange(10), (np.arange(10) + 1) % 10])
    >>> cuts = np.array([[[4.5, 0.5], [4.5, 1.5]], [[2.0, 0.0], [2.0, 2.0]]])
    >>> join_limits(cuts, bar, edges, 0.3, 0.3, 1e-9).tolist()  # notch to notch; not
    [0.3, 0.6]
    """
    segments = np.asarray(segments, dtype=float).reshape(-1, 2, 2)
    concavity = boundary_concavity(vertices, edges, eps_abs)
    ends = end_concavity(segments.reshape(-1, 2), NearestPoints(vertices), concavity,
                         tolerance)
    weak = ends.reshape(-1, 2).mean(axis=1) <= WEAK_CONCAVITY
    return np.where(weak, WEAK_SLACK * bound, bound)
