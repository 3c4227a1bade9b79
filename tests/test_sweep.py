import numpy as np
from conftest import FRAME, U_SHAPE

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
