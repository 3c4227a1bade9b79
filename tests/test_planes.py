"""3D cuts by planes through the deepest pocket, small parts dissolved, and the guarantee
measured on the mesh (cells/engine.py, cells/dissolve.py, solid/hull_merge.check_hulls)."""

import numpy as np
import pytest
import trimesh
from test_solid import L_BLOCK, U_BLOCK, extruded

from convexdecomp import decompose_solid
from convexdecomp.cells.concavity import part_concavity
from convexdecomp.cells.dissolve import dissolve_small_parts
from convexdecomp.cells.graph import CellGraph
from convexdecomp.cli import main
from convexdecomp.errors import ParameterError
from convexdecomp.solid.hull_merge import check_hulls
from convexdecomp.solid.measure import collision_hausdorff

EPSILONS = (0.04, 0.05, 0.06, 0.08, 0.10, 0.12, 0.15)


def test_the_l_block_is_two_parts_at_every_epsilon():
    # Cut at the inner corner by an axis plane, the L is two boxes whatever epsilon is;
    # the paper's cover across 33 directions gave 2 to 5 parts over the same range.
    mesh = extruded(L_BLOCK)
    counts = [decompose_solid(mesh, epsilon_coacd=e).n_parts for e in EPSILONS]
    assert counts == [2] * len(EPSILONS)


def test_the_u_block_is_three_parts_at_every_epsilon():
    mesh = extruded(U_BLOCK)
    counts = [decompose_solid(mesh, epsilon_coacd=e).n_parts for e in EPSILONS]
    assert counts == [3] * len(EPSILONS)


def test_the_pocket_is_where_the_part_stands_off_its_hull():
    # An L in the x-z plane: the hull's deepest point is on its slanted face, and the
    # pocket under it and the part's point nearest it lie on the inner face of an arm
    # (x = 4 or z = 4), between cells.
    block = np.zeros((12, 8, 12), bool)
    block[:, :, :4] = True
    block[:4, :, 4:] = True
    found = part_concavity(CellGraph.from_mask(block))
    assert found.depth > 2
    for x, _, z in (found.pocket, found.witness):
        assert min(abs(x - 4), abs(z - 4)) < 1e-9 and max(x, z) >= 4
    assert found.excess > 0  # the hull holds the air between the arms


def test_a_small_part_between_two_is_shared_only_while_both_hold():
    # A slice of two cells between two blocks of a bar goes half to each.
    graph = CellGraph.from_mask(np.ones((12, 3, 3), bool))
    part_of = np.repeat([0, 1, 2], [45, 18, 45])
    new, depth, gone = dissolve_small_parts(graph, part_of, np.zeros(3), 0.5)
    assert gone.tolist() == [1] and np.bincount(new).tolist() == [54, 54]
    assert depth.tolist() == [0.0, 0.0]
    # The corner block of an L would leave a staircase on both arms' hulls: it stays
    # when the bound is under the staircase's half a cell.
    block = np.zeros((12, 3, 12), bool)
    block[:, :, :3] = True
    block[:3, :, 3:] = True
    graph = CellGraph.from_mask(block)
    foot = graph.points[:, 0] > 3
    corner = (graph.points[:, 0] < 3) & (graph.points[:, 2] < 3)
    part_of = np.where(foot, 0, np.where(corner, 1, 2))
    concavity = [part_concavity(graph.subgraph(np.nonzero(part_of == p)[0],
                                                edges=False)).depth for p in range(3)]
    new, _, gone = dissolve_small_parts(graph, part_of, np.array(concavity), 0.25)
    assert len(gone) == 0 and np.array_equal(new, part_of)
    new, depth, gone = dissolve_small_parts(graph, part_of, np.array(concavity), 0.5)
    assert gone.tolist() == [1] and len(depth) == 2 and (depth <= 0.5).all()


