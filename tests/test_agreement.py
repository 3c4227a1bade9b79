"""The shape-structure scorer on hand-made cases, and the cut costs' guarantee."""

import numpy as np
import pytest
from conftest import FRAME, L_SHAPE, U_SHAPE, assert_decomposition_valid
from hypothesis import example, given, settings
from hypothesis import strategies as st

from convexdecomp import decompose
from convexdecomp.agreement import (
    coarse_parts,
    cut_vertices,
    endpoint_scores,
    parts_from_labels,
    rand_index,
)
from convexdecomp.costs import COSTS, MINIMA_STRENGTH, boundary_concavity, cut_cost
from convexdecomp.errors import ParameterError

# A fan of 6 triangles over a hexagon-ish contour: vertex 0 is the apex.
FAN = np.array([[0, k, k + 1] for k in range(1, 7)])
FAN_POINTS = np.array([[0, 0]] + [[np.cos(a), np.sin(a)] for a in np.linspace(0, 3, 7)])


@settings(deadline=None)  # the machine is shared: timings are noise
@given(st.lists(st.integers(0, 4), min_size=2, max_size=30),
       st.lists(st.floats(0.1, 10), min_size=30, max_size=30))
def test_identical_partitions_score_one_whatever_the_ids(labels, areas):
    labels = np.array(labels)
    weights = np.array(areas[: len(labels)])
    assert rand_index(labels, labels * 7 + 3, weights) == pytest.approx(1.0)


def test_one_part_against_many_scores_the_chance_of_sharing_a_part():
    areas = np.array([1.0, 1.0, 2.0])
    # two random points (by area) fall in the same part of [0, 0, 1] with p = .5^2 + .5^2
    assert rand_index(np.zeros(3), np.array([0, 0, 1]), areas) == pytest.approx(0.5)
    assert rand_index(np.zeros(4), np.arange(4), np.ones(4)) == pytest.approx(0.25)
    # symmetric, and strictly between for a partial agreement
    a, b = np.array([0, 0, 1, 1]), np.array([0, 1, 1, 1])
    assert rand_index(a, b, np.ones(4)) == rand_index(b, a, np.ones(4))
    assert 0.25 < rand_index(a, b, np.ones(4)) < 1


def test_endpoint_matching_is_one_to_one_and_within_tolerance():
    # two of ours near one of theirs: only one matches
    assert endpoint_scores(np.array([0.100, 0.105]), np.array([0.1]), 1.0) == (0.5, 1.0,
                                                                             pytest.approx(2 / 3))
    assert endpoint_scores(np.array([0.5]), np.array([0.53]), 1.0)[2] == 0.0  # 3 % away
    assert endpoint_scores(np.array([0.5]), np.array([0.515]), 1.0)[2] == 1.0
    assert endpoint_scores(np.empty(0), np.empty(0), 1.0) == (1.0, 1.0, 1.0)
    assert endpoint_scores(np.empty(0), np.array([0.2]), 1.0) == (0.0, 0.0, 0.0)


def test_parts_cuts_and_coarse_levels_from_labels():
    labels = np.array([0, 0, 1, 1, 2, 0])
    fine = parts_from_labels(FAN, labels)
    assert len(np.unique(fine)) == 4  # 0-run, 1-run, the level-2 piece, the last 0
    assert cut_vertices(FAN, fine).tolist() == [0, 3, 5, 6]
    coarse = coarse_parts(FAN, labels, FAN_POINTS)
    assert len(np.unique(coarse)) == 3 and coarse[4] == coarse[3]  # the tip joins its part


def test_boundary_concavity_sees_the_notch_not_the_corners():
    ring = np.asarray(U_SHAPE.exterior.coords)[:-1]
    if not U_SHAPE.exterior.is_ccw:
        ring = ring[::-1]
    edges = np.column_stack([np.arange(len(ring)), (np.arange(len(ring)) + 1) % len(ring)])
    k = boundary_concavity(ring, edges, 0.1)
    reflex = {(1.0, 1.0), (2.0, 1.0)}
    for point, value in zip(map(tuple, ring), k, strict=True):
        assert value == (1.0 if point in reflex else 0.0)


def test_minima_cost_discounts_cuts_between_concave_ends():
    ring = np.array([[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]], float)
    edges = np.column_stack([np.arange(8), (np.arange(8) + 1) % 8])
    cost = cut_cost("minima", ring, edges, 0.1)
    across = np.array([[[1, 1], [2, 1]]], float)  # joins the two notch corners
    flat = np.array([[[0, 2], [1, 2]]], float)  # flat wall to flat wall
    assert cost(across, np.array([1.0]))[0] == pytest.approx(1 - MINIMA_STRENGTH)
    assert cost(flat, np.array([1.0]))[0] == pytest.approx(1.0)


@pytest.mark.parametrize("cost", COSTS)
@pytest.mark.parametrize("shape", [U_SHAPE, L_SHAPE, FRAME], ids=["U", "L", "frame"])
def test_every_cost_keeps_the_epsilon_guarantee(shape, cost):
    result = decompose(shape, epsilon=0.05, cost=cost)
    assert_decomposition_valid(result)
    assert result.solver["deep_parts_left"] == 0


@settings(max_examples=8, deadline=None)
@given(st.integers(5, 9), st.floats(0.3, 0.8), st.integers(0, 10_000))
@example(6, 0.3125, 143)  # the chain walk once tried a chord that left a side two corners
def test_minima_cost_on_random_stars_keeps_the_guarantee(points, inner, seed):
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, 2 * points))
    radii = np.where(np.arange(2 * points) % 2, 1.0, inner)
    from shapely.geometry import Polygon

    star = Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))
    if not star.is_valid:
        return
    assert_decomposition_valid(decompose(star, epsilon=0.08, cost="minima"))


def test_unknown_cost_is_refused():
    with pytest.raises(ParameterError, match="cost 'salience'"):
        decompose(U_SHAPE, cost="salience")
