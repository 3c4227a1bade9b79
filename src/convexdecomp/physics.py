"""Convex pieces a 2D physics engine accepts (Box2D allows at most 8 vertices a polygon).

Each part's convex hull is taken (it contains the part, so the pieces cover the shape),
conservatively simplified (an edge is dropped by extending its two neighbours until they
meet, which only grows the hull, while every new corner stays within a tolerance of the
hull), and then, if it still has more than `max_vertices` corners, cut along diagonals into
convex pieces of at most `max_vertices` corners that tile it exactly. On request a part
becomes one circle or one oriented box instead, where that primitive meets the same bound:
it contains the hull and no point of it lies farther than the tolerance from the hull.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

from .errors import ParameterError
from .planar.decomposition import Decomposition

__all__ = ["PRIMITIVES", "Box", "Circle", "check_max_vertices", "check_primitives",
           "convex_pieces", "fit_primitive", "pieces_document", "simplify_convex_outward",
           "split_convex"]

#: The primitive kinds `convex_pieces` may return besides polygons (Box2D's and pymunk's).
PRIMITIVES = ("circle", "box")


@dataclass(frozen=True)
class Circle:
    """A disc: `center` (x, y) and `radius`, in the decomposition's coordinates."""

    center: tuple[float, float]
    radius: float


@dataclass(frozen=True)
class Box:
    """An oriented rectangle: `center`, `half_extents` (along its own axes) and `angle`
    (radians, from the x axis to the first half extent's axis, counter-clockwise).

    Examples
    --------
    >>> Box((1.0, 0.0), (2.0, 0.5), 0.0).vertices().tolist()
    [[-1.0, -0.5], [3.0, -0.5], [3.0, 0.5], [-1.0, 0.5]]
    """

    center: tuple[float, float]
    half_extents: tuple[float, float]
    angle: float

    def vertices(self) -> np.ndarray:
        """The four corners, counter-clockwise (in a frame whose y axis is up)."""
        u = np.array([np.cos(self.angle), np.sin(self.angle)])
        v = np.array([-u[1], u[0]])
        hx, hy = self.half_extents
        signs = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float)
        return np.asarray(self.center) + (signs[:, :1] * hx) * u + (signs[:, 1:] * hy) * v


def simplify_convex_outward(ring: np.ndarray, tolerance: float) -> np.ndarray:
    """Drop corners of a CCW convex polygon while the polygon only grows and every new
    corner stays within `tolerance` of the original polygon (so every point of the result
    does: the farthest point of a convex polygon from a convex set is one of its corners).

    Each step drops the edge whose two neighbours, extended, meet nearest to the original
    polygon (the lowest index on a tie).

    Examples
    --------
    >>> square_with_bevel = np.array([[0, 0], [1, 0], [1, 0.99], [0.99, 1], [0, 1]], float)
    >>> simplify_convex_outward(square_with_bevel, 0.02).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    """
    ring = np.asarray(ring, dtype=float)
    if len(ring) <= 3:
        return ring
    original = Polygon(ring)
    while len(ring) > 3:
        # edge i runs from ring[i] to ring[i + 1]; its neighbours are p0 -> p1 and q0 -> q1
        p0, p1 = np.roll(ring, 1, axis=0), ring
        q0, q1 = np.roll(ring, -1, axis=0), np.roll(ring, -2, axis=0)
        d1, d2 = p1 - p0, q1 - q0
        cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
        meet = cross > 1e-15 * (np.sum(d1 * d1, axis=1) + np.sum(d2 * d2, axis=1))
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((q0 - p1)[:, 0] * d2[:, 1] - (q0 - p1)[:, 1] * d2[:, 0]) / cross
        meet &= t >= 0  # the neighbours meet beyond the edge, not behind it
        if not meet.any():
            break
        apex = p1 + np.where(meet, t, 0.0)[:, None] * d1
        # the distance to the original polygon, not to the current one: the bound holds
        # for the result however many steps moved the same corner outwards
        far = np.where(meet, shapely.distance(original, shapely.points(apex)), np.inf)
        best = int(np.argmin(far))
        if far[best] > tolerance:
            break
        if best + 1 < len(ring):
            ring = np.vstack([ring[:best], apex[best : best + 1], ring[best + 2 :]])
        else:  # the closing edge: its ends are the last corner and the first
            ring = np.vstack([apex[best : best + 1], ring[1:best]])
    return ring