def test_a_hull_that_strays_past_epsilon_is_rebuilt_from_its_own_points():
    # A unit cube's points, and a borrowed point far above it: the hull through it strays,
    # the one without it does not.
    grid = np.stack(np.meshgrid(*[np.linspace(0, 1, 11)] * 3, indexing="ij"), -1)
    points = np.concatenate([grid.reshape(-1, 3), [[0.5, 0.5, 1.6]]])
    own = np.ones(len(points), bool)
    own[-1] = False
    hull = trimesh.convex.convex_hull(points)
    hulls, concavity, rebuilt = check_hulls([hull], [points], [own], np.zeros(1), 0.1)
    assert rebuilt == 1 and abs(hulls[0].volume - 1.0) < 1e-9
    assert concavity[0] <= 0.1
    # Kept when it strays no more than epsilon, and its stray is reported.
    hulls, concavity, rebuilt = check_hulls([hull], [points], [own], np.zeros(1), 1.0)
    assert rebuilt == 0 and hulls[0] is hull and 0.1 < concavity[0] <= 1.0


def test_parts_hold_epsilon_on_the_mesh_not_only_on_the_lattice(tmp_path):
    # Through an STL file (float32 vertices) the U's lattice measures one part within
    # epsilon whose hull strays past it on the mesh: that part is cut again.
    path = tmp_path / "u.stl"
    extruded(U_BLOCK).export(path)
    result = decompose_solid(path, epsilon_abs=0.8)
    assert (result.part_concavity * result.R <= 0.8 + 1e-9).all()
    fit = collision_hausdorff(trimesh.load(path), list(result.hulls), samples=6000)
    scale = 2 / np.ptp(trimesh.load(path).vertices, axis=0).max()
    assert fit["protrusion"] <= 0.8 * scale * 1.05  # the judge samples other points


def test_both_strategies_keep_every_part_within_epsilon_and_the_cover_is_repeatable():
    torus = trimesh.creation.torus(major_radius=2.0, minor_radius=0.6)
    planes = decompose_solid(torus, epsilon_coacd=0.05)
    reeb = decompose_solid(torus, epsilon_coacd=0.05, strategy="reeb")
    for result in (planes, reeb):
        assert (result.part_concavity <= result.epsilon + 1e-9).all()
        assert result.solver["strategy"] in ("planes", "reeb")
    assert planes.solver["plane_cuts"] >= 1 and reeb.solver["reeb_cuts"] >= 1
    # One plane per cut against the cover's many slab patches (measured: 23 and 47).
    assert len(planes.cuts) < len(reeb.cuts)
    # The cover stops on branch-and-bound nodes, not on the clock: the same parts again
    # (it used to give 24 or 25 parts depending on the machine's load).
    again = decompose_solid(torus, epsilon_coacd=0.05, strategy="reeb")
    assert again.n_parts == reeb.n_parts
    np.testing.assert_array_equal(again.part_concavity, reeb.part_concavity)


def test_the_strategy_is_checked_and_reaches_the_cli(tmp_path, capsys):
    with pytest.raises(ParameterError, match="strategy 'cuts' is not valid"):
        decompose_solid(extruded(L_BLOCK), strategy="cuts")
    path = tmp_path / "l.stl"
    extruded(L_BLOCK).export(path)
    out = tmp_path / "r.json"
    assert main(["decompose", str(path), "--epsilon-abs", "0.8", "--strategy", "reeb",
                 "-o", str(out)]) == 0
    import json

    assert json.loads(out.read_text())["solver"]["strategy"] == "reeb"
    with pytest.raises(SystemExit) as refused:  # argparse names the choices
        main(["decompose", str(path), "--strategy", "cuts", "-o", str(out)])
    assert refused.value.code == 2 and "'planes', 'reeb'" in capsys.readouterr().err


def test_a_batch_refuses_a_bad_strategy_before_any_work(tmp_path):
    from convexdecomp.batch import run_batch

    out = tmp_path / "out"
    with pytest.raises(ParameterError, match="strategy 'cuts' is not valid"):
        run_batch([str(tmp_path)], str(out), options={"strategy": "cuts"})
    assert not out.exists()
