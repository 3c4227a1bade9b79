"""3D solids, n-D grids and point sets: the cell-graph engine end to end (issue 3)."""

import json

import numpy as np
import pytest
import trimesh
from conftest import DATA, u_grid
from scipy.spatial import cKDTree
from shapely.geometry import Polygon

from convexdecomp import decompose, decompose_solid, load_shape
from convexdecomp.agreement import rand_index
from convexdecomp.cli import main
from convexdecomp.errors import InputError, ParameterError
from convexdecomp.solid.measure import collision_hausdorff, points_in_hulls
from convexdecomp.trimesh import decompose as trimesh_decompose

#: The small meshes of the repository; all 20 of the data set are benchmarks/meshes.py's.
MESHES = [DATA / "meshes" / name for name in ("angle_block.STL", "plate_holes.STL",
                                              "rabbit.obj", "wallhole.obj")]


def extruded(outline, depth=2.0):
    """A watertight prism: the polygon `outline` (x, z) extruded along y."""
    prism = trimesh.creation.extrude_polygon(Polygon(outline), depth)
    # extrude_polygon extrudes along z; turn it so the outline lies in x-z.
    prism.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    return prism


L_BLOCK = [(0, 0), (10, 0), (10, 3), (3, 3), (3, 10), (0, 10)]
U_BLOCK = [(0, 0), (12, 0), (12, 10), (9, 10), (9, 3), (3, 3), (3, 10), (0, 10)]


def surface_points(mesh, count=3000):
    points, _ = trimesh.sample.sample_surface(mesh, count, seed=1)
    return np.concatenate([points, mesh.vertices])


def hull_centres(result):
    return np.array([h.centroid for h in result.hulls])


def test_a_box_is_one_hull():
    result = decompose_solid(trimesh.creation.box((3.0, 2.0, 1.0)), epsilon_coacd=0.05)
    assert result.n_parts == 1 and len(result.cuts) == 0
    hull = result.hulls[0]
    assert hull.is_watertight and hull.is_convex
    assert hull.volume == pytest.approx(6.0, rel=1e-6)  # the box's own vertices


def test_l_block_is_two_hulls_cut_at_the_corner():
    mesh = extruded(L_BLOCK)
    result = decompose_solid(mesh, epsilon_abs=0.8)
    assert result.n_parts == 2
    assert result.max_concavity * result.R <= 0.8
    # One hull holds the foot (x > 3 at the bottom), the other the upright (z > 3).
    centres = hull_centres(result)
    foot = np.argmax(centres[:, 0])
    upright = 1 - foot
    assert centres[foot, 0] > 4 and centres[foot, 2] < 3
    assert centres[upright, 2] > 4 and centres[upright, 0] < 3
    assert points_in_hulls(surface_points(mesh), result.hulls, tolerance=1e-6).all()


def test_u_block_is_three_hulls_arms_and_base():
    mesh = extruded(U_BLOCK)
    result = decompose_solid(mesh, epsilon_abs=0.8)
    assert result.n_parts == 3
    centres = hull_centres(result)
    order = np.argsort(centres[:, 0])
    left, middle, right = centres[order]
    assert left[0] < 3 and right[0] > 9 and 3 < middle[0] < 9
    assert left[2] > 3 and right[2] > 3 and middle[2] < 3  # arms up, base below
    assert points_in_hulls(surface_points(mesh), result.hulls, tolerance=1e-6).all()
    data = result.to_dict()
    assert {"epsilon", "epsilon_abs", "R", "parts", "cuts", "graph", "solver",
            "hulls"} <= set(data)
    assert len(data["hulls"]) == 3 and len(data["graph"]["edges"]) >= 2
    for hull in data["hulls"]:
        assert np.asarray(hull["faces"]).max() < len(hull["vertices"])
        assert hull["volume"] > 0 and hull["concavity"] <= result.epsilon + 1e-9


