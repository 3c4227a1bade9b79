"""The compiled ring measures (boundary depth, pocket pairs) against shapely as the judge."""

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon

from convexdecomp import _core
from convexdecomp.directions import half_circle_directions
from convexdecomp.metrics import EXACT_HULL_VERTICES, depth_concavity, ring_arrays
from convexdecomp.planar.pockets import pocket_pairs


@st.composite
def polygons(draw):
    """Star polygons, some with a square hole, anywhere from the origin to 1e6 off."""
    n = draw(st.integers(5, 40))
    radii = np.array(draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n)))
    angles = np.linspace(0, 2 * np.pi, n, endpoint=False)
    offset = draw(st.sampled_from([0.0, 1e3, 1e6]))
    ring = np.column_stack([np.cos(angles), np.sin(angles)]) * radii[:, None] * 10 + offset
    polygon = Polygon(ring)
    if draw(st.booleans()):
        polygon = polygon.difference(shapely.box(offset - 1, offset - 1, offset + 1, offset + 1))
    return shapely.get_parts(polygon)[0]


@settings(max_examples=40, deadline=None)
@given(polygons(), st.floats(0.05, 2.0))
def test_boundary_depths_are_shapely_distances_to_the_hull(polygon, spacing):
    coords, offsets = ring_arrays(polygon)
    depth, points, normal, edge = _core.boundary_depths(coords, offsets, spacing,
                                                        EXACT_HULL_VERTICES)
    # The samples are shapely's own segmentization of the boundary.
    expected = shapely.get_coordinates(shapely.segmentize(polygon.boundary, spacing))
    np.testing.assert_array_equal(points, expected)
    # Each depth is the distance to the hull's boundary, which shapely measures exactly.
    hull = polygon.convex_hull.exterior
    size = np.ptp(coords, axis=0).max()
    reference = shapely.distance(hull, shapely.points(points))
    np.testing.assert_allclose(depth, reference, rtol=0, atol=1e-9 * size + 1e-12)
    np.testing.assert_allclose(np.linalg.norm(normal, axis=1), 1.0, atol=1e-12)
    # The normal points into the hull: the deepest point moved that far against it lands
    # on the hull's boundary.
    value, where, inward = depth_concavity(polygon, spacing)
    assert value == pytest.approx(depth.max())
    assert hull.distance(Point(where)) == pytest.approx(value, abs=1e-9 * size + 1e-12)
    assert hull.distance(Point(where - value * inward)) <= 1e-9 * size + 1e-12


def test_a_hull_of_no_area_has_no_depth():
    line = Polygon([(0, 0), (1, 1), (2, 2)])
    coords, offsets = ring_arrays(line)
    depth, points, normal, edge = _core.boundary_depths(coords, offsets, 0.1, 1000)
    assert len(depth) == 0 and points.shape == (0, 2)


def test_a_detailed_hull_is_measured_within_its_slack():
    # 4,000 hull vertices: measured through a simplification by spacing / 4, the depth is
    # still an upper bound of the true one and within the slack of it.
    angles = np.linspace(0, 2 * np.pi, 4000, endpoint=False)
    disk = Polygon(np.column_stack([np.cos(angles), np.sin(angles)]) * 100)
    notch = disk.difference(shapely.box(95, -2, 101, 2))
    spacing = 0.2
    depth = depth_concavity(notch, spacing)[0]
    true = 100 - 95  # the notch's floor below the hull (a chord 4 wide barely cuts in)
    assert true - spacing <= depth <= true + spacing / 4 + spacing


@settings(max_examples=30, deadline=None)
@given(polygons(), st.floats(0.05, 0.25))
def test_pocket_pairs_lie_inside_and_their_segment_leaves_the_polygon(polygon, fraction):
    polygon = Polygon(polygon.exterior)  # pockets are taken on polygons without holes
    size = np.ptp(shapely.get_coordinates(polygon), axis=0).max()
    eps = fraction * size
    a, b, windows, index = pocket_pairs(polygon, eps, half_circle_directions(16), 0.95)
    assert len(a) == len(b) == len(windows) == len(index)
    if len(a) == 0:
        assert depth_concavity(polygon, 0.02 * eps)[0] <= eps * 1.05
        return
    assert shapely.contains_xy(polygon, a[:, 0], a[:, 1]).all()
    assert shapely.contains_xy(polygon, b[:, 0], b[:, 1]).all()
    for p, q in zip(a, b, strict=True):
        assert not polygon.covers(LineString([p, q]))  # every path between them goes round
    assert np.all(windows[:, 0] <= windows[:, 1])


def test_bad_ring_arrays_are_refused_by_name():
    with pytest.raises(ValueError, match="offsets"):
        _core.boundary_depths(np.zeros((4, 2)), np.array([0, 3]), 0.1, 1000)
    with pytest.raises(ValueError, match="spacing"):
        _core.boundary_depths(np.zeros((4, 2)), np.array([0, 4]), 0.0, 1000)
    with pytest.raises(ValueError, match="ring"):
        _core.pocket_pairs(np.zeros((2, 2)), np.eye(2), 1.0, 1.0, 0.25, 1e-4, 1e-2, 20, 1024)
    with pytest.raises(ValueError, match="directions"):
        _core.pocket_pairs(np.eye(3)[:, :2], np.empty((0, 2)), 1.0, 1.0, 0.25, 1e-4, 1e-2, 20, 1024)
