"""2D physics pieces: convex, at most max_vertices corners, covering the shape and no
farther than the tolerance from the parts' hulls; circles and boxes only where asked for and
where they meet that same bound. Dropping them in Box2D and pymunk: test_simulators.py."""

import functools
import json
from importlib.resources import files

import numpy as np
import pytest
import shapely
from conftest import FRAME
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon, box

from convexdecomp import decompose
from convexdecomp.cli import main
from convexdecomp.errors import ParameterError
from convexdecomp.physics import (
    Box,
    Circle,
    convex_pieces,
    fit_primitive,
    pieces_document,
    simplify_convex_outward,
    split_convex,
)

EXAMPLES = files("convexdecomp") / "examples"
#: A disc on a stick: the disc part fits a circle and the stick a box at the default
#: tolerance (the disc's 128-gon strays from its circle by 3e-4 of the radius).
LOLLIPOP = shapely.union_all([box(-0.15, 0, 0.15, 2.05), Point(0, 2.6).buffer(0.6, 32)])


def is_convex_ccw(ring):
    edges = np.roll(ring, -1, axis=0) - ring
    turns = edges[:, 0] * np.roll(edges[:, 1], -1) - edges[:, 1] * np.roll(edges[:, 0], -1)
    return np.all(turns >= -1e-9)


@pytest.mark.parametrize("max_vertices", [3, 4, 8])
def test_pieces_are_small_convex_and_cover_the_shape(max_vertices):
    result = decompose(str(files("convexdecomp") / "examples" / "fork-1.gif"))
    pieces = convex_pieces(result, max_vertices)
    assert all(3 <= len(p) <= max_vertices and is_convex_ccw(p) for p in pieces)
    cover = shapely.union_all([Polygon(p) for p in pieces])
    assert result.shape.difference(cover).area <= 1e-9 * result.shape.area


def test_simplification_only_grows_and_splitting_tiles():
    angles = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    circle = np.column_stack([np.cos(angles), np.sin(angles)])
    simple = simplify_convex_outward(circle, 0.05)
    assert len(simple) < 40 and Polygon(simple).contains(Polygon(circle).buffer(-1e-12))
    tiles = split_convex(simple, 5)
    assert sum(Polygon(t).area for t in tiles) == pytest.approx(Polygon(simple).area)


def test_cli_writes_pieces_with_units_and_ccw_y_up(tmp_path):
    out = tmp_path / "pieces.json"
    assert main(["decompose", "example:fork-1.gif", "--pieces", str(out),
                 "--max-vertices", "6"]) == 0
    document = json.loads(out.read_text())
    assert "y = -row" in document["units"]
    for piece in document["pieces"]:
        ring = np.array(piece["vertices"])
        assert len(ring) <= 6 and is_convex_ccw(ring)
        assert np.all(ring[:, 1] <= 0)  # image rows are >= 0, so y = -row is <= 0
    assert main(["decompose", "example:fork-1.gif", "--pieces", str(tmp_path / "p.json"),
                 "--max-vertices", "2"]) == 2


def piece_outline(piece, sides=720):
    """Points on a piece's boundary: its corners, or points on its circle."""
    if isinstance(piece, Circle):
        angles = np.arange(sides) * (2 * np.pi / sides)
        return np.asarray(piece.center) + piece.radius * np.column_stack([np.cos(angles),
                                                                          np.sin(angles)])
    return piece.vertices() if isinstance(piece, Box) else piece


def contains_points(piece, points, slack):
    """Which points `piece` holds, to `slack` (independent of the fitting code)."""
    if isinstance(piece, Circle):
        return np.hypot(*(points - piece.center).T) <= piece.radius + slack
    ring = piece.vertices() if isinstance(piece, Box) else piece
    return shapely.covers(Polygon(ring).buffer(slack), shapely.points(points))


