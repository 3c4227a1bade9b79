"""The 3D engine gives the same answer wherever a mesh lies, and nearly the same however
it is turned (issue 33)."""

import numpy as np
import pytest
import trimesh

from convexdecomp.solid import decompose_solid
from convexdecomp.solid.lattice import ShapeFrame


def _table() -> trimesh.Trimesh:
    """A table top on four legs with a ring on it: overlapping closed pieces."""
    move = trimesh.transformations.translation_matrix
    pieces = [trimesh.creation.box((1.0, 0.6, 0.08), move((0, 0, 0.5))),
              trimesh.creation.annulus(0.15, 0.25, 0.08, transform=move((0, 0, 0.6)))]
    pieces += [trimesh.creation.box((0.08, 0.08, 0.5), move((x, y, 0.25)))
               for x in (-0.45, 0.45) for y in (-0.25, 0.25)]
    return trimesh.util.concatenate(pieces)


def _summary(result, shift=0.0):
    """Hull count, worst fit, and each hull's (volume, centre of mass) in the mesh's
    place, in the order of those centres rounded to 1e-3 (hulls of nearly equal volume,
    as a ring's, would swap places in volume order; the mean of a hull's corners moves
    with which near-coplanar points qhull keeps)."""
    hulls = sorted(((h.volume, *(h.center_mass - shift)) for h in result.hulls),
                   key=lambda row: tuple(np.round(row[1:], 3)))
    return len(result.hulls), result.max_concavity * result.R, np.array(hulls)


def _blob() -> trimesh.Trimesh:
    """An organic shape: an uneven ring (no flat faces, no mirror symmetry; 6 hulls)."""
    blob = trimesh.creation.torus(1.0, 0.35, major_sections=48, minor_sections=16)
    blob.vertices *= [1.6, 1.0, 1.0]
    for axis, bump in enumerate((0.15, 0.1, 0.05)):
        blob.vertices[:, axis] += bump * np.maximum(blob.vertices[:, axis], 0) ** 2
    return blob


@pytest.mark.parametrize("shape", ["table", "blob"])
def test_moved_mesh_same_hulls(shape):
    """Moved by a million times its size (its coordinates rounded on the way), the mesh
    gets the same hulls: before the shape's own frame the table got 11 hulls where it was
    and 17 moved by 1e6 (the lattice and the plane tries followed the world's numbers).
    The blob is decomposed along its principal axes, found again where it is moved."""
    mesh = _table() if shape == "table" else _blob()
    size = float(np.ptp(mesh.vertices, axis=0).max())
    count, fit, hulls = _summary(decompose_solid(mesh, epsilon_coacd=0.1))
    shift = 1e6 * size * np.array([1.0, -0.37, 0.71])
    moved = mesh.copy()
    moved.vertices = moved.vertices + shift
    result = decompose_solid(moved, epsilon_coacd=0.1)
    count2, fit2, hulls2 = _summary(result, shift)
    assert count2 == count
    # The blob's hulls come back 1e-8 apart (its coordinates are rounded at 1e-10 when
    # moved), and the measure samples each hull's faces in the order qhull gives them,
    # which a move that small can change: its worst fit then moves by sampling's noise.
    assert abs(fit2 - fit) <= (1e-6 if shape == "table" else 1e-3) * size
    # centroids to 1e-6 of the size: the hulls come back in the user's frame
    np.testing.assert_allclose(hulls2[:, 1:], hulls[:, 1:], atol=1e-6 * size)
    np.testing.assert_allclose(hulls2[:, 0], hulls[:, 0], atol=1e-6 * size**3)
    assert np.all(result.hulls[0].bounds[0] > shift - 2 * size)


@pytest.mark.parametrize("offset", [1e6, -3.7e4])
def test_frame_round_trip(offset):
    points = np.random.default_rng(1).uniform(-1, 2, (50, 3)) + offset
    frame = ShapeFrame.of(points)
    unit = frame.to_unit(points)
    assert unit.min() == 0.0 and unit.max() <= 1.0
    np.testing.assert_allclose(frame.to_user(unit), points, rtol=0, atol=1e-9 * abs(offset))


def test_turned_mesh_nearly_same_count():
    """As given and turned by three fixed rotations, the table gets nearly the same
    count within the bound: before the shape's own axes it got 11 / 15 / 14 / 13 hulls."""
    from scipy.spatial.transform import Rotation

    mesh = _table()
    counts = []
    for seed in range(4):
        turned = mesh.copy()
        if seed:
            turned.vertices = turned.vertices @ Rotation.random(random_state=seed).as_matrix().T
        result = decompose_solid(turned, epsilon_abs=0.05)
        assert result.max_concavity * result.R <= 0.05 + 1e-12
        axes = np.asarray(result.metadata.get("lattice_axes", np.eye(3)))
        assert np.allclose(axes @ axes.T, np.eye(3)) and np.linalg.det(axes) > 0
        counts.append(len(result.hulls))
    assert max(counts) / min(counts) <= 1.15, counts


def test_shape_axes_turn_with_the_mesh():
    """The table's axes turned by a rotation are the turned table's axes (the frame is
    the shape's, not the world's)."""
    from scipy.spatial.transform import Rotation

    from convexdecomp.solid.lattice import shape_axes

    mesh = _table()
    turn = Rotation.random(random_state=5).as_matrix()
    axes = shape_axes(mesh.vertices, mesh.faces)
    turned = shape_axes(mesh.vertices @ turn.T, mesh.faces)
    # each axis the same line (a symmetric table may point one either way)
    assert np.allclose(np.abs(np.sum(turned * (axes @ turn.T), axis=1)), 1.0, atol=1e-9)