def test_hull_count_falls_as_epsilon_grows():
    # The wallhole got 5, 5, 7 hulls at --epsilon-coacd 0.05, 0.08, 0.12 when its lattice
    # followed epsilon (a coarser one saw the wall's hole otherwise). On its shape's
    # lattice a larger epsilon prunes the same cuts.
    mesh = trimesh.load(DATA / "meshes" / "wallhole.obj", force="mesh")
    results = [decompose_solid(mesh, epsilon_coacd=e) for e in (0.08, 0.12)]
    counts = [len(r.hulls) for r in results]
    assert counts == sorted(counts, reverse=True), counts
    assert len({r.metadata["cell_size"] for r in results}) == 1
    assert all(r.max_concavity <= r.epsilon * (1 + 1e-9) for r in results)


def test_torus_needs_at_least_three_hulls_each_within_epsilon():
    mesh = trimesh.creation.torus(major_radius=2.0, minor_radius=0.6)
    result = decompose_solid(mesh, epsilon_coacd=0.05)
    assert result.metadata["inside_test"].startswith("watertight")
    assert result.n_parts >= 3
    assert (result.part_concavity <= result.epsilon + 1e-9).all()
    assert points_in_hulls(surface_points(mesh), result.hulls, tolerance=1e-6).all()
    score = collision_hausdorff(mesh, list(result.hulls), samples=4000)
    assert score["uncovered"] < 1e-6
    assert score["protrusion"] <= 0.05 + 0.03  # epsilon plus about a cell


def test_four_dimensional_union_of_two_boxes_is_two_parts():
    grid = np.zeros((16, 16, 4, 4), bool)
    grid[:, :4] = True  # a bar along axis 0
    grid[:4, :] = True  # and one along axis 1: an L in 4D
    result = decompose_solid(grid, epsilon_abs=2.0, directions=20)
    assert result.dim == 4 and result.n_parts == 2
    labels = result.label_grid()
    assert len(np.unique(labels[12:, :4])) == 1 and len(np.unique(labels[:4, 12:])) == 1
    assert labels[14, 1, 1, 1] != labels[1, 14, 1, 1]


def u_solid():
    return u_grid((24, 6, 18), base=6, arm=6)


def test_grid_and_point_set_hulls_export_like_mesh_hulls(tmp_path):
    from convexdecomp.solid.exports import write_solid_output

    grid = decompose_solid(u_solid(), epsilon_abs=4.0)
    points = decompose_solid(np.argwhere(u_solid()).astype(float), epsilon_abs=4.0)
    for name, result in (("grid", grid), ("points", points)):
        assert all(h.is_watertight and h.is_convex for h in result.hulls)
        written = write_solid_output(result, tmp_path / f"{name}.urdf")
        assert len([p for p in written if p.name.startswith("hull_")]) == result.n_parts
    cells = grid.points[grid.part_cells[0]]
    assert points_in_hulls(cells, grid.hulls[:1], tolerance=1e-9).all()


def test_point_set_sampled_from_the_u_block_gets_the_solid_parts():
    # Arms thinner than the base, so the cheapest cuts of the paper's cover (the arms'
    # roots) are unique.
    grid = u_grid((24, 6, 20), base=8, arm=4)
    solid = decompose_solid(grid, epsilon_abs=3.0, strategy="reeb")
    rng = np.random.default_rng(3)
    cells = np.argwhere(grid).astype(float)
    points = np.concatenate([cells + rng.uniform(0.05, 0.95, cells.shape) for _ in range(2)])
    sampled = decompose_solid(points, epsilon_abs=3.0, strategy="reeb")
    assert solid.n_parts == 3 and sampled.n_parts == 3, (solid, sampled)
    # Each point's part, against the part of the cell it was drawn in.
    cell_part = solid.label_grid()[tuple(np.floor(points).astype(int).T)] - 1
    assert rand_index(cell_part, sampled.part_of, np.ones(len(points))) > 0.9  # cut within ~2 cells


def test_same_input_same_result():
    mesh = extruded(U_BLOCK)
    a = decompose_solid(mesh, epsilon_abs=0.8)
    b = decompose_solid(mesh.copy(), epsilon_abs=0.8)
    assert np.array_equal(a.part_of, b.part_of)
    for ha, hb in zip(a.hulls, b.hulls, strict=True):
        assert np.array_equal(ha.vertices, hb.vertices)


