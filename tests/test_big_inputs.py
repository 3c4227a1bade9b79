"""Big and broken inputs: readers refuse bad files in one line, work follows epsilon (not
the input's resolution), and memory is checked before it is spent."""

import json
import struct
import tempfile
import zlib
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest
import shapely
import trimesh
from conftest import assert_decomposition_valid, u_grid
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from convexdecomp import decompose
from convexdecomp.cli import main
from convexdecomp.memory import MemoryBudgetError, parse_memory
from convexdecomp.planar.simplify import boundary_deviation
from convexdecomp.solid import decompose_solid
from convexdecomp.solid.lattice import pool_grid
from convexdecomp.solid.measure import points_in_hulls

EXAMPLES = files("convexdecomp") / "examples"


def run_cli(args, capsys) -> tuple[int, list[str]]:
    code = main([str(a) for a in args])
    return code, capsys.readouterr().err.strip().splitlines()


def assert_refused(code, err, *words):
    assert code == 2 and len(err) == 1, err
    assert err[0].startswith("convexdecomp: error: ")
    for word in words:
        assert word in err[0], err[0]


def png_header_only(path: Path, width: int, height: int) -> None:
    """A PNG that declares width x height pixels (a bomb's header) and holds no image."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr)
                     + chunk(b"IDAT", zlib.compress(b"")) + chunk(b"IEND", b""))


# --- readers: one line, exit 2, naming the problem -----------------------------------

def test_nan_polygon_and_nan_mesh_are_named(tmp_path, capsys):
    ring = [[0, 0], [1, 0], [float("nan"), 1], [0, 1], [0, 0]]
    (tmp_path / "nan.geojson").write_text(json.dumps({"type": "Polygon",
                                                      "coordinates": [ring]}))
    code, err = run_cli(["decompose", tmp_path / "nan.geojson", "-o", tmp_path / "a.json"],
                        capsys)
    assert_refused(code, err, "NaN or infinite", "point 2 is (nan, 1.0)")
    (tmp_path / "nan.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv inf 0 1\n"
                                      "f 1 2 3\nf 1 2 4\nf 2 3 4\nf 1 3 4\n")
    code, err = run_cli(["decompose", tmp_path / "nan.obj", "-o", tmp_path / "b.json"], capsys)
    assert_refused(code, err, "NaN or infinite", "point 3 is (inf, 0.0, 1.0)")
    np.savetxt(tmp_path / "nan.xyz", [[0, 0, 0], [1, 1, np.nan], [2, 0, 1]])
    code, err = run_cli(["decompose", tmp_path / "nan.xyz", "-o", tmp_path / "c.json"], capsys)
    assert_refused(code, err, "NaN or infinite", "point 1")
    assert not any(tmp_path.glob("?.json"))


def test_images_over_the_pixel_limit_are_refused_before_decoding(tmp_path, capsys):
    png_header_only(tmp_path / "huge.png", 20000, 12000)
    code, err = run_cli(["decompose", tmp_path / "huge.png", "-o", tmp_path / "a.json"], capsys)
    assert_refused(code, err, "20000 x 12000", "--max-pixels 240000000")
    # The flag moves the limit both ways; past it the (empty) file is read, and fails.
    fork = EXAMPLES / "fork-1.gif"
    code, err = run_cli(["decompose", fork, "--max-pixels", "1000", "-o", tmp_path / "b.json"],
                        capsys)
    assert_refused(code, err, "over the limit of 1,000")
    code, err = run_cli(["decompose", tmp_path / "huge.png", "--max-pixels", "240000000",
                         "--max-memory", "100G", "-o", tmp_path / "a.json"], capsys)
    assert_refused(code, err, "cannot read")


def real_files() -> dict[str, bytes]:
    """Small real files of every reader's format, to cut short and to garble."""
    box = trimesh.creation.box()
    grid = np.zeros((4, 4, 4), bool)
    grid[1:3] = True
    with tempfile.TemporaryDirectory() as folder:
        np.save(Path(folder) / "g.npy", grid)
        npy = (Path(folder) / "g.npy").read_bytes()
    return {
        ".gif": (EXAMPLES / "fork-1.gif").read_bytes(),
        ".geojson": (EXAMPLES / "glyph_B.geojson").read_bytes(),
        ".wkt": b"POLYGON ((0 0, 3 0, 3 3, 2 3, 2 1, 1 1, 1 3, 0 3, 0 0))",
        ".obj": box.export(file_type="obj").encode(),
        ".stl": box.export(file_type="stl"),
        ".ply": box.export(file_type="ply"),
        ".off": box.export(file_type="off").encode(),
        ".glb": box.export(file_type="glb"),
        ".npy": npy,
        ".xyz": b"".join(f"{x} {y} {z}\n".encode() for x, y, z in np.argwhere(grid)),
        ".png": b"\x89PNG\r\n\x1a\n" + bytes(range(64)),
    }


REAL = real_files()


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(suffix=st.sampled_from(sorted(REAL)), cut=st.floats(0, 1),
       garble=st.binary(max_size=64), mode=st.sampled_from(["truncate", "random", "splice"]))
def test_every_reader_refuses_broken_files_in_one_line(suffix, cut, garble, mode, capsys):
    data = REAL[suffix]
    if mode == "truncate":
        data = data[:int(cut * len(data))]
    elif mode == "random":
        data = garble
    else:  # a run of random bytes in the middle of a real file
        at = int(cut * len(data))
        data = data[:at] + garble + data[at + len(garble):]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"broken{suffix}"
        path.write_bytes(data)
        code = main(["decompose", str(path), "-o", str(Path(folder) / "out.json"),
                     "--timeout", "20"])
    err = capsys.readouterr().err.strip().splitlines()
    # A file still readable after the damage is decomposed (0, or 1 with its warning);
    # otherwise one line and exit 2. Never a traceback: main() would have raised.
    assert code in (0, 1, 2)
    if code == 2:
        assert len(err) == 1 and err[0].startswith("convexdecomp: error: "), err
    if code == 1:
        assert len(err) == 1 and "deeper than epsilon" in err[0], err


