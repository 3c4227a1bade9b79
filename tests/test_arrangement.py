"""The faces of a polygon cut by chords (cpp/arrangement.cpp), judged by shapely's own
noding and polygonizing of the same linework."""

import numpy as np
import pytest
import shapely
from conftest import sweep_chords
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon, box

from convexdecomp.planar.cutting import split_polygon
from convexdecomp.planar.shape import PlanarShape


def _judge(polygon: Polygon, segments: np.ndarray, scale: float) -> list[Polygon]:
    """shapely's faces: ends within 1e-7 R of a vertex put on it, the others extended by
    1e-9 R (and 16 units in the last place far from the origin), the boundary and the
    chords noded together and polygonized (GEOS), and those inside the polygon kept."""
    segments = np.array(segments, dtype=float)
    corners = shapely.get_coordinates(polygon)
    ends = segments.reshape(-1, 2)
    distance = np.linalg.norm(ends[:, None] - corners[None], axis=2)
    nearest = distance.argmin(axis=1)
    snapped = distance[np.arange(len(ends)), nearest] < 1e-7 * scale
    ends[snapped] = corners[nearest[snapped]]
    snapped = snapped.reshape(-1, 2)
    a, b = segments[:, 0], segments[:, 1]
    unit = (b - a) / np.linalg.norm(b - a, axis=1, keepdims=True)
    reach = max(1e-9 * scale, 16 * np.spacing(np.abs(corners).max()))
    a = a - unit * reach * ~snapped[:, :1]
    b = b + unit * reach * ~snapped[:, 1:]
    lines = shapely.linestrings(np.stack([a, b], 1))
    noded = shapely.union_all(np.concatenate([[polygon.boundary], lines]))
    faces = shapely.get_parts(shapely.polygonize(shapely.get_parts(noded)))
    return list(faces[shapely.contains(polygon, shapely.point_on_surface(faces))])


def _assert_tiles(parts: list[Polygon], polygon: Polygon) -> None:
    assert all(p.is_valid and p.exterior.is_ccw for p in parts)
    assert all(not ring.is_ccw for p in parts for ring in p.interiors)
    far = np.abs(shapely.get_coordinates(polygon)).max()
    slack = 1e-9 * polygon.area + 640 * np.spacing(far) * np.sqrt(polygon.area)
    assert sum(p.area for p in parts) == pytest.approx(polygon.area, abs=slack)
    assert shapely.union_all(parts).symmetric_difference(polygon).area <= slack
    assert [p.area for p in parts] == sorted((p.area for p in parts), reverse=True)
    kept = {tuple(c) for p in parts for c in shapely.get_coordinates(p)}
    assert all(tuple(c) in kept for c in shapely.get_coordinates(polygon))


@st.composite
def cut_polygons(draw):
    """A star polygon (a hole or not, near the origin or 1e9 off) and some of its sweep
    chords, which end on its boundary, at its reflex vertices, and cross each other."""
    n = draw(st.integers(5, 24))
    radii = np.array(draw(st.lists(st.floats(0.35, 1.0), min_size=n, max_size=n)))
    angles = np.linspace(0, 2 * np.pi, n, endpoint=False)
    offset = draw(st.sampled_from([0.0, 1e3, 1e9]))
    polygon = Polygon(np.column_stack([np.cos(angles), np.sin(angles)]) * radii[:, None] * 10)
    if draw(st.booleans()):
        polygon = polygon.difference(box(-1, -1, 1, 1))
    polygon = shapely.affinity.translate(shapely.get_parts(polygon)[0], offset, offset)
    shape = PlanarShape(polygon)
    return shape.polygon, sweep_chords(draw, shape, (1, 3), 4)


@settings(max_examples=60, deadline=None)
@given(cut_polygons())
def test_faces_tile_the_polygon_as_shapely_finds_them(case):
    polygon, chords = case
    parts = split_polygon(polygon, chords, 10.0)
    _assert_tiles(parts, polygon)
    judge = _judge(polygon, chords, 10.0)
    assert len(parts) == len(judge)
    # Far from the origin a crossing point is only as exact as the coordinates' last
    # place there, for shapely as for the core.
    far = np.abs(shapely.get_coordinates(polygon)).max()
    np.testing.assert_allclose(sorted(p.area for p in parts), sorted(p.area for p in judge),
                               rtol=1e-7, atol=1e-9 + 640 * np.spacing(far))


def test_crossing_chords_and_a_chord_ending_on_another():
    square = box(0, 0, 4, 4)
    chords = np.array([[[0, 0], [4, 4]], [[0, 4], [4, 0]], [[2, 2], [4, 2]]], dtype=float)
    parts = split_polygon(square, chords, 4.0)
    _assert_tiles(parts, square)
    assert len(parts) == 5 and parts[0].area == pytest.approx(4.0)  # two halves of one


def test_a_hole_no_chord_reaches_stays_a_hole_of_its_face():
    frame = box(0, 0, 10, 4).difference(box(6, 1, 8, 3))
    parts = split_polygon(frame, np.array([[[3.0, 0.0], [3.0, 4.0]]]), 10.0)
    _assert_tiles(parts, frame)
    assert [len(p.interiors) for p in parts] == [1, 0]


def test_a_hole_touching_the_outer_ring_splits_at_the_point():
    # The hole's vertex lies inside an edge of the outer ring (valid in shapely).
    pinched = Polygon([(0, 0), (10, 0), (10, 10), (0, 10)], [[(5, 0), (4, 3), (6, 3)]])
    assert pinched.is_valid
    parts = split_polygon(pinched, np.array([[[5.0, 3.0], [5.0, 10.0]]]), 10.0)
    _assert_tiles(parts, pinched)
    assert len(parts) == 2


def test_ends_a_hair_off_the_boundary_still_cut():
    # Chord ends computed in floating point: 1e-12 inside the boundary, and 1e-9 R from a
    # vertex, which they are put on.
    square = box(0, 0, 1, 1)
    chords = np.array([[[0.5, 1e-12], [0.5, 1 - 1e-12]], [[1e-9, 1e-9], [1, 1]]])
    parts = split_polygon(square, chords, 1.0)
    _assert_tiles(parts, square)
    assert len(parts) == 4


def test_bad_arrays_are_refused_by_name():
    from convexdecomp import _core

    with pytest.raises(ValueError, match="chords"):
        _core.split_faces(np.zeros((5, 2)), np.array([0, 5]), np.zeros((2, 2)), 1e-7, 1e-9)
    with pytest.raises(ValueError, match="offsets"):
        _core.split_faces(np.zeros((5, 2)), np.array([0, 4]), np.zeros((0, 2, 2)), 1e-7, 1e-9)
