"""One entry point: decompose() picks the engine from the input, and the 2D and 3D
results answer to the same names."""

import json
from importlib.resources import files

import networkx as nx
import numpy as np
import pytest
from conftest import U_SHAPE, u_grid

from convexdecomp import Decomposition, ParameterError, SolidDecomposition, decompose

EXAMPLES = files("convexdecomp") / "examples"


def test_the_input_picks_the_engine():
    planar = decompose(U_SHAPE)
    cells = u_grid((16, 4, 12), base=4, arm=4)
    grid = decompose(cells, epsilon_abs=2.0)
    points = decompose(np.argwhere(cells).astype(float), epsilon_abs=2.0)
    assert isinstance(planar, Decomposition) and isinstance(grid, SolidDecomposition)
    assert isinstance(points, SolidDecomposition) and len(points.part_of) == cells.sum()
    assert len(planar.parts) == grid.n_parts == 3  # a U is three parts in 2D and in 3D
    assert grid.solver["directions"] == 33  # 3D's default, where 2D has 16
    assert planar.solver["base_directions"] == 16


def test_results_share_the_names_a_user_reaches_for(tmp_path):
    planar = decompose(U_SHAPE)
    solid = decompose(EXAMPLES / "fuze.obj", epsilon_coacd=0.05)
    for result in (planar, solid):
        assert len(result.parts) == len(result.hulls) == result.graph.number_of_nodes()
        assert isinstance(result.graph, nx.MultiGraph)
        assert result.graph.number_of_edges() == len(result.cuts)
        assert "peak_memory_mb" in result.solver
        assert json.loads(json.dumps(result.to_dict()))["parts"]
    # A 3D part is the ids of its cells; their centres lie in its hull.
    from convexdecomp.solid.measure import points_in_hulls
    for part, hull in zip(solid.parts, solid.hulls, strict=True):
        assert points_in_hulls(solid.points[part], [hull], tolerance=solid.cell_size).all()


def test_save_writes_by_suffix_and_keeps_what_exists(tmp_path):
    planar = decompose(U_SHAPE)
    solid = decompose(np.ones((5, 5, 5), bool))
    planar.save(tmp_path / "u.svg")
    solid.save(tmp_path / "cube.obj")
    assert (tmp_path / "u.svg").read_text().startswith("<svg")
    assert (tmp_path / "cube.obj").read_text().count("\no hull_") == 1
    for result, name in ((planar, "u.svg"), (solid, "cube.obj")):
        before = (tmp_path / name).read_bytes()
        with pytest.raises(ParameterError, match="already exists"):
            result.save(tmp_path / name)
        assert (tmp_path / name).read_bytes() == before
    planar.save(tmp_path / "u.svg", force=True, layers=("parts", "hulls"))


def test_options_of_the_other_engine_are_refused():
    with pytest.raises(ParameterError, match="max_hulls is for 3D inputs"):
        decompose(U_SHAPE, max_hulls=2)
    with pytest.raises(ParameterError, match="cost, invert are for 2D inputs"):
        decompose(np.ones((4, 4, 4), bool), invert=True, cost="minima")