def split_convex(ring: np.ndarray, max_vertices: int) -> list[np.ndarray]:
    """Cut a convex polygon into convex pieces of at most `max_vertices` corners (a fan of
    consecutive corners from corner 0; the pieces tile the polygon).

    Examples
    --------
    >>> octagon = np.array([[np.cos(a), np.sin(a)] for a in np.arange(8) * np.pi / 4])
    >>> [len(p) for p in split_convex(octagon, 4)]
    [4, 4, 4]
    """
    ring = np.asarray(ring, dtype=float)
    if len(ring) <= max_vertices:
        return [ring]
    pieces, start = [], 1
    while start < len(ring) - 1:
        stop = min(start + max_vertices - 2, len(ring) - 1)
        pieces.append(np.vstack([ring[:1], ring[start : stop + 1]]))
        start = stop
    return pieces


def check_max_vertices(max_vertices) -> None:
    """ParameterError unless `max_vertices` is an integer >= 3 (a polygon's least)."""
    if not isinstance(max_vertices, int | np.integer) or max_vertices < 3:
        raise ParameterError(f"max_vertices must be an integer >= 3, got {max_vertices!r}")


def check_primitives(primitives: Sequence[str]) -> tuple[str, ...]:
    """The primitive kinds asked for, in the order given, each once; ParameterError on a
    kind that does not exist, or on anything but a sequence of them (a bare string would be
    read letter by letter).

    Examples
    --------
    >>> check_primitives(["box", "circle", "box"])
    ('box', 'circle')
    """
    try:
        if isinstance(primitives, str):
            raise TypeError
        kinds = tuple(dict.fromkeys(primitives))
    except TypeError:
        raise ParameterError(f"primitives must be a sequence of kinds among "
                             f"{', '.join(PRIMITIVES)}, got {primitives!r}") from None
    unknown = [k for k in kinds if k not in PRIMITIVES]
    if unknown:
        raise ParameterError(f"unknown primitive {unknown[0]!r}: choose among "
                             f"{', '.join(PRIMITIVES)}")
    return kinds


def _circle(hull: Polygon) -> tuple[Circle, float]:
    """GEOS's smallest enclosing circle of `hull`, and how far it strays outside the hull.

    The radius is measured again from the centre to the hull's corners so that the circle
    contains them whatever the rounding. For a disc around a centre inside a convex polygon
    the farthest point from the polygon lies on the normal of its nearest edge, at
    radius - (distance from the centre to the boundary); a centre outside adds its distance.
    """
    # GEOS returns the disc drawn as a polygon whose corners include centre +- radius along
    # both axes, so the middle of its bounds is the centre to a rounding
    x0, y0, x1, y1 = shapely.minimum_bounding_circle(hull).bounds
    centre = shapely.Point((x0 + x1) / 2, (y0 + y1) / 2)
    corners = np.asarray(hull.exterior.coords)
    radius = float(np.max(np.hypot(*(corners - [centre.x, centre.y]).T)))
    inside = hull.exterior.distance(centre) if hull.covers(centre) else -hull.distance(centre)
    return Circle((centre.x, centre.y), radius), radius - inside


