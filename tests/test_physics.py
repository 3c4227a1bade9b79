"""2D physics pieces: convex, at most max_vertices corners, covering the shape, and a
silhouette built from them comes to rest on the ground in pymunk."""

import json
from importlib.resources import files

import numpy as np
import pytest
import shapely
from conftest import FRAME, U_SHAPE
from shapely.geometry import Polygon

from convexdecomp import decompose
from convexdecomp.cli import main
from convexdecomp.physics import convex_pieces, simplify_convex_outward, split_convex


def is_convex_ccw(ring):
    edges = np.roll(ring, -1, axis=0) - ring
    turns = edges[:, 0] * np.roll(edges[:, 1], -1) - edges[:, 1] * np.roll(edges[:, 0], -1)
    return np.all(turns >= -1e-9)


@pytest.mark.parametrize("max_vertices", [3, 4, 8])
def test_pieces_are_small_convex_and_cover_the_shape(max_vertices):
    result = decompose(str(files("convexdecomp") / "examples" / "fork-1.gif"))
    pieces = convex_pieces(result, max_vertices)
    assert all(3 <= len(p) <= max_vertices and is_convex_ccw(p) for p in pieces)
    cover = shapely.union_all([Polygon(p) for p in pieces])
    assert result.shape.difference(cover).area <= 1e-9 * result.shape.area


def test_simplification_only_grows_and_splitting_tiles():
    angles = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    circle = np.column_stack([np.cos(angles), np.sin(angles)])
    simple = simplify_convex_outward(circle, 0.05)
    assert len(simple) < 40 and Polygon(simple).contains(Polygon(circle).buffer(-1e-12))
    tiles = split_convex(simple, 5)
    assert sum(Polygon(t).area for t in tiles) == pytest.approx(Polygon(simple).area)


def test_cli_writes_pieces_with_units_and_ccw_y_up(tmp_path):
    out = tmp_path / "pieces.json"
    assert main(["decompose", "example:fork-1.gif", "--pieces", str(out),
                 "--max-vertices", "6"]) == 0
    document = json.loads(out.read_text())
    assert "y = -row" in document["units"]
    for piece in document["pieces"]:
        ring = np.array(piece["vertices"])
        assert len(ring) <= 6 and is_convex_ccw(ring)
        assert np.all(ring[:, 1] <= 0)  # image rows are >= 0, so y = -row is <= 0
    assert main(["decompose", "example:fork-1.gif", "--pieces", str(tmp_path / "p.json"),
                 "--max-vertices", "2"]) == 2


@pytest.mark.parametrize("shape", [U_SHAPE, FRAME], ids=["U", "frame"])
def test_a_body_of_pieces_comes_to_rest_on_the_ground_in_pymunk(shape):
    pymunk = pytest.importorskip("pymunk")
    pieces = convex_pieces(decompose(shape, epsilon=0.05), 8)
    space = pymunk.Space()
    space.gravity = (0.0, -9.81)
    ground = pymunk.Segment(space.static_body, (-50, 0), (50, 0), 0.0)
    ground.friction = 1.0
    body = pymunk.Body()
    body.position = (0.0, 2.0)  # dropped from 2 units up
    shapes = [pymunk.Poly(body, [tuple(v) for v in p]) for p in pieces]
    for s in shapes:
        s.density, s.friction = 1.0, 1.0
    space.add(ground, body, *shapes)
    for _ in range(600):  # 10 s at 60 Hz
        space.step(1 / 60)
    lowest = min(body.local_to_world(v).y for p in pieces for v in map(tuple, p))
    assert abs(lowest) < 0.05  # resting on the plane (pymunk's collision slop is 0.1)
    assert abs(body.velocity.length) < 1e-2 and abs(body.angular_velocity) < 1e-2
    assert len(shapes) == len(pieces)
