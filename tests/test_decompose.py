import numpy as np
import pytest
import shapely
from conftest import FRAME, L_SHAPE, RECTANGLE, U_SHAPE, assert_decomposition_valid
from shapely import affinity

from convexdecomp import InputError, ParameterError, decompose


def test_rectangle_is_one_part_without_cuts():
    result = decompose(RECTANGLE)
    assert len(result.parts) == 1 and len(result.cuts) == 0
    assert_decomposition_valid(result)


def test_u_cuts_at_the_arm_bases():
    result = decompose(U_SHAPE)
    assert len(result.parts) == 3
    assert result.total_cut_length == pytest.approx(2.0, rel=1e-5)
    for cut in result.cuts:  # each cut ends at one of the two notch corners
        ends = np.asarray(cut.segment)
        assert min(np.linalg.norm(ends - c, axis=1).min() for c in ([1, 1], [2, 1])) < 1e-6
    assert_decomposition_valid(result)


def test_l_single_shortest_cut():
    result = decompose(L_SHAPE)
    assert len(result.cuts) == 1 and len(result.parts) == 2
    assert result.cuts[0].length == pytest.approx(1.0, rel=1e-5)
    assert_decomposition_valid(result)


def test_square_frame_needs_four_convex_parts():
    result = decompose(FRAME)
    assert len(result.parts) >= 4
    assert_decomposition_valid(result)
    for part in result.parts:  # convex up to the 1e-3 rad tilt of the sampled directions
        assert part.convex_hull.area == pytest.approx(part.area, rel=2e-3)
    assert result.total_cut_length == pytest.approx(4.0, rel=1e-5)


def test_convex_graph_links_parts_through_cuts():
    result = decompose(U_SHAPE)
    graph = result.graph
    assert graph.number_of_nodes() == 3 and graph.number_of_edges() == 2
    assert sorted(d for _, d in graph.degree()) == [1, 1, 2]


@pytest.mark.parametrize(
    "transform",
    [
        lambda g: affinity.rotate(g, 90, origin=(0, 0)),
        lambda g: affinity.translate(g, 100.0, -37.5),
        lambda g: affinity.scale(g, 7.0, 7.0, origin=(0, 0)),
        lambda g: shapely.reverse(g),
    ],
    ids=["rotate90", "translate", "scale", "reverse"],
)
@pytest.mark.parametrize("shape", [U_SHAPE, L_SHAPE, FRAME], ids=["U", "L", "frame"])
def test_invariance(shape, transform):
    base = decompose(shape)
    moved = decompose(transform(shape))
    assert len(moved.parts) == len(base.parts)
    assert moved.total_cut_length / moved.R == pytest.approx(base.total_cut_length / base.R,
                                                             rel=1e-6)


def test_determinism():
    a = decompose(FRAME).to_dict()
    b = decompose(FRAME).to_dict()
    a.pop("seconds"), b.pop("seconds")
    for result in (a, b):  # what the run took, not what it found
        result["solver"].pop("seconds"), result["solver"].pop("peak_memory_mb")
    assert a == b


def test_lp_greedy_method_is_valid_and_no_cheaper():
    exact = decompose(FRAME)
    greedy = decompose(FRAME, method="lp-greedy")
    assert_decomposition_valid(greedy)
    assert greedy.total_cut_length >= exact.total_cut_length - 1e-9


def test_epsilon_abs_matches_relative():
    a = decompose(U_SHAPE, epsilon=0.06)
    b = decompose(U_SHAPE, epsilon_abs=0.06 * a.R)
    assert b.epsilon == pytest.approx(0.06) and len(a.parts) == len(b.parts)


def test_large_epsilon_gives_fewer_parts():
    assert len(decompose(U_SHAPE, epsilon=0.9).parts) == 1


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"epsilon": 0}, "epsilon must be a positive"),
        ({"epsilon": -1}, "epsilon must be a positive"),
        ({"epsilon_abs": float("nan")}, "epsilon_abs must be a positive"),
        ({"epsilon": 0.1, "epsilon_abs": 1}, "not both"),
        ({"directions": 1}, "directions must be an integer >= 2"),
        ({"method": "magic"}, "not valid, must be one of"),
    ],
)
def test_bad_parameters(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        decompose(U_SHAPE, **kwargs)


def test_bad_inputs():
    with pytest.raises(InputError, match="empty"):
        decompose(shapely.Polygon())
    with pytest.raises(InputError, match="no foreground"):
        decompose(np.zeros((5, 5), dtype=bool))
    with pytest.raises(InputError, match="does not exist"):
        decompose("no/such/file.png")
    with pytest.raises(InputError, match="suffix"):
        decompose("shape.abc")


def test_multipolygon_components_are_decomposed_each():
    two = shapely.MultiPolygon([U_SHAPE, affinity.translate(L_SHAPE, 10, 0)])
    result = decompose(two)
    assert len(result.parts) == 5
    assert result.solver["components"] == 2
    assert_decomposition_valid(result)


def test_directional_concavity_of_parts():
    whole = decompose(U_SHAPE, epsilon=0.9)  # one part: the U itself
    # The notch is 2 deep; two points on the arm tops dip to the notch bottom to meet.
    assert whole.part_directional[0] * whole.R == pytest.approx(2.0, rel=1e-2)
    cut = decompose(U_SHAPE)
    assert np.all(cut.part_directional <= cut.epsilon * 1.001)
