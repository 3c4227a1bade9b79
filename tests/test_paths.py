"""Shortest paths and inner distances through the parts, and the navigation mesh."""

import json

import networkx as nx
import numpy as np
import pytest
import shapely
from conftest import FRAME, L_SHAPE, U_SHAPE
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from shapely.geometry import LineString, Polygon, box
from test_properties import star_polygons

from convexdecomp import decompose
from convexdecomp.cli import main
from convexdecomp.errors import InputError, ParameterError
from convexdecomp.planar.paths import NavMesh, navmesh_of_parts

SETTINGS = settings(max_examples=25, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])
# A hole touching the outline at (2, 0): the shape is pinched to a point there.
PINCHED = Polygon(box(0, 0, 4, 4).exterior.coords, [[(2, 0), (3, 1.5), (1, 1.5)]])


def visibility_graph_distances(shape, a, b) -> np.ndarray:
    """The reference: Dijkstra over the graph of every vertex of the shape and the query
    points, joined where GEOS says the segment between them lies in the shape (grown by
    1e-12 of its size: the edge midpoints fall a rounding off their edges)."""
    grown = shape.buffer(1e-12 * np.sqrt(shape.area), join_style="mitre")
    nodes = np.concatenate([shapely.get_coordinates(shape), a, b])
    nodes = np.unique(nodes, axis=0)
    i, j = np.triu_indices(len(nodes), 1)
    segments = shapely.linestrings(np.stack([nodes[i], nodes[j]], axis=1))
    inside = shapely.covers(grown, segments)
    lengths = np.linalg.norm(nodes[i] - nodes[j], axis=1)[inside]
    graph = coo_matrix((lengths, (i[inside], j[inside])), shape=(len(nodes),) * 2)
    index = {tuple(p): k for k, p in enumerate(nodes)}
    table = dijkstra(graph, directed=False, indices=[index[tuple(p)] for p in a])
    return table[np.arange(len(a)), [index[tuple(p)] for p in b]]


def points_in(shape, count: int, seed: int) -> np.ndarray:
    """`count` random points of `shape`, and its vertices and edge midpoints (on the
    boundary, where rays graze corners)."""
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = shape.bounds
    candidates = shapely.points(rng.uniform((x0, y0), (x1, y1), (40 * count, 2)))
    inside = shapely.get_coordinates(candidates[shapely.contains(shape, candidates)])[:count]
    ring = shapely.get_coordinates(shape.exterior)
    return np.concatenate([inside, ring[:-1], (ring[:-1] + ring[1:]) / 2])


def assert_exact(ours, reference):
    np.testing.assert_allclose(ours, reference, rtol=1e-9, atol=1e-12)


@SETTINGS
@given(st.one_of(star_polygons(), star_polygons(with_hole=True)), st.integers(0, 2**16))
def test_inner_distances_equal_the_visibility_graphs(polygon, seed):
    if polygon.geom_type != "Polygon":
        return  # the hole cut the star in two; separate pieces have their own test
    result = decompose(polygon, epsilon=0.1)
    points = points_in(result.shape, 12, seed)
    order = np.random.default_rng(seed).permutation(len(points))
    a, b = points, points[order]
    try:
        assert_exact(result.inner_distances(a, b), visibility_graph_distances(result.shape, a, b))
    except AssertionError:
        open("/tmp/fail.txt", "w").write(polygon.wkt + "\n" + str(seed))
        raise


@pytest.mark.parametrize("shape", [U_SHAPE, L_SHAPE, FRAME, PINCHED], ids=lambda s: s.wkt[:20])
def test_paths_lie_inside_bend_at_corners_and_have_the_distance(shape):
    result = decompose(shape, epsilon=0.02)
    points = points_in(result.shape, 10, 7)
    grown = result.shape.buffer(1e-9 * result.R)
    boundary = result.shape.boundary
    for a in points[::3]:
        for b in points[1::2]:
            path = result.shortest_path(a, b)
            assert grown.covers(path)
            coords = np.array(path.coords)
            assert (coords[0] == a).all() and (coords[-1] == b).all()
            # Bends are the shape's reflex vertices, or cut ends on its boundary that
            # rounding left a hair inside it (the exact test takes them as corners).
            bends = shapely.points(coords[1:-1])
            assert shapely.dwithin(boundary, bends, 1e-12 * result.R).all()
            assert path.length == pytest.approx(result.inner_distance(a, b), rel=1e-12)
    assert_exact(result.inner_distances(points, points[::-1]),
                 visibility_graph_distances(result.shape, points, points[::-1]))