def test_trimesh_drop_in_gives_convex_watertight_hulls_covering_the_surface():
    mesh = extruded(U_BLOCK)
    hulls = trimesh_decompose(mesh, threshold=0.05, maxNumVerticesPerCH=16)
    assert len(hulls) == decompose_solid(mesh, epsilon_coacd=0.05).n_parts >= 3
    assert all(h.is_watertight and h.is_convex and len(h.vertices) <= 16 for h in hulls)
    assert points_in_hulls(surface_points(mesh), hulls, tolerance=1e-6).all()


def test_max_hulls_joins_parts_and_reports_the_concavity_it_costs():
    mesh = extruded(U_BLOCK)
    free = decompose_solid(mesh, epsilon_abs=0.8)
    capped = decompose_solid(mesh, epsilon_abs=0.8, max_hulls=2)
    assert free.n_parts == 3 and capped.n_parts == 2
    assert capped.max_concavity > free.max_concavity  # an arm joined to the base


def test_bad_inputs_say_what_is_wrong(tmp_path):
    with pytest.raises(ParameterError, match="one of epsilon"):
        decompose_solid(u_solid(), epsilon=0.1, epsilon_coacd=0.05)
    with pytest.raises(ParameterError, match="resolution"):
        decompose_solid(trimesh.creation.box(), resolution=3)
    with pytest.raises(InputError, match="no True cells"):
        decompose_solid(np.zeros((4, 4, 4), bool))
    with pytest.raises(InputError, match="no extent"):
        decompose_solid(np.zeros((5, 3)))
    mesh_path = tmp_path / "box.stl"
    trimesh.creation.box().export(mesh_path)
    assert decompose(mesh_path).n_parts == 1  # the one entry point takes 3D too
    with pytest.raises(InputError, match="decompose_solid"):
        load_shape(mesh_path)  # the 2D reader says where 3D goes
    broken = tmp_path / "broken.stl"
    broken.write_bytes(b"solid nothing\nendsolid nothing\n")
    with pytest.raises(InputError):
        decompose_solid(broken)


def test_cli_writes_one_object_per_hull_and_the_json_contract(tmp_path, capsys):
    mesh_path = tmp_path / "u.stl"
    extruded(U_BLOCK).export(mesh_path)
    obj, js, folder = tmp_path / "hulls.obj", tmp_path / "r.json", tmp_path / "hulls"
    status = main(["decompose", str(mesh_path), "--epsilon-abs", "0.8", "-o", str(obj),
                   "-o", str(js), "-o", f"{folder}/"])
    assert status == 0
    count = int(capsys.readouterr().out.split(": ")[1].split(" hulls")[0])
    assert count >= 3  # arms and base at least
    text = obj.read_text()
    assert text.count("\no hull_") == count
    data = json.loads(js.read_text())
    assert len(data["hulls"]) == count and data["metadata"]["inside_test"].startswith("water")
    assert all(h["concavity"] <= data["epsilon"] + 1e-9 for h in data["hulls"])
    assert sorted(p.name for p in folder.iterdir()) == [f"hull_{i}.obj" for i in range(count)]
    again = main(["decompose", str(mesh_path), "--epsilon-abs", "0.8", "-o", str(obj)])
    assert again == 2 and "--force" in capsys.readouterr().err
    bad = main(["decompose", str(mesh_path), "-o", str(tmp_path / "x.svg")])
    assert bad == 2 and "3D format" in capsys.readouterr().err
    late = main(["decompose", str(mesh_path), "--timeout", "1e-6", "-o", str(tmp_path / "t.obj")])
    assert late == 2 and "timeout" in capsys.readouterr().err
    assert not (tmp_path / "t.obj").exists()


@pytest.mark.parametrize("path", MESHES, ids=lambda p: p.name)
def test_small_meshes_run(path):
    mesh = trimesh.load(path, force="mesh")
    result = decompose_solid(path, epsilon_coacd=0.2, resolution=40)
    assert result.n_parts >= 1
    assert all(len(h.faces) for h in result.hulls)
    samples, _ = trimesh.sample.sample_surface(mesh, 500, seed=0)
    # Every surface sample is inside some hull or within a cell of one (a mesh within
    # epsilon of its own hull has no cells: rounding then).
    tolerance = max(result.cell_size, 1e-9 * float(np.ptp(mesh.vertices, axis=0).max()))
    inside = points_in_hulls(samples, result.hulls, tolerance=tolerance)
    assert inside.mean() > 0.99