def test_shape_axes_skip_faces_of_no_area():
    """A face of no area (three points on a line, as exported meshes carry) has no
    normal: it takes no part in the frame, and the box keeps its own axes, without a
    0/0 warning on the way (wallhole.obj has one)."""
    from convexdecomp.solid.lattice import shape_axes

    box = trimesh.creation.box((3.0, 2.0, 1.0))
    vertices = np.vstack([box.vertices, [[0.0, 0, 0], [0.5, 0, 0], [1.0, 0, 0]]])
    faces = np.vstack([box.faces, [[8, 9, 10]]])
    axes = shape_axes(vertices, faces)  # the suite makes a RuntimeWarning an error
    along = np.abs(axes).argmax(axis=1)  # each axis one of the box's
    assert sorted(along.tolist()) == [0, 1, 2]
    assert np.allclose(np.abs(axes), np.eye(3)[along], atol=1e-9)


def test_an_organic_shape_gets_its_principal_axes_turned_with_it():
    """A shape with no flat faces along any frame (a ring, its third moment made uneven
    by bumps) takes its principal axes: the same line in every pose, pointing the same
    way, longest first."""
    from scipy.spatial.transform import Rotation

    from convexdecomp.solid.lattice import shape_axes

    blob = _blob()
    axes = shape_axes(blob.vertices, blob.faces)
    assert np.abs(axes @ np.eye(3)).max(axis=1).min() > 0.99  # its own: about x, y, z
    for seed in (1, 2, 3):
        turn = Rotation.random(random_state=seed).as_matrix()
        turned = shape_axes(blob.vertices @ turn.T, blob.faces)
        assert np.allclose(turned, axes @ turn.T, atol=1e-9)


def test_tied_principal_moments_leave_the_axes_to_the_shape():
    """A ring around a rounded square has two equal principal moments (any pair of axes
    in its plane is principal, and rounding would pick one: here the diagonals); the
    smallest rectangle around its shadow picks the square's sides instead, turned with
    the ring in every pose (up to its own symmetry, which swaps them)."""
    import shapely.geometry
    from scipy.spatial.transform import Rotation

    from convexdecomp.solid.lattice import shape_axes

    t = np.linspace(0, 2 * np.pi, 97)[:-1]
    x = np.sign(np.cos(t)) * np.abs(np.cos(t)) ** 0.5
    y = np.sign(np.sin(t)) * np.abs(np.sin(t)) ** 0.5
    path = np.column_stack([x, y, np.zeros_like(x)])
    ring = trimesh.creation.sweep_polygon(shapely.geometry.Point(0, 0).buffer(0.2, 8),
                                          np.vstack([path, path[:1]]))
    for seed in (0, 1, 2, 3):
        turn = np.eye(3) if seed == 0 else Rotation.random(random_state=seed).as_matrix()
        axes = shape_axes(ring.vertices @ turn.T, ring.faces) @ turn  # back in its pose
        in_plane = axes[np.abs(axes[:, 2]) < 0.5][:, :2]
        assert len(in_plane) == 2
        # along the square's sides (x or y) to within 1 degree, not the diagonals
        assert np.abs(in_plane).max(axis=1).min() > np.cos(np.radians(1.0))


def test_epsilon_coacd_holds_in_the_users_box():
    """A bent pipe's principal box runs along its chord, 36 % longer than the box it
    came in; epsilon_coacd read on it let hulls stray 0.068 in CoACD's units of the
    user's box at 0.05. The hulls are now held to the shorter of the two boxes, so the
    fit holds in the user's units (to the judge's sampling); turned so that its own box
    is the shorter, the pipe gets the bound its own box gives."""
    import shapely.geometry

    from convexdecomp.solid.measure import collision_hausdorff

    arc = np.linspace(0, np.pi / 2, 30)
    pipe = trimesh.creation.sweep_polygon(
        shapely.geometry.Point(0, 0).buffer(0.04, 8),
        np.column_stack([0.5 * np.cos(arc), 0.5 * np.sin(arc), np.zeros_like(arc)]))
    result = decompose_solid(pipe, epsilon_coacd=0.05)
    fit = collision_hausdorff(pipe, list(result.hulls), samples=20_000)
    assert fit["hausdorff"] <= 0.05 * 1.03, fit
    side = float(np.ptp(pipe.vertices, axis=0).max())
    assert result.epsilon_abs == pytest.approx(0.05 * side / 2, rel=1e-5)
    # its chord along y, as its own frame has it, then turned about the chord
    chord = trimesh.transformations.rotation_matrix(-np.pi / 4, [0, 0, 1])
    turned = pipe.copy().apply_transform(chord)
    own = float(np.ptp(turned.vertices, axis=0)[1])
    turned.apply_transform(trimesh.transformations.rotation_matrix(0.3, [0, 1, 0]))
    assert own > 1.3 * side and np.ptp(turned.vertices, axis=0).max() <= own * (1 + 1e-9)
    again = decompose_solid(turned, epsilon_coacd=0.05)
    assert again.epsilon_abs == pytest.approx(0.05 * own / 2, rel=1e-3)