def assert_pieces_meet_the_bound(result, pieces, tolerance):
    """Every part lies in the pieces; every piece within `tolerance` of the hulls' union."""
    slack = 1e-9 * result.R
    hulls = shapely.union_all(result.hulls)
    corners = shapely.get_coordinates(result.parts)
    inside = np.zeros(len(corners), bool)
    for piece in pieces:
        outline = piece_outline(piece)
        assert shapely.distance(hulls, shapely.points(outline)).max() <= tolerance + slack
        if not isinstance(piece, Circle):
            assert len(outline) <= 8 and is_convex_ccw(outline)
        inside |= contains_points(piece, corners, slack)
    assert inside.all(), "a corner of a part lies in no piece"
    drawn = [Point(p.center).buffer(p.radius, 256) if isinstance(p, Circle)
             else Polygon(piece_outline(p)) for p in pieces]  # drawn discs lie inside
    assert result.shape.difference(shapely.union_all(drawn)).area <= 1e-5 * result.shape.area


@functools.cache
def example(name):
    return decompose(str(EXAMPLES / name))


def test_default_pieces_are_polygons_and_primitives_only_on_request():
    result = decompose(FRAME)
    plain = convex_pieces(result)
    assert all(isinstance(p, np.ndarray) for p in plain)
    assert all(set(p) == {"vertices"} for p in pieces_document(result, plain)["pieces"])
    mixed = convex_pieces(result, primitives=("circle", "box"))
    assert [type(p) for p in mixed] == [Box] * 4  # the frame's parts are rectangles
    assert_pieces_meet_the_bound(result, mixed, 0.002 * result.R)


def test_a_disc_becomes_a_circle_and_a_stick_a_box():
    result = decompose(LOLLIPOP)
    pieces = convex_pieces(result, primitives=("circle", "box"))
    assert sorted(type(p).__name__ for p in pieces) == ["Box", "Circle"]
    circle = next(p for p in pieces if isinstance(p, Circle))
    assert np.allclose(circle.center, (0, 2.6), atol=1e-3) and circle.radius >= 0.6 - 1e-3
    assert_pieces_meet_the_bound(result, pieces, 0.002 * result.R)
    only_boxes = convex_pieces(result, primitives=("box",))
    assert not any(isinstance(p, Circle) for p in only_boxes)
    assert len(convex_pieces(result)) > len(pieces)  # the disc takes several 8-gons


def read_back(result, document):
    """The document's pieces as Python pieces again, in the decomposition's own frame (an
    image's y = -row flipped back), written here from the documented fields alone."""
    flip = np.array([1.0, -1.0]) if result.metadata.get("kind") == "image" else np.ones(2)
    sign = flip[1]
    pieces = []
    for d in document["pieces"]:
        kind = d.get("type", "polygon")
        if kind == "polygon":
            ring = np.array(d["vertices"]) * flip
            pieces.append(ring[::-1] if sign < 0 else ring)  # a flip turns CCW to CW
        elif kind == "circle":
            pieces.append(Circle(tuple(np.array(d["center"]) * flip), d["radius"]))
        else:
            pieces.append(Box(tuple(np.array(d["center"]) * flip), tuple(d["half_extents"]),
                              sign * d["angle"]))
    return pieces


@pytest.mark.parametrize(("name", "kinds"), [("camel-1.gif", {Circle, Box}),
                                             ("glyph_B.geojson", {Box})])
def test_primitives_on_the_examples_meet_the_bound_as_written(name, kinds):
    result = example(name)
    for tolerance_r in (0.002, 0.06):
        tolerance = tolerance_r * result.R
        pieces = convex_pieces(result, 8, tolerance, primitives=("circle", "box"))
        assert_pieces_meet_the_bound(result, pieces, tolerance)
        assert len(pieces) <= len(convex_pieces(result, 8, tolerance))
        written = read_back(result, pieces_document(result, pieces))
        assert_pieces_meet_the_bound(result, written, tolerance)
        if tolerance_r == 0.06:  # the primitives are there to be checked
            assert {type(p) for p in written} >= kinds


