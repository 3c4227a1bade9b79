"""Cell-graph backend: grids of any dimension, point sets, slab structure."""

import numpy as np
import pytest
from conftest import u_grid
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage
from scipy.spatial import ConvexHull, QhullError

from convexdecomp import _core
from convexdecomp.cells.concavity import cells_concavity, column_ends, part_concavity
from convexdecomp.cells.engine import _side_components
from convexdecomp.cells.graph import CellGraph, slab_structure
from convexdecomp.directions import half_sphere_directions
from convexdecomp.errors import InputError
from convexdecomp.solid import decompose_solid
from convexdecomp.solid.lattice import point_lattice


def u_block():
    """A U: a 6x2x2 base (x, y, z) and two 2x2x4 arms rising in z at x = 0..1 and 4..5."""
    return u_grid((6, 2, 6), base=2, arm=2)


def nodes_per_slab(structure):
    return np.bincount(structure.node_slab).tolist()


def test_u_block_splits_into_two_arms_with_their_cross_section_as_cut():
    s = slab_structure(CellGraph.from_mask(u_block()), (0.0, 0.0, 1.0))
    assert nodes_per_slab(s) == [1, 1, 2, 2, 2, 2]
    base_to_arms = s.node_slab[s.adjacency[:, 0]] == 1
    assert base_to_arms.sum() == 2
    assert s.cut_edges[base_to_arms].tolist() == [4, 4]  # each arm is 2x2 cells across
    assert np.allclose(s.cut_cost[base_to_arms], 4.0)  # area in cell units
    assert len(s.adjacency) == len(s.node_slab) - 1  # a tree


def test_a_solid_torus_has_one_cycle_in_its_reeb_graph():
    x, y = np.mgrid[-6:6, -6:6] + 0.5
    ring = (np.hypot(x, y) < 5.5) & (np.hypot(x, y) > 2.5)
    torus = np.repeat(ring[:, :, None], 3, axis=2)
    s = slab_structure(CellGraph.from_mask(torus), (1.0, 0.0, 0.0))
    cycles = len(s.adjacency) - len(s.node_slab) + 1  # graph is connected
    assert cycles == 1


def test_4d_l_shape_is_a_path_along_an_axis_and_splits_diagonally():
    solid = np.zeros((6, 6, 2, 2), bool)
    solid[:2, :, :, :] = True
    solid[:, :2, :, :] = True
    graph = CellGraph.from_mask(solid)
    along = slab_structure(graph, (0.0, 1.0, 0.0, 0.0))
    assert nodes_per_slab(along) == [1] * 6
    diagonal = slab_structure(graph, (1.0, 1.0, 0.0, 0.0))
    assert max(nodes_per_slab(diagonal)) == 2  # the two arms part
    assert len(diagonal.adjacency) == len(diagonal.node_slab) - 1


def test_points_sampled_from_the_u_block_show_the_same_split():
    rng = np.random.default_rng(3)
    cells = np.argwhere(u_block()).astype(float)
    points = cells[rng.integers(len(cells), size=4000)] + rng.uniform(0, 1, (4000, 3))
    lattice = point_lattice(points, eps_abs=3.0)  # cells of 1: the U's own
    assert lattice.cell_size == pytest.approx(1.0) and lattice.mask.sum() == len(cells)
    graph = CellGraph.from_mask(lattice.mask, lattice.cell_size, lattice.origin)
    s = slab_structure(graph, (0.0, 0.0, 1.0), thickness=1.0)
    assert nodes_per_slab(s)[:2] == [1, 1] and set(nodes_per_slab(s)[2:]) == {2}


def test_bad_cell_inputs_say_what_is_wrong():
    with pytest.raises(InputError, match="boolean"):
        CellGraph.from_mask(np.ones((3, 3), int))
    with pytest.raises(InputError, match="no True cells"):
        CellGraph.from_mask(np.zeros((3, 3, 3), bool))
    with pytest.raises(InputError, match="point 1 is \\(1.0, nan, 0.0\\)"):
        decompose_solid(np.array([[0, 0, 0], [1, np.nan, 0], [2, 0, 0]]))


