"""The convex fast path (solid/own_hull.py): a closed mesh within epsilon of its own hull
is that hull, shown by a proof over the whole hull surface."""

import numpy as np
import pytest
import trimesh

from convexdecomp import decompose_solid
from convexdecomp.solid.own_hull import own_hull_within, own_hulls_within, point_triangle_distance


def _dented_sphere(depth: float) -> trimesh.Trimesh:
    """A unit icosphere with one vertex pushed `depth` towards the centre."""
    sphere = trimesh.creation.icosphere(subdivisions=3)
    vertices = sphere.vertices.copy()
    vertices[0] *= 1.0 - depth
    return trimesh.Trimesh(vertices, sphere.faces, process=False)


def _hull_stray(hull, mesh, count: int = 4000) -> float:
    """The largest distance from dense samples of the hull's surface to the mesh."""
    points = np.concatenate([hull.vertices,
                             trimesh.sample.sample_surface(hull, count, seed=1)[0]])
    return float(trimesh.proximity.closest_point(mesh, points)[1].max())


def test_a_convex_mesh_is_one_hull_equal_to_its_hull():
    box = trimesh.creation.box((3.0, 2.0, 1.0))
    result = decompose_solid(box, epsilon_coacd=0.05)
    assert result.n_parts == 1 and result.metadata["own_hull"]
    assert result.hulls[0].volume == pytest.approx(box.convex_hull.volume, rel=1e-12)
    assert np.allclose(np.sort(result.hulls[0].vertices, axis=0),
                       np.sort(box.convex_hull.vertices, axis=0))
    assert result.max_concavity == 0.0 and not len(result.cells)
    with pytest.raises(ValueError, match="own hull"):
        result.label_grid()


def test_a_turned_convex_mesh_gets_the_same_hull():
    box = trimesh.creation.box((3.0, 2.0, 1.0))
    turn = trimesh.transformations.rotation_matrix(0.7, [1.0, 2.0, 3.0])
    turned = box.copy().apply_transform(turn)
    result = decompose_solid(turned, epsilon=0.06)
    assert result.n_parts == 1
    assert result.hulls[0].volume == pytest.approx(6.0, rel=1e-9)


def test_a_near_convex_mesh_within_epsilon_is_one_hull():
    mesh = _dented_sphere(0.04)  # a dent of about 0.03 under the hull
    eps = 0.05
    found = own_hull_within(mesh, eps, wound=True)
    assert found is not None
    hull, stray = found
    measured = _hull_stray(hull, mesh)  # dense samples: the proof's bound holds
    assert 0.005 < measured <= eps and 0.005 < stray <= eps
    result = decompose_solid(mesh, epsilon_abs=eps)
    assert result.n_parts == 1 and result.metadata["own_hull"]


def test_a_dent_past_epsilon_is_left_to_the_lattice():
    mesh = _dented_sphere(0.2)  # about 0.18 under the hull
    assert own_hull_within(mesh, 0.05, wound=True) is None
    assert own_hulls_within(mesh, 0.05, wound=True) is None


def test_a_clearly_concave_mesh_is_not_one_hull():
    ring = trimesh.creation.annulus(r_min=0.5, r_max=1.0, height=0.5)
    assert own_hulls_within(ring, 0.05, wound=True) is None
    assert own_hulls_within(ring, 0.6, wound=True) is not None  # its hole is 0.5 wide


def test_pieces_are_hulls_of_their_own_and_joined_where_the_join_is_within():
    a = trimesh.creation.box((1.0, 1.0, 1.0))
    far = trimesh.creation.box((1.0, 1.0, 1.0)).apply_translation((3.0, 0.0, 0.0))
    near = trimesh.creation.box((1.0, 1.0, 1.0)).apply_translation((1.02, 0.0, 0.0))
    apart = own_hulls_within(trimesh.util.concatenate([a, far]), 0.05, wound=True)
    assert [round(float(h.volume), 9) for h, _ in apart] == [1.0, 1.0]
    joined = own_hulls_within(trimesh.util.concatenate([a, near]), 0.05, wound=True)
    assert len(joined) == 1 and joined[0][0].volume == pytest.approx(2.02)
    inward = trimesh.util.concatenate([a, far.copy().invert()])  # solid: not the union
    assert own_hulls_within(inward, 0.05, wound=True) is None


def test_point_triangle_distance_is_exact():
    rng = np.random.default_rng(3)
    triangles = rng.normal(size=(500, 3, 3))
    points = rng.normal(size=(500, 3)) * 2
    ours = point_triangle_distance(points, triangles)
    theirs = np.linalg.norm(
        trimesh.triangles.closest_point(triangles, points) - points, axis=1)
    assert np.allclose(ours, theirs, atol=1e-12)
