"""The compiled planar core through its Python API: exact ties, point location, silence
and the same answer under load."""

import json
import subprocess
import sys

import numpy as np
import pytest
import shapely
from conftest import L_SHAPE

from convexdecomp import decompose
from convexdecomp.cover import solve_cover
from convexdecomp.planar.shape import PlanarShape
from convexdecomp.planar.sweep import SweepError, build_sweep

#: Exact axis and diagonal directions: every vertex of a grid polygon ties with others.
TIED = [np.array([0.0, 1.0]), np.array([1.0, 0.0]), np.array([1.0, 1.0]) / np.sqrt(2)]


def grid_polygon(seed: int) -> shapely.Polygon:
    """The largest piece of a union of random unit squares: many vertices at equal
    heights, collinear edges and notches one cell wide."""
    rng = np.random.default_rng(seed)
    cells = np.argwhere(rng.random((9, 9)) < 0.55)
    union = shapely.union_all([shapely.box(c, r, c + 1, r + 1) for r, c in cells])
    piece = max(shapely.get_parts(union), key=lambda p: p.area)
    return shapely.Polygon(piece.exterior)  # holes filled: one ring


@pytest.mark.parametrize("seed", range(8))
def test_exact_ties_locate_like_shapely(seed):
    polygon = grid_polygon(seed)
    shape = PlanarShape(polygon)
    points = np.random.default_rng(seed).uniform(-0.5, 9.5, (400, 2))
    inside = shapely.contains_xy(polygon, points[:, 0], points[:, 1])
    for direction in TIED:
        try:
            sweep = build_sweep(shape.vertices, shape.edges, direction)
        except SweepError:
            continue  # refused, never wrong (the shape turns the direction)
        nodes = sweep.locate(points)
        np.testing.assert_array_equal(nodes >= 0, inside)
        # A tree (no holes): one fewer adjacency than nodes, every chord a bridge.
        assert len(sweep.adjacency) == len(sweep.node_slab) - 1
        assert sweep.chord_is_bridge.all()
        # Each chord of positive length runs inside the polygon.
        real = sweep.chord_length > 1e-9
        middle = sweep.chord_segment[real].mean(axis=1)
        assert shapely.contains_xy(polygon.buffer(1e-9), middle[:, 0], middle[:, 1]).all()


def test_points_in_one_trapezoid_share_a_node_and_others_do_not():
    sweep = PlanarShape(L_SHAPE).sweep(np.array([0.0, 1.0]))
    nodes = sweep.locate(np.array([[0.5, 0.2], [2.5, 0.8], [0.5, 2.5], [2.5, 2.5]]))
    assert nodes[0] == nodes[1] >= 0  # the foot: one slab, one interval
    assert nodes[2] >= 0 and nodes[2] != nodes[0]
    assert nodes[3] == -1  # beside the upright: outside


def test_bad_arrays_are_refused_with_a_clear_error():
    with pytest.raises(ValueError, match="vertex that does not exist"):
        build_sweep(np.zeros((3, 2)), np.array([[0, 1], [1, 7], [7, 0]]), np.array([0, 1.0]))


def test_the_solver_prints_nothing(capfd):
    # An odd cycle: the LP is fractional (1/2 each), so branch-and-bound runs too.
    cycle = np.array([[1, 1, 0, 0, 0], [0, 1, 1, 0, 0], [0, 0, 1, 1, 0], [0, 0, 0, 1, 1],
                      [1, 0, 0, 0, 1]], dtype=bool)
    solution = solve_cover(cycle, np.ones(5))
    assert solution.stats["milp_calls"] == 2 and solution.cost == 3
    decompose(L_SHAPE, epsilon=0.05)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def _parts(source) -> str:
    """The whole JSON result but for its timings and memory."""
    result = decompose(source, epsilon=0.06).to_dict()
    result.pop("seconds", None)
    result["solver"] = {k: v for k, v in result["solver"].items()
                        if k not in ("seconds", "peak_memory_mb")}
    return json.dumps(result, sort_keys=True)


def test_same_parts_with_the_cores_busy():
    # The cover stops on branch-and-bound nodes, never on the clock: a loaded machine
    # gives the same parts, byte for byte.
    quiet = _parts("example:camel-1.gif")
    spin = [sys.executable, "-c", "import time\nend = time.time() + 60\n"
            "while time.time() < end: pass"]
    busy = [subprocess.Popen(spin) for _ in range(2)]
    try:
        loaded = _parts("example:camel-1.gif")
    finally:
        for process in busy:
            process.kill()
            process.wait()
    assert loaded == quiet


def test_cover_rows_past_the_memory_budget_are_refused_by_name():
    from convexdecomp.memory import MemoryBudgetError

    # 30 teeth: thousands of mutex pairs, each separated by many candidate chords.
    teeth = [shapely.box(2 * i, 0, 2 * i + 1, 10) for i in range(30)]
    comb = shapely.union_all([*teeth, shapely.box(0, 0, 59, 1)])
    with pytest.raises(MemoryBudgetError, match="the cover's rows .* raise epsilon"):
        decompose(comb, epsilon=0.05, max_memory="4M")