@st.composite
def convex_polygons(draw):
    """Hulls of points near a circle, a rotated rectangle or anywhere: primitives fit
    some of them and not others."""
    kind = draw(st.sampled_from(["circle", "rectangle", "any"]))
    n = draw(st.integers(4, 60))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if kind == "circle":
        angles = rng.uniform(0, 2 * np.pi, n)
        points = np.column_stack([np.cos(angles), np.sin(angles)])
    elif kind == "rectangle":
        points = rng.uniform(-1, 1, (n, 2)) * [2.0, 0.5]
        points[:4] = [[-2, -0.5], [2, -0.5], [2, 0.5], [-2, 0.5]]
        angle = rng.uniform(0, np.pi)
        points = points @ [[np.cos(angle), np.sin(angle)], [-np.sin(angle), np.cos(angle)]]
    else:
        points = rng.normal(size=(n, 2))
    points = points * (1 + rng.normal(0, draw(st.sampled_from([0, 1e-4, 1e-2])), points.shape))
    return shapely.convex_hull(shapely.multipoints(points + rng.uniform(-5, 5, 2)))


@settings(max_examples=150, deadline=None)
@given(convex_polygons(), st.sampled_from([1e-6, 1e-3, 1e-2, 1e-1]))
def test_a_fitted_primitive_holds_the_hull_and_stays_within_tolerance(hull, tolerance):
    if hull.geom_type != "Polygon":
        return
    piece = fit_primitive(hull, tolerance)
    if piece is None:
        return
    corners = shapely.get_coordinates(hull)
    assert contains_points(piece, corners, 1e-9).all()
    assert shapely.distance(hull, shapely.points(piece_outline(piece))).max() <= tolerance + 1e-9


@settings(max_examples=100, deadline=None)
@given(convex_polygons(), st.floats(1e-4, 0.2))
def test_simplified_hull_holds_the_original_and_stays_within_tolerance(hull, tolerance):
    if hull.geom_type != "Polygon":
        return
    ring = np.asarray(shapely.orient_polygons(hull).exterior.coords)[:-1]
    simple = simplify_convex_outward(ring, tolerance)
    assert Polygon(simple).buffer(1e-9).covers(hull) and is_convex_ccw(simple)
    assert shapely.distance(hull, shapely.points(simple)).max() <= tolerance * (1 + 1e-9)


@st.composite
def discs_and_bars(draw):
    """One polygon made of a few discs and rotated bars that overlap."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    pieces = []
    for _ in range(draw(st.integers(1, 3))):
        pieces.append(Point(rng.uniform(0, 2, 2)).buffer(rng.uniform(0.4, 1.0), 16))
    for _ in range(draw(st.integers(1, 3))):
        bar = shapely.affinity.rotate(box(-1.2, -0.2, 1.2, 0.2), rng.uniform(0, 180))
        pieces.append(shapely.affinity.translate(bar, *rng.uniform(0, 2, 2)))
    shape = shapely.union_all(pieces)
    return max(getattr(shape, "geoms", [shape]), key=lambda g: g.area)


@settings(max_examples=8, deadline=None)
@given(discs_and_bars(), st.sampled_from([0.002, 0.02, 0.06]))
def test_pieces_with_primitives_cover_the_shape_within_the_bound(shape, tolerance_r):
    result = decompose(shape, epsilon=0.06)
    tolerance = tolerance_r * result.R
    pieces = convex_pieces(result, 8, tolerance, primitives=("circle", "box"))
    assert_pieces_meet_the_bound(result, pieces, tolerance)


def test_unknown_primitives_are_refused():
    result = decompose(FRAME)
    for bad in (("capsule",), "circle", True):
        with pytest.raises(ParameterError, match="primitive"):
            convex_pieces(result, primitives=bad)


def test_cli_writes_circles_and_boxes_when_asked(tmp_path):
    source = tmp_path / "lollipop.geojson"
    source.write_text(shapely.to_geojson(LOLLIPOP))
    out = tmp_path / "pieces.json"
    assert main(["decompose", str(source), "--pieces", str(out),
                 "--primitives", "circle,box"]) == 0
    pieces = json.loads(out.read_text())["pieces"]
    circle = next(p for p in pieces if p.get("type") == "circle")
    block = next(p for p in pieces if p.get("type") == "box")
    assert circle["radius"] == pytest.approx(0.6, rel=1e-3)
    assert block["half_extents"] == pytest.approx([0.15, 2.02 / 2], abs=0.02) or \
        block["half_extents"] == pytest.approx([2.02 / 2, 0.15], abs=0.02)
    assert main(["decompose", str(source), "--pieces", str(tmp_path / "p.json"),
                 "--primitives", "capsule"]) == 2
