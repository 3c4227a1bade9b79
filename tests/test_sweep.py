import numpy as np
from conftest import FRAME, U_SHAPE
from hypothesis import given, settings
from hypothesis import strategies as st

from convexdecomp import _core
from convexdecomp.directions import half_circle_directions
from convexdecomp.planar.shape import PlanarShape

VERTICAL = half_circle_directions(16)[8]


def test_tree_without_holes_and_exact_chords():
    sweep = PlanarShape(U_SHAPE).sweep(VERTICAL)
    assert len(sweep.adjacency) == len(sweep.node_slab) - 1  # a tree
    assert sweep.chord_is_bridge.all()
    # Every chord lies on a level line and has its length as end-point distance.
    lengths = np.linalg.norm(sweep.chord_segment[:, 1] - sweep.chord_segment[:, 0], axis=1)
    np.testing.assert_allclose(lengths, sweep.chord_length, atol=1e-12)
    heights = sweep.chord_segment @ sweep.direction
    np.testing.assert_allclose(heights[:, 0], heights[:, 1], atol=1e-12)


def test_locate_and_separate_arms_of_u():
    sweep = PlanarShape(U_SHAPE).sweep(VERTICAL)
    nodes = sweep.locate(np.array([[0.5, 2.0], [2.5, 2.0], [1.5, 2.0], [1.5, 0.5]]))
    assert nodes[2] == -1  # inside the notch: outside the polygon
    assert (nodes[[0, 1, 3]] >= 0).all() and len(set(nodes[[0, 1, 3]])) == 3
    sep = sweep.separates(nodes[[0]], nodes[[1]])[0]
    # The chords separating the two arms are exactly those across one arm (above y=1).
    across_arm = sweep.chord_segment[:, :, 1].min(axis=1) >= 1 - 1e-2
    assert sep.any() and np.all(across_arm[sep])


def test_frame_has_one_cycle_and_cycle_chords_are_not_bridges():
    sweep = PlanarShape(FRAME).sweep(VERTICAL)
    assert len(sweep.adjacency) == len(sweep.node_slab)  # one independent cycle
    heights = sweep.chord_segment[:, 0] @ sweep.direction
    beside_hole = (heights > 1.01) & (heights < 2.99)
    assert not sweep.chord_is_bridge[beside_hole].any()


def _pinched(tilt: float, hole_width: float, hole_height: float):
    """A square whose triangular hole touches its bottom edge at one shared vertex."""
    from shapely.geometry import Polygon

    x = 5 + tilt
    outer = [(0, 0), (x, 0), (10, 0), (10, 10), (0, 10)]
    hole = [(x, 0), (x - hole_width, hole_height), (x + hole_width, hole_height)]
    return Polygon(outer, [hole])


@settings(max_examples=25, deadline=None)
# The hole's corners stay inside the square: |tilt| + width < 5 (at 2 + 3 a corner lies on
# the square's side, and the polygon is invalid).
@given(st.floats(-2, 2), st.floats(0.2, 2.9), st.floats(0.5, 8),
       st.floats(0, np.pi), st.sampled_from([0, 1e6, 1e9]))
def test_a_hole_touching_the_outer_ring_is_swept_in_every_direction(
        tilt, width, height, angle, offset):
    # A valid polygon (a part of earcut's water is one) whose rings share a vertex: left
    # as it is, the edges meeting there cannot be ordered and the sweep raised in most
    # directions, so that the JSON writer failed on a part the engine had made.
    from shapely import affinity

    from convexdecomp.mutex import directional_concavity

    polygon = affinity.translate(_pinched(tilt, width, height), offset, offset)
    assert polygon.is_valid
    shape = PlanarShape(polygon)
    directions = np.vstack([half_circle_directions(16),
                            [[np.cos(angle), np.sin(angle)]]])
    for d in directions:
        sweep = shape.sweep(d)
        # The hole is still a hole: one independent cycle in the level-set graph.
        assert len(sweep.adjacency) == len(sweep.node_slab)
        assert 0 <= directional_concavity(sweep) <= 10 + 1e-9
        # the core's reading of the sweep itself gives the same figure
        assert _core.sweep_directional_concavity(sweep.core) == directional_concavity(sweep)


def test_every_part_of_a_polygon_with_pinched_parts_is_measurable():
    # earcut's touching-holes fixture: holes touch each other and the outer ring, so its
    # parts share points between rings; each is swept in every direction the writer uses.
    import json
    from pathlib import Path

    from shapely.geometry import shape as geometry

    from convexdecomp import data, decompose
    from convexdecomp.io.readers import as_polygonal

    path = data.resolve("polygons:earcut_touching-holes.geojson")
    feature = json.loads(Path(path).read_text())["features"][0]
    result = decompose(as_polygonal(geometry(feature["geometry"])), epsilon=0.06)
    assert np.all(np.isfinite(result.part_directional))
    for part in result.parts:
        shape = PlanarShape(part)
        for d in half_circle_directions(32):
            shape.sweep(d)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 7), st.booleans())
def test_a_shape_reads_its_rings_from_their_lowest_vertex(shift, reverse):
    # Faces of a split start wherever the walk began; the sweeps, pocket pairs and so the
    # parts of a part must not depend on that.
    from shapely.geometry import Polygon

    outer = np.array([(0, 0), (4, 0), (4, 3), (2, 1), (0, 3), (-1, 2), (-1, 1), (0, 1.0)])
    hole = np.array([(3, 0.5), (3.5, 0.5), (3.5, 1)])
    rolled = np.roll(outer, shift, axis=0)
    given_ = Polygon(rolled[::-1] if reverse else rolled, [np.roll(hole, shift % 3, axis=0)])
    shape, reference = PlanarShape(given_), PlanarShape(Polygon(outer, [hole]))
    np.testing.assert_array_equal(shape.vertices, reference.vertices)
    np.testing.assert_array_equal(shape.edges, reference.edges)
    assert tuple(shape.vertices[0]) == (0.0, 0.0)  # the lowest, then leftmost
