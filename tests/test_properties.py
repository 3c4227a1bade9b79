"""Property tests: parts partition the object, parts stay within epsilon, determinism."""

import numpy as np
import pytest
import shapely
from conftest import assert_decomposition_valid, assert_parts_tile_input
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from convexdecomp import decompose


@st.composite
def star_polygons(draw, with_hole=False):
    """Star-shaped simple polygons around the origin (radii vary: notches and spikes)."""
    n = draw(st.integers(5, 12))
    radii = draw(st.lists(st.floats(0.35, 1.0), min_size=n, max_size=n))
    angles = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = np.column_stack([np.cos(angles), np.sin(angles)]) * np.array(radii)[:, None]
    polygon = Polygon(ring * 10)
    if with_hole:
        size = draw(st.floats(0.5, 2.0))
        polygon = polygon.difference(shapely.box(-size, -size, size, size))
    return polygon


SETTINGS = settings(max_examples=15, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(star_polygons())
def test_partition_and_epsilon_without_holes(polygon):
    result = decompose(polygon, epsilon=0.1)
    assert_decomposition_valid(result)


@SETTINGS
@given(star_polygons(with_hole=True))
def test_partition_with_a_hole(polygon):
    result = decompose(polygon, epsilon=0.1)
    assert_decomposition_valid(result, depth_slack=1.0 + 1e-6)  # holes keep the promise
    assert result.solver["deep_parts_left"] == 0


@settings(max_examples=5, deadline=None)
@given(star_polygons())
def test_deterministic(polygon):
    a, b = decompose(polygon, epsilon=0.1), decompose(polygon, epsilon=0.1)
    assert [p.wkt for p in a.parts] == [p.wkt for p in b.parts]
    assert a.total_cut_length == b.total_cut_length


def test_small_hole_is_cut():
    # A hole under 2 eps across shows no mutex pair in any direction; it is opened all
    # the same, since a part that keeps it is as deep as the hole is far from its hull.
    angles = np.linspace(0, 2 * np.pi, 5, endpoint=False)
    pentagon = Polygon(np.column_stack([np.cos(angles), np.sin(angles)]) * 10)
    result = decompose(pentagon.difference(shapely.box(-0.5, -0.5, 0.5, 0.5)), epsilon=0.1)
    assert len(result.parts) >= 2
    assert_decomposition_valid(result)


@st.composite
def detailed_polygons(draw):
    """Star polygons, with a hole or without, whose boundary has detail far below
    epsilon (many vertices wiggling by 1e-4 of the size): the engine works on a
    simplified copy of them."""
    polygon = draw(star_polygons(with_hole=draw(st.booleans()))).segmentize(0.05)
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)

    def wiggle(ring):
        xy = np.asarray(ring.coords)[:-1]
        return xy + rng.uniform(-1e-3, 1e-3, xy.shape)

    wiggled = Polygon(wiggle(polygon.exterior), [wiggle(r) for r in polygon.interiors])
    return shapely.make_valid(wiggled) if not wiggled.is_valid else wiggled


@SETTINGS
@given(detailed_polygons())
def test_parts_tile_the_input_itself(polygon):
    if polygon.geom_type != "Polygon":
        return
    result = decompose(polygon, epsilon=0.1)
    assert result.metadata["vertices"] < result.metadata["input_vertices"]  # a copy was used
    assert_parts_tile_input(result, polygon)
    assert_decomposition_valid(result, depth_slack=1.0 + 1e-6)


def test_image_parts_tile_the_traced_outline():
    # An image's input is its traced outline (result.shape); the parts partition it.
    result = decompose("example:camel-1.gif", epsilon=0.06)
    assert_parts_tile_input(result, result.shape)
    assert_decomposition_valid(result, depth_slack=1.0 + 1e-6)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(star_polygons(), st.integers(-20, 20), st.integers(-2**30, 2**30),
       st.integers(-2**30, 2**30))
def test_moved_and_scaled_shapes_get_the_same_parts(polygon, power, dx, dy):
    # Coordinates on a grid of 2**-20, moved by whole multiples of R (up to 1e9 R) and
    # scaled by a power of two (1e-6 to 1e6): the moved shape is exactly the same shape,
    # so its parts must be exactly the same, mapped, and hold there too.
    polygon = shapely.transform(polygon, lambda xy: np.round(xy * 2**16) / 2**20)
    scale = 2.0 ** power
    moved = shapely.transform(polygon, lambda xy: (xy + np.array([dx, dy])) * scale)
    here, there = decompose(polygon, epsilon=0.1), decompose(moved, epsilon=0.1)
    assert_decomposition_valid(there)
    assert_parts_tile_input(there, moved, np.spacing(2.0**30 * scale) / there.R)
    assert len(there.parts) == len(here.parts)
    assert there.total_cut_length / there.R == here.total_cut_length / here.R
    mapped = [shapely.transform(p, lambda xy: (xy + np.array([dx, dy])) * scale)
              for p in here.parts]
    assert all(a.equals_exact(b, 1e-12 * there.R) for a, b in
               zip(mapped, there.parts, strict=True))


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(star_polygons(), st.integers(1, 11), st.booleans())
def test_a_ring_started_elsewhere_gets_the_same_parts(polygon, shift, reverse):
    # The same polygon, its ring listed from another vertex (and the other way round):
    # the same parts, cut for cut (the engine's own splits start faces anywhere too).
    ring = shapely.get_coordinates(polygon.exterior)[:-1]
    ring = np.roll(ring, shift % len(ring), axis=0)
    listed = Polygon(ring[::-1] if reverse else ring)
    here, there = decompose(polygon, epsilon=0.1), decompose(listed, epsilon=0.1)
    assert_decomposition_valid(there)
    assert len(there.parts) == len(here.parts)
    assert there.total_cut_length == pytest.approx(here.total_cut_length, rel=1e-12)
    assert all(a.normalize().equals_exact(b.normalize(), 1e-12 * here.R)
               for a, b in zip(here.parts, there.parts, strict=True))


def test_shapes_far_from_the_origin_hold_epsilon_at_any_scale():
    # Not exact moves: the input itself is rounded where it lies (a millionth of R at a
    # billion R from the origin), so the parts may differ by such roundings, but every
    # part holds epsilon and the parts tile the input up to the coordinates' own
    # rounding (the cut ends are rounded there too).
    angles = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    radii = 0.5 + 0.5 * np.random.default_rng(7).random(40)
    star = np.column_stack([np.cos(angles), np.sin(angles)]) * radii[:, None]
    for scale, offset in ((1e-3, 1e6), (1.0, 1e9), (1e6, 0.0), (1e-6, 0.0)):
        polygon = Polygon(star * scale + offset)
        result = decompose(polygon, epsilon=0.06)
        assert_decomposition_valid(result)
        assert_parts_tile_input(result, polygon, np.spacing(offset + scale) / scale)

