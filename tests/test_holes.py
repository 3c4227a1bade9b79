"""Shapes with holes: opened by the cheapest chords, then every part within epsilon."""

import json
import math
from importlib.resources import files

import numpy as np
import pytest
import shapely
from conftest import FRAME, POLYGONS, assert_decomposition_valid, assert_parts_tile_input
from shapely.geometry import Point, shape

from convexdecomp import decompose
from convexdecomp.directions import half_circle_directions
from convexdecomp.planar.holes import opening_chords, slit_open
from convexdecomp.planar.shape import PlanarShape


def ring(inner: float, segments: int = 16):
    """An annulus of outer radius 1 (both circles as 4 * segments-gons)."""
    return Point(0, 0).buffer(1.0, segments).difference(Point(0, 0).buffer(inner, segments))


def fewest_ring_parts(inner: float, eps: float, sides: int = 64) -> int:
    """Parts a ring needs at least: each part holds an arc of the inner circle whose
    sagitta inner * (1 - cos(theta / 2)) is at most eps, unless the whole ring is within
    eps of its hull (then one part holds): the ring's circles are `sides`-gons with
    vertices at the same angles, so its inner vertices lie (1 - inner) cos(pi / sides)
    inside the outer polygon."""
    if (1 - inner) * math.cos(math.pi / sides) <= eps:
        return 1
    return math.ceil(2 * math.pi / (2 * math.acos(1 - eps / inner)))


def test_opening_chords_join_every_ring_and_leave_no_hole():
    two_holes = shapely.box(0, 0, 7, 3).difference(
        shapely.union_all([shapely.box(1, 1, 3, 2), shapely.box(4, 1, 6, 2)]))
    shape_ = PlanarShape(two_holes)
    segments, lengths, _ = opening_chords(shape_, half_circle_directions(16))
    assert len(segments) == 2
    np.testing.assert_allclose(lengths, 1.0, rtol=1e-5)  # across the thinnest walls
    pieces = slit_open(shape_.polygon, segments, 1e-7)
    assert len(pieces) == 1 and len(pieces[0].interiors) == 0
    assert pieces[0].area == pytest.approx(two_holes.area, rel=1e-6)


def test_frame_is_opened_then_cut_like_a_c():
    result = decompose(FRAME)
    assert result.solver["holes_opened"] == 1
    assert len(result.parts) == 4 and result.total_cut_length == pytest.approx(4.0, rel=1e-5)


def polygon_ring(outer: float, inner: float, sides: int = 256):
    """An annulus whose circles are regular `sides`-gons (as a user would draw one)."""
    t = np.linspace(0, 2 * np.pi, sides, endpoint=False)
    circle = np.column_stack([np.cos(t), np.sin(t)])
    return shapely.Polygon(outer * circle, [inner * circle[::-1]])


#: Coarse rings (inner radius, epsilon_abs) that took two to four parts more than the
#: fewest (issue 32; benchmarks/rings.py draws 500 more): the issue's ring (14 parts for
#: 10), covers whose cuts could only fall on some vertices, rounds that ended in
#: bisections, and a ring within epsilon of its hull (one part, which the bound missed).
HARD_RINGS = [
    (0.9085004998606057, 0.0518224951224762), (0.8619475884810308, 0.04644248382857138),
    (0.46331024543836763, 0.053671160414952034), (0.5085407117425833, 0.07171638327083353),
    (0.8559795333156299, 0.11717254226680598), (0.8960035272207497, 0.0824451435386792),
    (0.6268320956712043, 0.08630135340792092), (0.5424695022559819, 0.06678419832308907),
    (0.6359115178946415, 0.14350276064280917), (0.876880189952115, 0.1230366879543395),
]


def drawn_rings(count: int, seed: int) -> list[tuple[float, float]]:
    """`count` rings drawn as benchmarks/rings.py draws them: inner radius uniform in
    [0.45, 0.92], epsilon_abs in [0.04, 0.15]."""
    rng = np.random.default_rng(seed)
    inner, eps = rng.uniform(0.45, 0.92, count), rng.uniform(0.04, 0.15, count)
    return list(zip(inner.tolist(), eps.tolist(), strict=True))


@pytest.mark.parametrize(("inner", "eps"), HARD_RINGS + drawn_rings(16, seed=32))
def test_rings_hold_with_the_fewest_parts_or_one_more(inner, eps):
    result = decompose(ring(inner), epsilon_abs=eps)
    assert_decomposition_valid(result, depth_slack=1.0 + 1e-6)
    fewest = fewest_ring_parts(inner, eps)
    assert fewest - 1 <= len(result.parts) <= fewest + 1


@pytest.mark.parametrize(("outer", "inner", "eps"), [
    (50, 40, 0.06), (50, 45, 0.03), (50, 25, 0.10), (30, 26, 0.06), (50, 40, 0.03),
    (50, 30, 0.05), (50, 47, 0.03), (50, 35, 0.08), (50, 20, 0.10)])