def _box(hull: Polygon) -> tuple[Box, float]:
    """GEOS's smallest-area oriented rectangle around `hull`, and how far it strays outside
    the hull (the largest distance of its corners from it: the farthest point of a
    rectangle from a convex polygon is a corner).

    Only the rectangle's direction is taken from GEOS; the extents are the hull's own along
    those axes, so the box contains every hull corner exactly as computed.
    """
    envelope = np.asarray(shapely.oriented_envelope(hull).exterior.coords)
    edge = envelope[1] - envelope[0]
    # the same rectangle for every rotation by a quarter turn: angle in [0, pi / 2)
    angle = float(np.arctan2(edge[1], edge[0]) % (np.pi / 2))
    u = np.array([np.cos(angle), np.sin(angle)])
    v = np.array([-u[1], u[0]])
    corners = np.asarray(hull.exterior.coords)
    a, b = corners @ u, corners @ v
    centre = (a.max() + a.min()) / 2 * u + (b.max() + b.min()) / 2 * v
    box = Box((float(centre[0]), float(centre[1])),
              (float(np.ptp(a) / 2), float(np.ptp(b) / 2)), angle)
    stray = float(np.max(shapely.distance(hull, shapely.points(box.vertices()))))
    return box, stray


def _enclosing_polygon(piece: Circle | Box, sides: int = 1024) -> Polygon:
    """A polygon that contains `piece`: the box itself, or a regular polygon around the
    circle (its sides touch it; 1024 of them stand out by under 5e-6 of the radius)."""
    if isinstance(piece, Box):
        return Polygon(piece.vertices())
    angles = np.arange(sides) * (2 * np.pi / sides)
    outer = piece.radius / np.cos(np.pi / sides)
    return Polygon(np.asarray(piece.center) + outer * np.column_stack([np.cos(angles),
                                                                       np.sin(angles)]))


def fit_primitive(hull: Polygon, tolerance: float, kinds: Sequence[str] = PRIMITIVES,
                  within: Polygon | None = None) -> Circle | Box | None:
    """The smallest-area primitive among `kinds` that contains the convex polygon `hull`
    and lies within `tolerance` of it, or of ``hull | within`` where `within` is given (a
    region the primitive may overlap freely, such as the rest of the shape); None if none
    does.

    The circle tried is the smallest enclosing one, the box the smallest-area oriented
    rectangle (both from GEOS, through shapely); on equal areas the kind given first wins.
    The distance to the hull alone is exact; the one to ``hull | within`` is tested by
    containment in that region grown by `tolerance` (GEOS's buffer, whose arcs are chords,
    so it lies inside the true one) of a polygon that contains the primitive, so a
    primitive this test accepts does meet the bound.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> fit_primitive(box(0, 0, 3, 1), 1e-9)
    Box(center=(1.5, 0.5), half_extents=(1.5, 0.5), angle=0.0)
    >>> octagon = Polygon([(np.cos(a), np.sin(a)) for a in np.arange(8) * np.pi / 4])
    >>> circle = fit_primitive(octagon, 0.1)
    >>> bool(np.allclose(circle.center, 0, atol=1e-12)), round(circle.radius, 12)
    (True, 1.0)
    >>> fit_primitive(octagon, 0.01) is None
    True
    """
    tolerance = float(tolerance)
    best, best_area = None, np.inf
    for kind in check_primitives(kinds):
        piece, stray = (_circle if kind == "circle" else _box)(hull)
        area = (np.pi * piece.radius ** 2 if isinstance(piece, Circle)
                else 4 * piece.half_extents[0] * piece.half_extents[1])
        if area >= best_area:
            continue
        if stray > tolerance:
            if within is None:
                continue
            outline = _enclosing_polygon(piece)
            # only what lies within tolerance of the primitive can hold it: the region is
            # clipped to its bounds grown by the tolerance before the (costly) buffer
            x0, y0, x1, y1 = outline.bounds
            near = within.intersection(shapely.box(x0 - tolerance, y0 - tolerance,
                                                   x1 + tolerance, y1 + tolerance))
            if not shapely.union(hull, near).buffer(tolerance).covers(outline):
                continue
        best, best_area = piece, area
    return best


