"""Property tests: parts partition the object, parts stay within epsilon, determinism."""

import numpy as np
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