def test_open_mesh_is_filled_by_the_winding_number():
    from convexdecomp.solid.voxels import voxelize

    box = trimesh.creation.box((4.0, 2.0, 2.0))
    closed = voxelize(box, 0.25)
    lid = np.argmax(box.face_normals[:, 2])  # take one triangle of the top face away
    open_box = trimesh.Trimesh(box.vertices, np.delete(box.faces, lid, axis=0))
    flipped = open_box.copy()
    flipped.faces = flipped.faces[:, ::-1]  # inside-out counts as well
    for mesh in (open_box, flipped):
        grid = voxelize(mesh, 0.25)
        assert grid.inside_test == "not watertight: generalised winding number"
        kept = (grid.mask & closed.mask).sum() / closed.mask.sum()  # less at the hole
        extra = (grid.mask & ~closed.mask).sum() / closed.mask.sum()  # surface samples
        assert kept > 0.9 and extra < 0.02, (kept, extra)
    assert closed.inside_test.startswith("watertight")
    # Two closed boxes overlapping: parity would leave the overlap empty (two crossings).
    pieces = trimesh.util.concatenate([box, box.copy().apply_translation((1.0, 0, 0))])
    union = voxelize(trimesh.creation.box((5.0, 2.0, 2.0)).apply_translation((0.5, 0, 0)),
                     0.25)
    both = voxelize(pieces, 0.25)
    assert both.inside_test == "watertight pieces: generalised winding number"
    assert both.mask.shape == union.mask.shape
    assert (both.mask & union.mask).sum() / union.mask.sum() > 0.99


def test_an_epsilon_finer_than_the_lattice_says_so(tmp_path, capsys):
    from convexdecomp.cli import main

    fine = decompose_solid(np.ones((6, 6, 6), bool), epsilon_abs=0.5)  # half a cell
    assert "0.5 cells of concavity" in fine.metadata["warning"]
    assert "warning" not in decompose_solid(np.ones((6, 6, 6), bool), epsilon_abs=3.0).metadata
    np.save(tmp_path / "cube.npy", np.ones((6, 6, 6), bool))
    assert main(["decompose", str(tmp_path / "cube.npy"), "--epsilon-abs", "0.5", "-o",
                 str(tmp_path / "cube.json")]) == 0
    assert "convexdecomp: warning: epsilon leaves 0.5 cells" in capsys.readouterr().err


class _Terminal:
    """A stream that says it is a terminal (or not), keeping what is written."""

    def __init__(self, tty: bool):
        self.tty, self.text = tty, ""

    def isatty(self) -> bool:
        return self.tty

    def write(self, text: str) -> int:
        self.text += text
        return len(text)

    def flush(self) -> None:
        pass


@pytest.mark.parametrize("tty, quiet", [(True, False), (True, True), (False, False)])
def test_progress_line_only_on_a_terminal_and_not_with_quiet(tmp_path, monkeypatch, capsys,
                                                              tty, quiet):
    mesh_path = tmp_path / "u.stl"
    extruded(U_BLOCK).export(mesh_path)
    stream = _Terminal(tty)
    monkeypatch.setattr("sys.stderr", stream)
    status = main(["decompose", str(mesh_path), "--epsilon-abs", "0.8", "-o",
                   str(tmp_path / "h.obj")] + ["--quiet"] * quiet)
    assert status == 0 and "hulls" in capsys.readouterr().out
    if not tty or quiet:
        assert stream.text == ""
        return
    # One line rewritten in place: carriage returns, no newline, cleared at the end.
    assert "\n" not in stream.text and stream.text.endswith("\r\x1b[K")
    first = stream.text.split("\r")[1]
    assert first.startswith("u.stl: 0 parts done, 1 to go, worst concavity left ")
    assert float(first.split("left ")[1].split(" R")[0]) > 0


def test_progress_reports_every_piece_and_ends_with_all_parts_done():
    seen = []
    result = decompose_solid(extruded(U_BLOCK), epsilon_abs=0.8, progress=seen.append)
    cutting = [u for u in seen if u.stage == "cutting"]
    assert cutting[0].parts == 0 and cutting[0].worst > result.epsilon
    assert [u.parts for u in cutting] == sorted(u.parts for u in cutting)
    last = cutting[-1]
    assert last.pending == 0 and last.worst <= result.epsilon + 1e-9
    assert seen[-1].stage == "hulls" and seen[-1].parts >= result.n_parts