def convex_pieces(result: Decomposition, max_vertices: int = 8,
                  tolerance: float | None = None,
                  primitives: Sequence[str] = ()) -> list[np.ndarray | Circle | Box]:
    """Convex pieces that together cover the shape: CCW (k, 2) vertex arrays and, where
    asked for and where one fits, circles and boxes.

    Every piece contains its part's convex hull or tiles a polygon that does. A polygon
    piece lies within `tolerance` of its part's hull; a primitive, within `tolerance` of
    its part's hull or of the shape (it may overlap the neighbouring parts, as the hulls
    do), so the pieces' union still lies within `tolerance` of the hulls' union. A part
    becomes one primitive only where one meets that bound (the smallest in area where
    both do); otherwise it gives polygons as without `primitives`. The pieces come part by
    part, in the order of ``result.hulls``.

    Parameters
    ----------
    result : Decomposition
    max_vertices : int
        Most corners a polygon piece may have (at least 3; Box2D: 8).
    tolerance : float, optional
        How far a piece may stray outside its part's hull (a primitive: outside its part's
        hull and the shape), in input units (default 0.002 R).
    primitives : sequence of str
        Kinds a part may become instead of polygons, among ``"circle"`` and ``"box"``
        (default none: polygons only).

    Examples
    --------
    >>> from convexdecomp import decompose
    >>> u = decompose([[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]])
    >>> [len(p) for p in convex_pieces(u, 8)]
    [4, 4, 4]
    >>> [type(p).__name__ for p in convex_pieces(u, 8, primitives=("circle", "box"))]
    ['Box', 'Box', 'Box']
    """
    check_max_vertices(max_vertices)
    kinds = check_primitives(primitives)
    tolerance = 0.002 * result.R if tolerance is None else float(tolerance)
    pieces: list[np.ndarray | Circle | Box] = []
    for hull in result.hulls:
        if hull.geom_type != "Polygon" or hull.area <= 0:
            continue
        primitive = fit_primitive(hull, tolerance, kinds, result.shape) if kinds else None
        if primitive is not None:
            pieces.append(primitive)
            continue
        ring = np.asarray(hull.exterior.coords)[:-1]
        if not hull.exterior.is_ccw:
            ring = ring[::-1]
        ring = simplify_convex_outward(ring, tolerance)
        pieces += split_convex(ring, int(max_vertices))
    return pieces


def pieces_document(result: Decomposition,
                    pieces: list[np.ndarray | Circle | Box]) -> dict:
    """The ``--pieces`` JSON: the pieces in a y-up frame, and the units.

    Image inputs are mapped to x = column, y = -row (pixels, y up), which turns the image's
    clockwise into counter-clockwise and a box's angle into its negative; polygon inputs
    keep their coordinates and units. A polygon is ``{"vertices"}``, counter-clockwise (as
    without primitives, so it reads the same either way); a circle is ``{"type": "circle",
    "center", "radius"}``, a box ``{"type": "box", "center", "half_extents", "angle"}``.

    Examples
    --------
    >>> from convexdecomp import decompose
    >>> square = decompose([[0, 0], [2, 0], [2, 2], [0, 2]])
    >>> pieces_document(square, convex_pieces(square, primitives=["box"]))["pieces"]
    [{'type': 'box', 'center': [1.0, 1.0], 'half_extents': [1.0, 1.0], 'angle': 0.0}]
    """
    image = result.metadata.get("kind") == "image"
    flip = np.array([1.0, -1.0]) if image else np.ones(2)
    out = []
    for piece in pieces:
        if isinstance(piece, Circle):
            out.append({"type": "circle", "center": (np.asarray(piece.center) * flip).tolist(),
                        "radius": piece.radius})
        elif isinstance(piece, Box):
            out.append({"type": "box", "center": (np.asarray(piece.center) * flip).tolist(),
                        "half_extents": list(piece.half_extents),
                        "angle": -piece.angle if image else piece.angle})
        else:
            xy = piece * flip
            area2 = np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1])
            out.append({"vertices": (xy[::-1] if area2 < 0 else xy).tolist()})
    units = ("pixels; x = column, y = -row (y up)" if image
             else "the input's own units and axes")
    polygons = [p for p in pieces if isinstance(p, np.ndarray)]
    return {"pieces": out, "units": units,
            "max_vertices": max(len(p) for p in polygons) if polygons else 0}
