"""Start-up: ``import convexdecomp`` and the CLI load only what the command needs.

Each check runs a fresh interpreter and lists which heavy libraries (and which of the
package's engines) ended up in ``sys.modules``: a deterministic stand-in for start-up
time, which benchmarks/startup.py measures.
"""

import importlib
import json
import subprocess
import sys

import pytest

import convexdecomp

#: Never needed by a 2D command.
HEAVY_3D = ("trimesh", "igl", "cc3d", "dask", "distributed", "networkx", "matplotlib",
            "convexdecomp.cells", "convexdecomp.solid.api", "convexdecomp.robot.api",
            "scipy.ndimage")
#: Nor by ``import convexdecomp`` or the parser, which need no engine at all.
HEAVY = HEAVY_3D + ("numpy", "scipy", "PIL", "skimage", "highspy", "convexdecomp.planar",
                    "convexdecomp.api")
U_SHAPE = {"type": "Polygon", "coordinates": [[[0, 0], [3, 0], [3, 3], [2, 3], [2, 1],
                                               [1, 1], [1, 3], [0, 3], [0, 0]]]}


def loaded_after(code: str, *args: str) -> set[str]:
    """The modules of HEAVY that a fresh interpreter holds after running `code`."""
    report = (f"import atexit, json, sys; atexit.register(lambda: print(json.dumps(sorted("
              f"m for m in {HEAVY!r} if m in sys.modules))))\n")
    done = subprocess.run([sys.executable, "-c", report + code, *args],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return set(json.loads(done.stdout.splitlines()[-1]))


def test_import_loads_no_engine():
    assert loaded_after("import convexdecomp") == set()


def test_parsing_the_command_line_loads_no_engine():
    code = ("from convexdecomp.cli import build_parser\n"
            "build_parser().parse_args(['decompose', 'in.png', '-o', 'out.json'])")
    loaded = loaded_after(code)
    assert not loaded - {"numpy"}  # numpy (and shapely) are the parser's only libraries


def test_help_loads_no_engine():
    code = "import sys\nfrom convexdecomp.cli import main\nsys.exit(main())"
    assert not loaded_after(code, "--help") - {"numpy"}


@pytest.mark.parametrize("source", ["u.geojson", "example:fork-1.gif"])
def test_a_2d_decompose_loads_nothing_of_3d(tmp_path, source):
    (tmp_path / "u.geojson").write_text(json.dumps(U_SHAPE))
    code = (f"import os, sys\nos.chdir({str(tmp_path)!r})\n"
            "from convexdecomp.cli import main\nsys.exit(main())")
    loaded = loaded_after(code, "decompose", source, "-o", "out.json")
    assert (tmp_path / "out.json").exists()
    assert not loaded & set(HEAVY_3D)
    if not source.endswith(".gif"):
        assert "skimage" not in loaded and "PIL" not in loaded  # images only


def test_a_2d_api_call_loads_nothing_of_3d():
    code = ("from shapely.geometry import shape\nimport convexdecomp\n"
            f"result = convexdecomp.decompose(shape({U_SHAPE!r}))\n"
            "assert len(result.parts) == 3 and result.to_dict()['parts']")
    loaded = loaded_after(code)
    assert not loaded & set(HEAVY_3D + ("skimage", "PIL"))


def test_a_polygon_with_holes_loads_no_scipy():
    # its opening tree is a union-find of our own: scipy.cluster's took 0.6 s to import
    code = ("from shapely.geometry import box\nimport convexdecomp\n"
            "ring = box(0, 0, 4, 4).difference(box(1, 1, 3, 3))\n"
            "assert len(convexdecomp.decompose(ring, epsilon=0.05).parts) >= 4")
    assert "scipy" not in loaded_after(code)


def test_the_lazy_names_are_the_public_ones():
    for name in convexdecomp.__all__:
        assert getattr(convexdecomp, name) is not None
        assert name in dir(convexdecomp)
    assert convexdecomp.load_shape is convexdecomp.api.load_shape
    assert convexdecomp.SolidDecomposition is convexdecomp.solid.SolidDecomposition
    robot = importlib.import_module("convexdecomp.robot")
    for name in robot.__all__:  # the robot package's, on first use too
        assert getattr(robot, name) is getattr(importlib.import_module(".api", robot.__name__),
                                               name)
        assert name in dir(robot)
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        convexdecomp.nothing  # noqa: B018
