"""Parts as rings (``planar/parts.py`` over ``cpp/parts.cpp``): which part holds a point,
each part's area and the distance to segments, against shapely on the polygons (bit for
bit), on split stars with and without a hole, near the origin and far from it."""

import numpy as np
import pytest
import shapely
from conftest import sweep_chords
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon, box

from convexdecomp import _core
from convexdecomp.metrics import depth_concavity
from convexdecomp.planar.cutting import face_depths
from convexdecomp.planar.parts import (
    of_polygon,
    part_areas,
    part_depths,
    part_index,
    segment_distances,
    to_polygons,
)
from convexdecomp.planar.shape import PlanarShape


@st.composite
def split_stars(draw):
    """A star, a square hole in it or not, at the origin or 1e6 off, split by chords of
    its sweeps: (the polygon, its parts as rings)."""
    n = draw(st.integers(5, 16))
    radii = np.array(draw(st.lists(st.floats(0.35, 1.0), min_size=n, max_size=n)))
    angles = np.linspace(0, 2 * np.pi, n, endpoint=False)
    offset = draw(st.sampled_from([0.0, 1e6]))
    polygon = Polygon(np.column_stack([np.cos(angles), np.sin(angles)]) * radii[:, None] * 10)
    if draw(st.booleans()):
        polygon = polygon.difference(box(-1, -1, 1, 1))
    polygon = shapely.affinity.translate(polygon, offset, offset)
    chords = sweep_chords(draw, PlanarShape(polygon), (0, 2), 2)
    faces, _, _, _ = face_depths(polygon, chords, 10.0, 0.01)
    return polygon, faces.parts()


def _probes(polygon: Polygon, parts: list, seed: int) -> np.ndarray:
    """Points inside, outside, on every vertex and on every edge's middle."""
    x0, y0, x1, y1 = polygon.bounds
    rng = np.random.default_rng(seed)
    corners = np.concatenate([ring for part in parts for ring in part])
    middles = np.concatenate([(r[:-1] + r[1:]) / 2 for part in parts for r in part])
    return np.vstack([rng.uniform([x0 - 1, y0 - 1], [x1 + 1, y1 + 1], (200, 2)), corners,
                      middles])


@settings(max_examples=60, deadline=None)
@given(split_stars(), st.integers(0, 3))
def test_parts_answer_as_shapely_answers_for_their_polygons(case, seed):
    polygon, parts = case
    polygons = to_polygons(parts)
    points = _probes(polygon, parts, seed)
    judge = np.full(len(points), -1)
    for i, p in enumerate(polygons):
        judge[(judge < 0) & shapely.contains_xy(p, points[:, 0], points[:, 1])] = i
    np.testing.assert_array_equal(part_index(parts, points), judge)
    assert (judge == -1).sum() >= len(points) - 200  # every vertex and middle is in none
    np.testing.assert_array_equal(part_areas(parts), [p.area for p in polygons])
    edges = np.concatenate([np.stack([r[:-1], r[1:]], axis=1) for r in of_polygon(polygon)])
    np.testing.assert_array_equal(segment_distances(points, edges),
                                  shapely.distance(polygon.boundary, shapely.points(points)))


def test_a_hole_holds_no_point_and_a_none_part_nothing():
    square = np.array([(0, 0), (4, 0), (4, 4), (0, 4), (0, 0)], dtype=float)
    hole = np.array([(1, 1), (1, 3), (3, 3), (3, 1), (1, 1)], dtype=float)
    beside = square + (4, 0)
    points = np.array([(2, 2), (0.5, 0.5), (5, 2), (1, 2), (9, 9)], dtype=float)
    assert part_index([[square, hole], [beside]], points).tolist() == [-1, 0, 1, -1, -1]
    assert part_index([None, [beside]], points).tolist() == [-1, -1, 1, -1, -1]
    assert part_index([None], points).tolist() == [-1] * 5
    assert part_areas([[square, hole]]).tolist() == [12.0]


def test_rings_come_back_as_the_same_polygons():
    polygon = box(0, 0, 3, 2).difference(box(1, 0.5, 2, 1.5))
    (back,) = to_polygons([of_polygon(polygon)])
    assert back.equals_exact(polygon, 0.0)
    # the middle of the hole's left and right walls, 1 from the hull
    assert part_depths([of_polygon(polygon)], 0.01).tolist() == [1.0]
    assert part_depths([of_polygon(polygon)], 0.01)[0] == depth_concavity(polygon, 0.01)[0]
    assert to_polygons([]) == [] and len(part_areas([])) == 0


def test_no_segments_are_infinitely_far():
    assert segment_distances(np.zeros((2, 2)), np.empty((0, 2, 2))).tolist() == [np.inf] * 2


@pytest.mark.parametrize("xy, rings, parts, message", [
    ([(0, 0), (1, 0), (1, 1), (0, 1)], [0, 4], [0, 1], "closed"),
    ([(0, 0), (1, 0), (0, 0)], [0, 3], [0, 1], "4 points"),
    ([(0, 0), (1, 0), (1, 1), (0, 0)], [0, 3], [0, 1], "ring starts"),
    ([(0, 0), (1, 0), (1, 1), (0, 0)], [0, 4], [0, 0, 1], "outer ring"),
])
def test_bad_rings_are_refused_by_name(xy, rings, parts, message):
    with pytest.raises(ValueError, match=message):
        _core.locate_in_parts(np.array(xy, dtype=float), np.array(rings, dtype=np.int64),
                              np.array(parts, dtype=np.int64), np.zeros((1, 2)))


@st.composite
def jagged_rings(draw):
    """Polygons whose deepest sample is contested: many pockets of near-equal depth (a
    jagged star), or a nearly round outline of more hull vertices than the exact limit
    (measured through its simplified hull, with its slack), with a hole or not, far from
    the origin or not."""
    n = draw(st.integers(8, 1500))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, n))
    if draw(st.booleans()):
        radii = rng.uniform(0.5, 1.0, n)
    else:
        radii = 1.0 - rng.uniform(0, 1e-3, n)
    polygon = Polygon(np.column_stack([np.cos(angles), np.sin(angles)]) * radii[:, None])
    if not polygon.is_valid:
        polygon = polygon.buffer(0)
    if draw(st.booleans()):
        polygon = polygon.difference(box(-0.2, -0.2, 0.2, 0.2))
    offset = draw(st.sampled_from([0.0, 1e6]))
    return shapely.affinity.translate(polygon, offset, offset), draw(
        st.sampled_from([0.002, 0.01, 0.05]))


@settings(max_examples=40, deadline=None)
@given(jagged_rings())
def test_the_deepest_sample_is_the_full_scans_to_the_bit(case):
    from convexdecomp.metrics import _boundary_depths

    polygon, spacing = case
    for part in getattr(polygon, "geoms", [polygon]):
        depth, point, normal = depth_concavity(part, spacing)
        depths, points, normals, _ = _boundary_depths(part, spacing)  # every sample
        k = int(np.argmax(depths))  # the first of the largest
        assert depth == depths[k]
        assert point.tolist() == points[k].tolist()
        assert normal.tolist() == normals[k].tolist()
