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

from .. import _core
from ..costs import MINIMA_STRENGTH, boundary_concavity, concave_extremes
from ..metrics import EXACT_HULL_VERTICES
from .cutting import _EXTEND, _SNAP
from .parts import Part, _flat, _unflat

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
    `limit` (see the module notes). The boundary's concavity and extremes are measured
    here; the loop over the cuts is one call of the core (``cpp/refine.cpp``).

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
    segments = np.ascontiguousarray(segments, dtype=float).reshape(-1, 2, 2)
    if len(segments) == 0 or not parts:
        return RefinedCuts(list(parts), np.array(depths, dtype=float), segments.copy(),
                           np.array(lengths, dtype=float),
                           np.array(directions, dtype=float).reshape(-1, 2), 0, 0.0, 0)
    concavity = boundary_concavity(vertices, edges, eps_abs)
    extremes = concave_extremes(vertices, edges, eps_abs, concavity=concavity)
    flat, depths, segments, lengths, directions, moved, shift, tried = _core.refine_cuts(
        *_flat(parts), np.ascontiguousarray(depths, dtype=float), segments,
        np.ascontiguousarray(lengths, dtype=float),
        np.ascontiguousarray(directions, dtype=float).reshape(-1, 2),
        np.ascontiguousarray(vertices, dtype=float),
        np.ascontiguousarray(edges, dtype=np.int64), concavity,
        np.ascontiguousarray(extremes, dtype=np.int64), float(eps_abs), float(spacing),
        float(limit), float(scale), _SNAP, _EXTEND, EXACT_HULL_VERTICES, SLIDE_FRACTION,
        GAIN, MINIMA_STRENGTH)
    return RefinedCuts(_unflat(*flat), depths, segments, lengths, directions, moved, shift,
                       tried)