def test_same_hulls_with_the_cores_busy():
    # No wall-clock limit decides a 3D result (the cover stops on nodes): with two busy
    # processes on the cores, the hulls are the same, byte for byte.
    import subprocess
    import sys

    def hull_bytes() -> bytes:
        result = decompose_solid(extruded(U_BLOCK), epsilon_abs=0.6)
        return b"".join(h.vertices.tobytes() + h.faces.tobytes() for h in result.hulls)

    quiet = hull_bytes()
    spin = [sys.executable, "-c", "import time\nend = time.time() + 60\n"
            "while time.time() < end: pass"]
    busy = [subprocess.Popen(spin) for _ in range(2)]
    try:
        loaded = hull_bytes()
    finally:
        for process in busy:
            process.kill()
            process.wait()
    assert loaded == quiet and len(quiet) > 0
    # The plane tries run on worker threads; on the calling thread alone, the same.
    from convexdecomp import threads

    count = threads.THREADS
    threads.THREADS = 1
    try:
        assert hull_bytes() == quiet
    finally:
        threads.THREADS = count


def hollow_box(outer=10.0, wall=1.0):
    """A closed box with a closed box-shaped cavity inside (two shells, the inner one
    facing in)."""
    inside = trimesh.creation.box((outer - 2 * wall,) * 3)
    inside.invert()
    return trimesh.util.concatenate([trimesh.creation.box((outer,) * 3), inside])


def test_collision_fit_covers_the_solid_and_no_hull_sticks_out():
    # fit="solid" (meshes' default): the hull of a closed hollow box is the box, which
    # sticks out of the solid nowhere; each hull of the U sticks out by epsilon at most.
    box = hollow_box()
    result = decompose_solid(box, epsilon_abs=1.0)
    assert result.metadata["fit"] == "solid" and result.n_parts == 1
    rng = np.random.default_rng(0)
    wall = rng.uniform(-5, 5, (4000, 3))
    wall = wall[np.abs(wall).max(axis=1) > 4]  # points of the solid, not of the cavity
    assert points_in_hulls(wall, result.hulls, tolerance=1e-9).all()
    for mesh, eps in ((box, 1.0), (extruded(U_BLOCK), 0.8)):
        result = decompose_solid(mesh, epsilon_abs=eps)
        scale = 2 / np.ptp(mesh.vertices, axis=0).max()  # the judge's units
        score = collision_hausdorff(mesh, list(result.hulls), samples=20_000)
        assert score["protrusion"] <= eps * scale and score["uncovered"] <= 1e-6
        assert result.max_concavity * result.R <= eps + 1e-9


def test_part_fit_holds_every_hull_to_its_own_part():
    # fit="part" (the paper's; grids' and point sets' default): the hollow box's hull
    # would hold its cavity, 4 from the walls; cut into walls, each hull within epsilon
    # (and a cell of sampling) of its own part's cells, not merely of the solid.
    box = hollow_box()
    result = decompose_solid(box, epsilon_abs=1.0, fit="part")
    assert result.metadata["fit"] == "part" and result.n_parts > 1
    for i, hull in enumerate(result.hulls):
        cells = result.points[result.part_of == i]
        samples, _ = trimesh.sample.sample_surface(hull, 3000, seed=0)
        assert cKDTree(cells).query(samples)[0].max() <= 1.0 + result.cell_size
    grid = np.zeros((12, 4, 12), bool)
    grid[:, :, :4] = True
    grid[:4, :, 4:] = True
    assert decompose_solid(grid, epsilon_abs=2.0).metadata["fit"] == "part"
    with pytest.raises(ParameterError, match="fit 'air' is not valid"):
        decompose_solid(grid, epsilon_abs=2.0, fit="air")