# --- the memory budget ---------------------------------------------------------------

def test_memory_budget_names_the_array_and_the_option(tmp_path, capsys):
    ring = trimesh.creation.annulus(r_min=0.5, r_max=1.0, height=0.5)  # not convex
    with pytest.raises(MemoryBudgetError, match="the voxel grid .*--max-memory"):
        decompose_solid(ring, max_memory="1M")
    code, err = run_cli(["decompose", EXAMPLES / "fork-1.gif", "--max-memory", "10k",
                         "-o", tmp_path / "a.json"], capsys)
    assert_refused(code, err, "reading image", "memory budget of 10.0 kB", "--max-memory")
    code, err = run_cli(["decompose", EXAMPLES / "fork-1.gif", "--max-memory", "lots",
                         "-o", tmp_path / "a.json"], capsys)
    assert_refused(code, err, "not a size")
    assert parse_memory("1.5G") == 1_500_000_000


def test_peak_memory_is_reported(tmp_path):
    result = decompose(EXAMPLES / "fork-1.gif")
    assert result.solver["peak_memory_mb"] > 10
    solid = decompose_solid(np.ones((4, 4, 4), bool))
    assert solid.solver["peak_memory_mb"] > 10
    assert json.loads(json.dumps(result.to_dict()))["solver"]["peak_memory_mb"] > 10


# --- work follows epsilon -------------------------------------------------------------

def star(n: int) -> Polygon:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = 1 + 0.3 * np.cos(5 * t)
    return Polygon(np.column_stack([r * np.cos(t), r * np.sin(t)]))


def test_detailed_polygon_is_simplified_within_a_fraction_of_epsilon():
    shape = star(200_000)
    result = decompose(shape)
    meta = result.metadata
    assert meta["input_vertices"] == 200_001 and meta["vertices"] < 1000
    assert 0 < meta["simplify_deviation"] <= meta["simplify_tolerance"]
    assert meta["simplify_tolerance"] == pytest.approx(0.01 * result.epsilon_abs, rel=1e-4)
    # The engine worked on the simplified copy; the parts are carried back onto the input.
    assert result.shape.symmetric_difference(shape).area <= 1e-12 * shape.area
    assert len(result.parts) == 4  # one per pair of lobes or so: a star of five lobes
    assert_decomposition_valid(result)
    exact = decompose(star(2000), simplify=0)
    assert exact.metadata["simplify_deviation"] == 0.0


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10**6), tolerance=st.floats(0.001, 0.05))
def test_boundary_deviation_is_the_hausdorff_distance(seed, tolerance):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 2 * np.pi, 300))
    r = 1 + 0.05 * rng.standard_normal(300).cumsum() / 10
    shape = shapely.make_valid(Polygon(np.column_stack([r * np.cos(t), r * np.sin(t)])))
    if shape.geom_type != "Polygon":
        return
    simple = shape.simplify(tolerance, preserve_topology=True)
    ours = boundary_deviation(shape, simple)
    # Not always within `tolerance`: GEOS may drop a ring's first vertex further out, which
    # is why the deviation is measured and reported rather than assumed.
    dense = shapely.hausdorff_distance(shape.boundary, simple.boundary, densify=0.002)
    assert dense <= ours * (1 + 1e-9) + 1e-12  # densified GEOS: a lower bound
    assert ours <= dense * 1.02 + 1e-9  # ... that a fine enough step reaches


def test_fine_grid_is_pooled_to_the_epsilon_lattice():
    cube = decompose_solid(np.ones((150, 150, 150), bool))
    assert cube.n_parts == 1 and cube.metadata["pool"] == 2  # eps / 3 = 2.6 cells
    assert cube.hulls[0].volume == pytest.approx(150.0**3)
    fine = u_grid((96, 24, 72), base=24, arm=24)  # the coarse U of 4 x 1 x 3, 24 cells a unit
    result = decompose_solid(fine, epsilon_abs=16.0)
    assert result.metadata["pool"] == 5 and result.cell_size == 5.0
    assert result.n_parts == 3 and result.max_concavity * result.R <= 16.0
    labels = result.label_grid()
    assert labels.shape == pool_grid(fine, 5).shape
    assert labels[0, 0, -1] != labels[-1, 0, -1]  # the two arms, apart
    corners = np.argwhere(fine).astype(float)[::97] + 0.5
    assert points_in_hulls(corners, result.hulls, tolerance=1e-9).all()


def test_dense_point_set_is_put_on_the_epsilon_lattice():
    rng = np.random.default_rng(0)
    points = rng.normal(size=(200_000, 3))
    points *= (rng.random((len(points), 1)) ** (1 / 3)) / np.linalg.norm(points, axis=1)[:, None]
    result = decompose_solid(points)
    assert result.n_parts == 1 and len(result.part_of) == len(points)
    spacing = result.metadata["spacing"]
    assert 0.01 < spacing < 0.02  # 200,000 points in a unit ball
    assert result.cell_size == pytest.approx(max(result.epsilon_abs / 3, 3 * spacing))
    assert result.metadata["cells"] < len(points) / 4
    assert points_in_hulls(points[::50], result.hulls, tolerance=1e-9).all()
