"""Colliders engines load (issue 30, 3D): primitives where they meet the hulls' bound,
their exports (URDF, MJCF, GLB with OMI physics), mass from the solid, disjoint hulls."""


import numpy as np
import pytest
import trimesh
from shapely.geometry import Polygon

from convexdecomp import decompose
from convexdecomp.errors import ParameterError
from convexdecomp.solid import decompose_solid
from convexdecomp.solid.measure import collision_hausdorff
from convexdecomp.solid.primitives import Collider

EPS = 0.05  # CoACD's units: the longest side is 2
L_OUTLINE = [(0, 0), (2, 0), (2, 0.5), (0.5, 0.5), (0.5, 1.5), (0, 1.5)]


@pytest.fixture(scope="module")
def ell():
    """An L-shaped block 2 x 1.5 x 0.4: two boxes."""
    return trimesh.creation.extrude_polygon(Polygon(L_OUTLINE), 0.4)


@pytest.fixture(scope="module")
def ell_auto(ell):
    return decompose_solid(ell, epsilon_coacd=EPS, colliders="auto")


@pytest.fixture(scope="module")
def rod():
    return trimesh.creation.cylinder(radius=0.3, height=2.0, sections=64)


def collider_meshes(result):
    return [c.mesh() if c.is_primitive else result.hulls[c.parts[0]]
            for c in result.colliders]


def test_default_has_no_colliders_and_the_same_json_keys(ell, ell_auto):
    plain = decompose_solid(ell, epsilon_coacd=EPS)
    assert plain.colliders == ()
    assert "colliders" not in plain.to_dict()
    assert plain.n_parts == ell_auto.n_parts  # the parts do not depend on the colliders


def test_auto_puts_boxes_on_a_block_of_boxes_within_the_bound(ell, ell_auto):
    kinds = [c.kind for c in ell_auto.colliders]
    assert "box" in kinds
    covered = sorted(p for c in ell_auto.colliders for p in c.parts)
    assert covered == list(range(ell_auto.n_parts))
    # Judged by the benchmark's own measure, which the fit never saw.
    fit = collision_hausdorff(ell, collider_meshes(ell_auto), samples=5000)
    assert fit["hausdorff"] <= EPS + 0.005
    for c in ell_auto.colliders:
        if c.kind == "box":
            assert np.allclose(c.rotation.T @ c.rotation, np.eye(3), atol=1e-9)
            assert np.linalg.det(c.rotation) == pytest.approx(1.0)
            assert c.volume <= 1.25 * ell.volume


def test_a_rod_is_one_cylinder_of_its_radius(rod):
    result = decompose_solid(rod, epsilon_coacd=EPS, colliders="auto")
    (collider,) = result.colliders
    assert collider.kind == "cylinder"
    bound = result.epsilon_abs
    assert collider.radius == pytest.approx(0.3, abs=bound)
    assert collider.half_height == pytest.approx(1.0, abs=bound)
    assert abs(collider.rotation[:, 2] @ [0, 0, 1]) == pytest.approx(1.0, abs=1e-6)
    row = result.to_dict()["colliders"][0]
    assert row["kind"] == "cylinder" and set(row) >= {"centre", "rotation", "quaternion",
                                                      "radius", "half_height", "parts"}


def test_a_primitive_that_misses_the_bound_is_not_kept():
    # A cone: no box, sphere, capsule or cylinder is within 0.05 of it at this size.
    cone = trimesh.creation.cone(radius=1.0, height=2.0, sections=64)
    result = decompose_solid(cone, epsilon_coacd=EPS, colliders="auto")
    for c in result.colliders:
        if c.is_primitive:
            fit = collision_hausdorff(cone, [c.mesh()], samples=4000)
            assert fit["hausdorff"] <= EPS + 0.005
    assert any(not c.is_primitive for c in result.colliders)


def test_primitives_never_has_more_colliders_than_auto(ell, ell_auto):
    joined = decompose_solid(ell, epsilon_coacd=EPS, colliders="primitives")
    assert len(joined.colliders) <= len(ell_auto.colliders)


def test_capsule_surface_and_distance_agree():
    pill = Collider("capsule", (0,), centre=np.array([1.0, 2, 3]),
                    rotation=trimesh.transformations.random_rotation_matrix(
                        np.random.default_rng(1).random(3))[:3, :3],
                    radius=0.4, half_height=0.7)
    points = pill.surface_points(2000)
    centre = pill.centre
    assert pill.outside(points).max() < 1e-9
    assert pill.outside(centre + 1.01 * (points - centre)).min() > 0  # just outside
    assert pill.mesh().volume == pytest.approx(pill.volume, rel=0.01)


@pytest.mark.parametrize("bad, words", [
    ({"colliders": "boxes"}, "colliders 'boxes' is not valid"),
])
def test_unknown_collider_kind_is_one_clear_line(ell, bad, words):
    with pytest.raises(ParameterError, match=words):
        decompose_solid(ell, epsilon_coacd=EPS, **bad)


def test_colliders_on_a_2d_input_or_a_point_set_are_refused():
    square = Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])
    with pytest.raises(ParameterError, match="colliders is for 3D inputs"):
        decompose(square, colliders="auto")
    points = np.random.default_rng(0).random((500, 3))
    with pytest.raises(ParameterError, match="point set"):
        decompose_solid(points, epsilon_abs=0.2, colliders="auto")