def test_a_path_passes_where_a_hole_touches_the_outline():
    result = decompose(PINCHED, epsilon=0.02)
    path = result.shortest_path((0.5, 0.1), (3.5, 0.1))
    assert list(path.coords) == [(0.5, 0.1), (2.0, 0.0), (3.5, 0.1)]


def test_the_matrix_is_the_pairs_distances_symmetric():
    result = decompose(FRAME, epsilon=0.02)
    samples = shapely.get_coordinates(shapely.line_interpolate_point(
        result.shape.exterior, np.linspace(0, 1, 30, endpoint=False), normalized=True))
    matrix = result.inner_distances(samples)
    i, j = np.meshgrid(np.arange(30), np.arange(30), indexing="ij")
    pairs = result.inner_distances(samples[i.ravel()], samples[j.ravel()]).reshape(30, 30)
    assert (matrix == matrix.T).all() and (np.diag(matrix) == 0).all()
    assert_exact(matrix, pairs)
    # Around the frame's hole, by one of its corners.
    assert result.inner_distance((0, 0), (4, 4)) == pytest.approx(2 * np.hypot(1, 3))


def test_separate_pieces_have_no_path():
    result = decompose(shapely.union_all([box(0, 0, 1, 1), box(2, 0, 3, 1)]))
    assert result.inner_distance((0.5, 0.5), (2.5, 0.5)) == np.inf
    with pytest.raises(InputError, match="separate pieces"):
        result.shortest_path((0.5, 0.5), (2.5, 0.5))


def test_bad_points_are_named():
    result = decompose(L_SHAPE)
    with pytest.raises(InputError, match=r"start: 1 point lies outside the shape: \(2, 2\)"):
        result.shortest_path((2, 2), (0.5, 0.5))
    with pytest.raises(InputError, match=r"a: 2 points lie outside the shape: \(5, 5\), \(-1, 0"):
        result.inner_distances([(5, 5), (-1, 0.5), (0.5, 0.5)], [(0.5, 0.5)] * 3)
    with pytest.raises(ParameterError, match="one b per a"):
        result.inner_distances([(0.5, 0.5)], [(0.5, 0.5)] * 2)
    with pytest.raises(ParameterError, match=r"\(n, 2\)"):
        result.inner_distances([(0.5, 0.5, 0.5)])
    with pytest.raises(ParameterError, match="finite"):
        result.shortest_path((np.nan, 0), (0.5, 0.5))


@pytest.mark.parametrize("source", ["example:camel-1.gif", "example:glyph_B.geojson"])
def test_the_navmesh_tiles_the_shape_with_convex_polygons(source):
    from convexdecomp.cli import resolve_input

    result = decompose(resolve_input(source))
    mesh = result.navmesh
    polygons = mesh.polygons
    assert mesh.n_polygons == len(polygons) >= len(result.parts)
    for polygon in polygons:
        ring = shapely.get_coordinates(polygon.exterior)[:-1]
        d1, d2 = np.roll(ring, -1, 0) - ring, np.roll(ring, -2, 0) - np.roll(ring, -1, 0)
        turn = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
        assert (turn >= -1e-12 * result.R**2).all(), "a polygon is not convex"
    area = result.shape.area
    assert shapely.union_all(polygons).symmetric_difference(result.shape).area <= 1e-9 * area
    assert sum(p.area for p in polygons) == pytest.approx(area, rel=1e-9)
    # Each polygon lies in the part it names.
    grown = [p.buffer(1e-9 * result.R) for p in result.parts]
    assert all(grown[k].covers(p) for k, p in zip(mesh.part, polygons, strict=True))
    # Every portal is an edge of exactly two polygons; neighbours are mutual.
    owner = np.repeat(np.arange(mesh.n_polygons), np.diff(mesh.indptr))
    following = np.arange(len(mesh.corners)) + 1
    following[mesh.indptr[1:] - 1] = mesh.indptr[:-1]
    edges = {}
    for j in range(len(mesh.corners)):
        key = frozenset((int(mesh.corners[j]), int(mesh.corners[following[j]])))
        edges.setdefault(key, []).append(int(owner[j]))
    for (p, q), ends in mesh.portals:
        assert sorted(edges[frozenset(ends.tolist())]) == [p, q]
        assert q in mesh.neighbours(p) and p in mesh.neighbours(q)
    walls = sum(1 for owners in edges.values() if len(owners) == 1)
    assert walls + len(mesh.portals) == len(edges)
    assert (mesh.neighbour >= 0).sum() == 2 * len(mesh.portals)