def test_cli_fit_flag_picks_the_measure(tmp_path, capsys):
    path = tmp_path / "hollow.stl"
    hollow_box().export(path)
    counts = {}
    for fit in ("solid", "part"):
        out = tmp_path / f"{fit}.json"
        assert main(["decompose", str(path), "--epsilon-abs", "1", "--fit", fit,
                     "-o", str(out)]) == 0
        data = json.loads(out.read_text())
        assert data["metadata"]["fit"] == fit
        counts[fit] = len(data["hulls"])
    assert counts["solid"] == 1 < counts["part"]


@pytest.mark.parametrize("cell", [0.05, 0.11])
def test_coarse_to_fine_winding_fill_equals_every_centre(cell):
    # Blocks far from the surface take their corners' side: on open meshes (a lidless box,
    # a sphere with a cap cut away, the bunny scan's holes) that must be the very cells
    # the winding number at every centre gives, the surface cells aside.
    from convexdecomp.solid.voxels import _winding_fill, surface_samples, winding_magnitude

    box = trimesh.creation.box((2.0, 1.6, 1.2))
    lidless = trimesh.Trimesh(box.vertices, box.faces[box.face_normals[:, 2] < 0.9])
    sphere = trimesh.creation.icosphere(3)
    capped = trimesh.Trimesh(sphere.vertices, sphere.faces[
        sphere.triangles_center[:, 0] < 0.6])
    for mesh in (lidless, capped):
        origin = mesh.bounds[0] - cell
        shape = tuple((np.ceil((mesh.bounds[1] - origin) / cell) + 1).astype(int))
        cells = np.floor((surface_samples(mesh, cell / 2) - origin) / cell).astype(int)
        surface = np.zeros(shape, dtype=bool)
        surface[tuple(np.clip(cells, 0, np.array(shape) - 1).T)] = True
        grid = np.stack(np.meshgrid(*[origin[k] + (np.arange(n) + 0.5) * cell
                                      for k, n in enumerate(shape)], indexing="ij"), -1)
        every = (winding_magnitude(mesh, grid.reshape(-1, 3)) > 0.5).reshape(shape)
        fill = _winding_fill(mesh, origin, cell, shape, surface)
        assert (every[~surface] != fill[~surface]).sum() == 0
        assert every[~surface].sum() > 100 and (~every[~surface]).sum() > 100


def test_open_mesh_solid_ends_where_the_winding_number_is_one_half():
    # A box without its lid: across the opening the solid ends where the winding number
    # is 1/2 (here the lid's plane), far from any surface sample. The collision-aware
    # checks must count a point just below it as in the solid and one above as the
    # judge does (as far as the rim), or a hull across a hole is charged the hole's
    # radius wherever it lies (and so is never mended) or strays unseen.
    from convexdecomp.cells.graph import CellGraph
    from convexdecomp.solid.api import _solid_distance
    from convexdecomp.solid.hulls import cell_lookup
    from convexdecomp.solid.measure import winding_number
    from convexdecomp.solid.voxels import voxelize

    box = trimesh.creation.box((2.0, 2.0, 2.0))
    mesh = trimesh.Trimesh(box.vertices, box.faces[box.face_normals[:, 2] < 0.9])
    h = 0.1
    grid = voxelize(mesh, h)
    graph = CellGraph.from_mask(grid.mask, h, grid.origin)
    sample_cell = cell_lookup(graph.grid_index, grid.mask.shape, grid.origin, h,
                              grid.samples)
    solid = _solid_distance(graph, grid.samples, sample_cell, mesh)
    assert solid.open
    z = np.linspace(-0.5, 1.2, 171)
    axis = np.column_stack([np.full_like(z, 0.013), np.full_like(z, -0.007), z])
    w = winding_number(mesh, axis)
    distance = solid.query(axis)[0]
    assert (w < 0.5).any() and (w > 0.6).any()
    assert (distance[w > 0.5 + 2 * solid.WINDING_MARGIN] == 0).all()
    assert (distance[w < 0.5] >= 0.9).all()  # the judge: about 1, to the walls
    # A closed box keeps the cell test alone.
    closed = voxelize(box, h)
    graph = CellGraph.from_mask(closed.mask, h, closed.origin)
    sample_cell = cell_lookup(graph.grid_index, closed.mask.shape, closed.origin, h,
                              closed.samples)
    assert not _solid_distance(graph, closed.samples, sample_cell).open