def test_drawn_rings_reach_the_sagitta_minimum(outer, inner, eps):
    # eps is relative to R = the outer radius; an arc of the inner circle of angle t is
    # inner * (1 - cos(t / 2)) deep below its chord, which sets the fewest parts.
    result = decompose(polygon_ring(outer, inner), epsilon=eps)
    assert_decomposition_valid(result, depth_slack=1.0 + 1e-6)
    fewest = fewest_ring_parts(inner / outer, eps, sides=256)
    assert fewest - 1 <= len(result.parts) <= fewest + 1


def test_figure_eight_and_comb_with_a_slot():
    # A figure eight of boxes: the two side bars and three rungs are the fewest convex
    # parts (5); any part that keeps a hole or a notch of depth 1 exceeds epsilon.
    eight = shapely.box(0, 0, 3, 5).difference(
        shapely.union_all([shapely.box(1, 1, 2, 2), shapely.box(1, 3, 2, 4)]))
    result = decompose(eight, epsilon=0.06)
    assert_decomposition_valid(result, depth_slack=1.0 + 1e-6)
    assert 5 <= len(result.parts) <= 6
    # A comb: a spine with a long slot, and four teeth. The spine around the slot needs
    # four parts (each of its four reflex corners needs its own cut); each tooth one more.
    spine = shapely.box(0, 0, 9, 2).difference(shapely.box(1, 0.8, 8, 1.2))
    teeth = shapely.union_all([shapely.box(1 + 2 * k, -3, 2 + 2 * k, 0) for k in range(4)])
    comb = shapely.union_all([spine, teeth])
    result = decompose(comb, epsilon=0.06)
    assert_decomposition_valid(result, depth_slack=1.0 + 1e-6)
    assert 8 <= len(result.parts) <= 9


def test_thin_ring_within_epsilon_is_one_part():
    result = decompose(ring(0.95), epsilon_abs=0.06)
    assert len(result.parts) == 1 and len(result.cuts) == 0
    assert result.solver["rounds"] == 0  # measured against its hull before any sweep


def test_bundled_glyph_b_holds():
    path = files("convexdecomp") / "examples" / "glyph_B.geojson"
    result = decompose(str(path), epsilon=0.06)
    assert result.solver["holes_opened"] == 2
    assert all(len(p.interiors) == 0 for p in result.parts)
    assert_decomposition_valid(result, depth_slack=1.0 + 1e-6)
    assert result.solver["deep_parts_left"] == 0


@pytest.mark.parametrize("char", ["8", "9", "@", "%"])
def test_dejavu_glyphs_with_holes_hold(char):
    path = POLYGONS / "dejavusans_glyphs.geojson"
    features = json.loads(path.read_text())["features"]
    glyph = next(shape(f["geometry"]) for f in features if f["properties"]["char"] == char)
    result = decompose(glyph, epsilon=0.06, timeout=60)
    assert_decomposition_valid(result, depth_slack=1.0 + 1e-6)
    assert result.solver["deep_parts_left"] == 0


def test_a_hole_touching_the_outer_ring_is_cut_on_the_polygon_itself():
    # The engine opens the pinch by 1e-7 R to sweep it; the parts are the polygon itself.
    pinched = shapely.Polygon([(0, 0), (10, 0), (10, 10), (0, 10)],
                              [[(5, 0), (7, 4), (3, 4)]])
    assert pinched.is_valid
    result = decompose(pinched, epsilon=0.06)
    assert_parts_tile_input(result, pinched)
    assert_decomposition_valid(result, depth_slack=1.0 + 1e-6)


def test_a_deep_part_around_a_hole_is_decomposed_with_its_hole_opened(monkeypatch):
    # Three discs and three bars (seed 1184 of test_physics' discs_and_bars): an opening
    # chord fails to node in the whole polygon's split, leaving a deep face around the
    # hole, which no single chord cuts in two and the loop cannot take. It goes through
    # the engine's own path for a polygon with holes (it raised AssertionError before).
    from shapely.geometry import box

    from convexdecomp.planar import bisection

    rng = np.random.default_rng(1184)
    pieces = [Point(rng.uniform(0, 2, 2)).buffer(rng.uniform(0.4, 1.0), 16) for _ in range(3)]
    for _ in range(3):
        bar = shapely.affinity.rotate(box(-1.2, -0.2, 1.2, 0.2), rng.uniform(0, 180))
        pieces.append(shapely.affinity.translate(bar, *rng.uniform(0, 2, 2)))
    union = shapely.union_all(pieces)
    polygon = max(getattr(union, "geoms", [union]), key=lambda g: g.area)
    assert len(polygon.interiors) == 1
    calls = []
    around = bisection._around_holes
    monkeypatch.setattr(bisection, "_around_holes",
                        lambda *args: calls.append(args[1]) or around(*args))
    result = decompose(polygon, epsilon=0.06)
    assert len(calls) == 1 and len(calls[0].interiors) == 1  # the path this test is for
    assert_decomposition_valid(result)
    assert_parts_tile_input(result, polygon)
    assert result.solver["deep_parts_left"] == 0
