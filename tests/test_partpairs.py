"""A deep part's mutex pairs from the core in one call (``cpp/partpairs.cpp``), against
the pairs of the part built as a :class:`PlanarShape` and swept direction by direction:
bit for bit, on split faces, faces with points a hair apart and a ring touching itself."""

import numpy as np
import pytest
import shapely
from conftest import sweep_chords
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from convexdecomp import _core
from convexdecomp.directions import half_circle_directions
from convexdecomp.planar.cutting import face_depths, split_polygon
from convexdecomp.planar.pockets import pocket_pairs
from convexdecomp.planar.rounds import PART_TURN, part_mutex_pairs, shape_mutex_pairs, turned
from convexdecomp.planar.shape import PlanarShape

DIRECTIONS = turned(half_circle_directions(16), PART_TURN)


def _assert_same_pairs(ring: np.ndarray, eps: float) -> int:
    found = part_mutex_pairs(ring, DIRECTIONS, eps)
    judge = shape_mutex_pairs(PlanarShape(Polygon(ring)), DIRECTIONS, eps)
    for ours, theirs in zip(found, judge, strict=True):
        assert ours.dtype == theirs.dtype and ours.shape == theirs.shape
        # bit for bit (a -0 is not a 0 here)
        np.testing.assert_array_equal(ours.view(np.uint64), theirs.view(np.uint64))
    return len(found[0])


@st.composite
def split_stars(draw):
    """A jagged star, some vertices doubled a hair (1e-10 of its size) or more (1e-8)
    further on, near the origin or 1e6 off, and chords of its sweeps."""
    n = draw(st.integers(6, 30))
    radii = np.array(draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n)))
    angles = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = np.column_stack([np.cos(angles), np.sin(angles)]) * radii[:, None] * 10
    doubled = draw(st.lists(st.integers(0, n - 1), max_size=4, unique=True))
    gap = draw(st.sampled_from([2e-9, 2e-7]))  # under and over the tolerance, 1e-9 * size
    points = []
    for i, p in enumerate(ring):
        points.append(p)
        if i in doubled:
            points.append(p + gap * (ring[(i + 1) % n] - p))
    offset = draw(st.sampled_from([0.0, 1e6]))
    polygon = Polygon(np.array(points) + offset)
    return polygon, sweep_chords(draw, PlanarShape(polygon), (0, 2), 3)


@settings(max_examples=60, deadline=None)
@given(split_stars(), st.sampled_from([0.3, 1.0]))
def test_a_parts_pairs_are_those_of_its_shape(case, eps):
    polygon, chords = case
    faces, _, _, _ = face_depths(polygon, chords, 10.0, 0.01)
    for face in range(len(faces.face_start) - 1):
        _assert_same_pairs(faces.outer_ring(face), eps)


def test_a_ring_touching_itself_is_swept_opened_as_its_shape_is():
    # The ring passes (2, 2) twice: a face of a split can touch itself there.
    ring = np.array([(0, 0), (4, 0), (4, 4), (2, 2), (3, 4), (0, 4), (2, 2), (1, 0.5),
                     (0, 0)], dtype=float)
    assert _assert_same_pairs(ring, 0.3) > 0


def test_a_face_subset_builds_the_same_polygons():
    u = Polygon([(0, 0), (6, 0), (6, 3), (5, 3), (5, 1), (4, 1), (4, 3), (2, 3), (2, 1),
                 (1, 1), (1, 3), (0, 3)])
    chords = np.array([[[1, 1], [1, 0]], [[5, 1], [5, 0]], [[2, 1], [4, 1]]], dtype=float)
    faces, _, _, _ = face_depths(u, chords, 6.0, 0.01)
    every = faces.polygons()
    assert [p.area for p in every] == [p.area for p in split_polygon(u, chords, 6.0)]
    picked = faces.polygons([2, 0])
    assert len(picked) == 2
    assert shapely.equals_exact(picked[0], every[2], 0.0)
    assert shapely.equals_exact(picked[1], every[0], 0.0)
    assert faces.polygons([]) == []


def test_pocket_pairs_take_the_direction_nearest_their_normal_the_first_of_equals():
    ring = np.array([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)], float)
    twice = np.repeat(DIRECTIONS, 2, axis=0)  # every direction twice: ties throughout
    a, b, windows, index = pocket_pairs(Polygon(ring), 0.5, twice)
    assert len(a) > 0 and np.all(index % 2 == 0)  # the first of each tie
    normal = np.column_stack([a[:, 1] - b[:, 1], b[:, 0] - a[:, 0]])
    along = np.abs(normal[:, :1] * twice[:, 0] + normal[:, 1:] * twice[:, 1])
    np.testing.assert_array_equal(index, np.argmax(along, axis=1))
    d = twice[index]
    heights = np.column_stack([np.einsum("ij,ij->i", p, d) for p in (a, b)])
    assert np.all(windows[:, 0] <= heights.min(axis=1))  # both ends inside the window
    assert np.all(windows[:, 1] >= heights.max(axis=1))


def test_a_sliver_or_an_open_ring():
    # Corners a hair apart dropped as GEOS drops them: a ring of no area is left.
    sliver = np.array([(0, 0), (1, 0), (1, 1e-12), (1, 2e-12), (0, 0)], dtype=float)
    assert [len(x) for x in part_mutex_pairs(sliver, DIRECTIONS, 0.1)] == [0, 0, 0, 0]
    u_open = np.array([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)], float)
    with pytest.raises(ValueError, match="closed"):
        part_mutex_pairs(u_open, DIRECTIONS, 0.5)


def test_bad_part_arrays_are_refused_by_name():
    square = np.array([(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)], dtype=float)
    with pytest.raises(ValueError, match="ring"):
        _core.part_pairs(square[:3], DIRECTIONS, 0.1, 0.05, 0.95, 0.25, 1e-4, 1e-2, 20, 1024,
                         lambda: None)
    with pytest.raises(ValueError, match="directions"):
        _core.part_pairs(square, np.empty((0, 2)), 0.1, 0.05, 0.95, 0.25, 1e-4, 1e-2, 20,
                         1024, lambda: None)
    with pytest.raises(ValueError, match="eps"):
        _core.part_pairs(square, DIRECTIONS, 0.0, 0.05, 0.95, 0.25, 1e-4, 1e-2, 20, 1024,
                         lambda: None)


def test_the_check_is_called_before_each_direction():
    calls = []
    ring = np.array([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3), (0, 0)],
                    dtype=float)
    part_mutex_pairs(ring, DIRECTIONS, 0.5, lambda: calls.append(1))
    assert len(calls) == len(DIRECTIONS)