def test_the_navmesh_json_loads_back_the_same(tmp_path):
    result = decompose(FRAME, epsilon=0.02)
    path = tmp_path / "nav.json"
    result.navmesh.save(path)
    loaded = NavMesh.load(path)
    for name in ("vertices", "indptr", "corners", "neighbour", "part"):
        assert (getattr(loaded, name) == getattr(result.navmesh, name)).all(), name
    assert (loaded.portals == result.navmesh.portals).all()
    document = json.loads(path.read_text())
    assert document["neighbours"] == [loaded.neighbours(p) for p in range(loaded.n_polygons)]
    points = points_in(result.shape, 8, 3)
    assert (loaded.inner_distances(points) == result.inner_distances(points)).all()
    with pytest.raises(ParameterError, match="already exists"):
        result.navmesh.save(path)
    path.write_text('{"format": "something else"}')
    with pytest.raises(InputError, match="not a navmesh"):
        NavMesh.load(path)


def test_a_mesh_whose_portals_disagree_is_refused():
    mesh = navmesh_of_parts([box(0, 0, 1, 1), box(1, 0, 2, 1)], size=1.0)
    broken = mesh.neighbour.copy()
    broken[np.flatnonzero(mesh.neighbour < 0)[0]] = 1  # a wall claimed as a portal
    with pytest.raises(InputError, match="portal"):
        NavMesh.from_arrays(mesh.vertices, mesh.indptr, mesh.corners, broken, mesh.part, 1.0)


def test_the_same_input_gives_the_same_mesh_and_distances():
    first, second = (decompose(U_SHAPE, epsilon=0.02) for _ in range(2))
    for name in ("vertices", "corners", "neighbour"):
        assert (getattr(first.navmesh, name) == getattr(second.navmesh, name)).all()
    points = points_in(first.shape, 20, 1)
    assert first.inner_distances(points).tobytes() == second.inner_distances(points).tobytes()


def test_queries_from_threads_build_the_corner_graph_once_and_agree():
    from concurrent.futures import ThreadPoolExecutor

    shape = FRAME.union(box(3.5, 1, 6, 2)).difference(box(4.5, 1.2, 5, 1.8))
    points = points_in(shape, 40, 5)
    serial = navmesh_of_parts(decompose(shape, epsilon=0.02).parts, 4.0)
    expected = [serial.inner_distances(points[i::4], points[::-1][i::4]) for i in range(4)]
    shared = navmesh_of_parts(decompose(shape, epsilon=0.02).parts, 4.0)
    assert shared.n_links == 0  # built as queries reach the corners
    with ThreadPoolExecutor(4) as pool:
        got = list(pool.map(lambda i: shared.inner_distances(points[i::4], points[::-1][i::4]),
                            range(4)))
    assert all((g == e).all() for g, e in zip(got, expected, strict=True))
    # The same queries reach the same corners in any order: a corner linked twice by two
    # threads would count its links twice.
    assert shared.n_links == serial.n_links > 0


def test_the_graph_carries_portals_for_planners():
    result = decompose(U_SHAPE, epsilon=0.02)
    graph = result.graph
    for a, b, data in graph.edges(data=True):
        portal = LineString(data["portal"])
        for part in (result.parts[a], result.parts[b]):
            assert part.boundary.buffer(1e-9 * result.R).covers(portal)
        assert data["weight"] >= portal.distance(shapely.Point(graph.nodes[a]["anchor"]))
    ends = [n for n in graph if graph.degree(n) == 1]
    assert len(nx.shortest_path(graph, ends[0], ends[-1], weight="weight")) == len(graph)


def test_the_command_line_writes_navmesh_and_path(tmp_path, capsys):
    shape = tmp_path / "u.geojson"
    shape.write_text(json.dumps(shapely.geometry.mapping(U_SHAPE)))
    nav, out = tmp_path / "nav.json", tmp_path / "path.geojson"
    assert main(["decompose", str(shape), "--epsilon", "0.02", "--navmesh", str(nav)]) == 0
    assert NavMesh.load(nav).n_polygons >= 3
    assert main(["path", str(shape), "--epsilon", "0.02", "--from", "0.5,2.5",
                 "--to", "2.5,2.5", "-o", str(out)]) == 0
    feature = json.loads(out.read_text())
    assert feature["geometry"]["coordinates"] == [[0.5, 2.5], [1.0, 1.0], [2.0, 1.0],
                                                  [2.5, 2.5]]
    assert feature["properties"]["length"] == pytest.approx(2 * np.hypot(0.5, 1.5) + 1)
    capsys.readouterr()
    assert main(["path", str(nav), "--from", "0.5,2.5", "--to", "1.5,2.5"]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and "goal: 1 point lies outside the shape: (1.5, 2.5)" in error
    assert main(["path", str(nav), "--from", "0.5,2.5", "--to", "2.5,2.5", "-o", str(out)]) == 2
    assert "already exists" in capsys.readouterr().err
