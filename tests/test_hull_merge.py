"""The final join measured on the hulls (solid/hull_merge.py)."""

import numpy as np
import trimesh

from convexdecomp import decompose_solid
from convexdecomp.solid.hull_merge import merge_hulls
from convexdecomp.solid.measure import collision_hausdorff


def _box_part(low, high, step=0.1):
    """A box's hull and a grid of points filling it (the part's samples)."""
    low, high = np.asarray(low, float), np.asarray(high, float)
    hull = trimesh.creation.box(high - low).apply_translation((low + high) / 2)
    axes = [np.arange(a, b + step / 2, step) for a, b in zip(low, high, strict=True)]
    points = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    return hull, points


def test_pieces_of_a_bar_join_and_an_l_corner_does_not():
    # A bar cut in three, and an upright on its middle: the bar's pieces join (their
    # hull adds nothing), the upright does not (the T's hull would span air).
    parts = [_box_part((0, 0, 0), (1, 1, 1)), _box_part((1, 0, 0), (2, 1, 1)),
             _box_part((2, 0, 0), (3, 1, 1)), _box_part((1, 0, 1), (2, 1, 3))]
    hulls, points = zip(*parts, strict=True)
    touching = np.array([[0, 1], [1, 2], [1, 3]])
    out, concavity, group = merge_hulls(list(hulls), list(points), np.zeros(4), touching,
                                        eps_abs=0.2)
    assert group.tolist() == [0, 0, 0, 1]
    assert len(out) == 2 and abs(out[0].volume - 3.0) < 1e-9
    assert concavity.tolist() == [0.0, 0.0]
    # With an epsilon as large as the notch, everything joins into one hull.
    out, concavity, group = merge_hulls(list(hulls), list(points), np.zeros(4), touching,
                                        eps_abs=2.5)
    assert group.tolist() == [0, 0, 0, 0]
    assert 0 < concavity[0] <= 2.5


def test_a_torus_by_the_papers_cover_keeps_its_fit_after_the_joins():
    torus = trimesh.creation.torus(major_radius=2.0, minor_radius=0.6)
    result = decompose_solid(torus, epsilon_coacd=0.05, strategy="reeb")
    assert (result.part_concavity <= result.epsilon + 1e-9).all()
    fit = collision_hausdorff(torus, list(result.hulls), samples=4000)
    # A hull rebuilt without its neighbours' points may leave a slit under half a cell.
    assert fit["uncovered"] < 0.5 * result.cell_size * 2 / np.ptp(torus.vertices, axis=0).max()
    assert fit["protrusion"] <= 0.05
    # Joined parts are whole in the labels and the cuts: no cut inside one part.
    assert {c.parts[0] != c.parts[1] for c in result.cuts} == {True}
    assert set(np.unique(result.part_of)) == set(range(result.n_parts))
