"""Shared test shapes and the decomposition validity check."""

from importlib.resources import files
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Polygon, box

#: Small fixtures kept in the repository (the trimesh meshes the tests use, MIT).
DATA = Path(__file__).resolve().parent / "data"
#: The polygons with holes shipped in the package (glyphs, earcut fixtures, countries).
POLYGONS = Path(str(files("convexdecomp") / "data" / "polygons"))

U_SHAPE = Polygon([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)])
L_SHAPE = Polygon([(0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3)])
FRAME = box(0, 0, 4, 4).difference(box(1, 1, 3, 3))
RECTANGLE = box(0, 0, 3, 1)


def u_grid(shape, base: int, arm: int) -> np.ndarray:
    """A U of cells: the lowest `base` layers along the last axis, and arms `arm` cells
    thick at both ends of the first axis, rising to the top."""
    grid = np.zeros(shape, bool)
    grid[..., :base] = True
    grid[:arm] = True
    grid[-arm:] = True
    return grid


def sweep_chords(draw, shape, directions: tuple[int, int], per_direction: int) -> np.ndarray:
    """(K, 2, 2): chords of `shape`'s sweeps (a hypothesis `draw`): in `directions` (least,
    most) of 16, up to `per_direction` of each, none shorter than 1e-6. They end on the
    boundary, at reflex vertices, and cross each other."""
    from hypothesis import strategies as st

    from convexdecomp.directions import half_circle_directions

    least, most = directions
    chords = []
    for k in draw(st.lists(st.integers(0, 15), min_size=least, max_size=most, unique=True)):
        sweep = shape.sweep(half_circle_directions(16)[k])
        pick = draw(st.lists(st.integers(0, len(sweep.chord_length) - 1), min_size=1,
                             max_size=per_direction, unique=True))
        chords += [sweep.chord_segment[i] for i in pick if sweep.chord_length[i] > 1e-6]
    return np.array(chords).reshape(-1, 2, 2)


def assert_decomposition_valid(result, *, depth_slack: float = 1.02):
    """Parts cover the shape without overlapping; every part is within epsilon."""
    parts = list(result.parts)
    union = shapely.union_all(parts)
    area = result.shape.area
    assert abs(union.area - area) <= 1e-6 * area, "parts do not cover the shape"
    assert abs(sum(p.area for p in parts) - area) <= 1e-6 * area, "parts overlap"
    assert union.symmetric_difference(result.shape).area <= 1e-6 * area
    assert np.all(result.part_depth <= result.epsilon * depth_slack), result.part_depth


def assert_parts_tile_input(result, polygon, rounding: float = 0.0):
    """The parts are the user's own polygon cut up: union equal to it (to 1e-9 of its
    area), no overlap, every input vertex on the boundary of a part. `rounding` is the
    coordinates' own rounding where the polygon lies (in R): the cut ends are rounded
    there too, so union and areas may then differ by up to ten times that."""
    parts = list(result.parts)
    area = polygon.area
    slack = max(10 * rounding, 1e-9) * area
    assert shapely.union_all(parts).symmetric_difference(polygon).area <= slack
    assert abs(sum(p.area for p in parts) - area) <= slack, "parts overlap"
    assert result.shape.symmetric_difference(polygon).area <= 1e-12 * area
    vertices = shapely.points(shapely.get_coordinates(polygon))
    edges = shapely.union_all([p.boundary for p in parts])
    assert shapely.dwithin(edges, vertices, 1e-9 * result.R).all(), "an input vertex is lost"