@pytest.mark.parametrize("dim, count, min_degrees", [(3, 33, 20.0), (4, 20, 40.0)])
def test_half_sphere_directions_are_spread_and_fixed(dim, count, min_degrees):
    d = half_sphere_directions(dim, count)
    cosines = np.abs(d @ d.T)
    np.fill_diagonal(cosines, 0)
    assert np.degrees(np.arccos(cosines.max())) >= min_degrees  # no two (or antipodes) close
    assert np.array_equal(d, half_sphere_directions(dim, count))


# The compiled lattice measure (cpp/lattice.cpp), against brute force on random boxes.
@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([(7, 5, 6), (4, 9, 3), (3, 4, 5, 3)]))
def test_compiled_lattice_measure_matches_brute_force(seed, shape):
    rng = np.random.default_rng(seed)
    solid = rng.random(shape) < 0.4
    if solid.sum() < len(shape) + 2:
        return
    # Column ends: set cells first or last of their line along every axis.
    expected = np.ones(shape, bool)
    for axis, n in enumerate(shape):
        index = np.arange(n).reshape([-1 if k == axis else 1 for k in range(len(shape))])
        run = np.where(solid, index, n)
        first = run.min(axis=axis, keepdims=True)
        last = np.where(solid, index, -1).max(axis=axis, keepdims=True)
        expected &= solid & ((index == first) | (index == last))
    assert column_ends(solid).tolist() == np.argwhere(expected).tolist()
    # The band's largest value: points inside the hull, not inside it shrunk by 1.
    points = np.argwhere(solid) + 0.5
    try:
        hull = ConvexHull(points)
    except QhullError:
        return
    normals, offsets = hull.equations[:, :-1], hull.equations[:, -1]
    axes = [np.arange(n) + 0.5 for n in shape]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(shape))
    plane = grid @ normals.T + offsets

    def band(slack: float) -> np.ndarray:  # grown by slack (shrunk if negative)
        return (plane <= 1e-9 + slack).all(axis=1) & ~(plane <= -1.0 - slack).all(axis=1)

    values = rng.random(shape).astype(np.float32) * (rng.random(shape) < 0.7)
    value, flat = _core.hull_band_max(values, np.ascontiguousarray(normals),
                                      np.ascontiguousarray(offsets), np.concatenate(axes),
                                      np.array(shape), np.zeros(len(shape), np.int64),
                                      1e-9, True, -1.0)
    # Lattice points often lie on a plane of the band exactly; the compiled interval and
    # this product may round such a tie either way, so the answer is checked between the
    # band shrunk and grown by a rounding's width: the largest value of the sure points
    # at most, of the possible points at least, and at a possible point.
    sure, possible = values.ravel() * band(-1e-9), values.ravel() * band(1e-9)
    if flat < 0:
        assert sure.max() == 0
    else:
        assert possible[flat] == value > 0 and sure.max() <= value <= possible.max()
    # A piece measured from its cells' box is measured as its subgraph is.
    graph = CellGraph.from_mask(solid)
    cells = np.sort(rng.choice(len(graph.points), max(1, len(graph.points) // 2),
                               replace=False))
    boxed = cells_concavity(graph, cells)
    whole = part_concavity(graph.subgraph(cells, edges=False), anchors=False)
    assert (boxed.depth, boxed.excess) == (whole.depth, whole.excess)
    assert np.array_equal(boxed.point, whole.point)
    # Components of each side: scipy's labels, renumbered by lowest cell.
    side = rng.random(len(graph.points)) < 0.5
    count, label = _side_components(graph, side)
    raw = np.empty(len(side), np.int64)
    total = 0
    for mine in (side, ~side):
        grid_mask = np.zeros(shape, bool)
        grid_mask[tuple(graph.grid_index[mine].T)] = True
        labels, n = ndimage.label(grid_mask)
        raw[mine] = labels[tuple(graph.grid_index[mine].T)] + total
        total += n
    assert count == total
    # The same partition, numbered in the order of each component's lowest cell.
    _, first = np.unique(raw, return_index=True)
    assert label[np.sort(first)].tolist() == list(range(count))
    assert all(len(set(label[raw == r])) == 1 for r in np.unique(raw))
