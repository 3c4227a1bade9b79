"""Cut refinement (on by default) and the perceptual mode."""

import json
from importlib.resources import files

import numpy as np
import pytest
import shapely
from conftest import assert_decomposition_valid
from hypothesis import HealthCheck, given, settings
from shapely.geometry import Polygon
from test_properties import star_polygons

from convexdecomp import decompose
from convexdecomp.cli import main
from convexdecomp.costs import boundary_concavity, concave_extremes
from convexdecomp.errors import ParameterError
from convexdecomp.metrics import depth_concavity
from convexdecomp.planar.cutting import split_polygon
from convexdecomp.planar.parts import of_polygon, to_polygons
from convexdecomp.planar.refine import refine_cuts
from convexdecomp.planar.shape import PlanarShape

CAMEL = str(files("convexdecomp") / "examples" / "camel-1.gif")
# A bar with a V notch in each long side, at x = 4.5.
NOTCHED_BAR = Polygon([(0, 0), (4, 0), (4.5, 0.5), (5, 0), (9, 0), (9, 2), (5, 2),
                       (4.5, 1.5), (4, 2), (0, 2)])


def _refine(polygon, cut, eps_abs):
    parts = split_polygon(polygon, cut, 9.0)
    shape = PlanarShape(polygon)
    depths = np.array([depth_concavity(p, 0.01)[0] for p in parts])
    return refine_cuts([of_polygon(p) for p in parts], depths, cut,
                       np.linalg.norm(cut[:, 1] - cut[:, 0], axis=1),
                       np.array([[1.0, 0.0]]), vertices=shape.vertices, edges=shape.edges,
                       eps_abs=eps_abs, spacing=0.01, limit=eps_abs, scale=9.0)


def test_a_cut_beside_two_notches_moves_to_join_them():
    out = _refine(NOTCHED_BAR, np.array([[[5.3, 0.0], [5.3, 2.0]]]), 0.6)
    assert out.moved == 1
    assert out.segments[0].tolist() == [[4.5, 0.5], [4.5, 1.5]]
    assert out.shift == pytest.approx(np.hypot(0.8, 0.5))
    assert sum(p.area for p in to_polygons(out.parts)) == pytest.approx(NOTCHED_BAR.area)
    assert max(out.depths) <= 0.6


def test_a_cut_stays_when_moving_it_would_leave_a_part_over_the_bound():
    # A third notch, 0.4 deep, right of the cut: with the bound at 0.3 the part beyond
    # the notch-to-notch cut would not hold, so the cut is not moved there.
    bar = Polygon([(0, 0), (4, 0), (4.5, 0.5), (5, 0), (6.8, 0), (7, 0.4), (7.2, 0),
                   (9, 0), (9, 2), (5, 2), (4.5, 1.5), (4, 2), (0, 2)])
    cut = np.array([[[5.3, 0.0], [5.3, 2.0]]])
    parts = split_polygon(bar, cut, 9.0)
    shape = PlanarShape(bar)
    depths = np.array([depth_concavity(p, 0.01)[0] for p in parts])
    for limit, moved in ((0.3, 0), (0.45, 1)):
        out = refine_cuts([of_polygon(p) for p in parts], depths, cut, np.array([2.0]),
                          np.array([[1.0, 0.0]]),
                          vertices=shape.vertices, edges=shape.edges, eps_abs=0.6,
                          spacing=0.01, limit=limit, scale=9.0)
        assert out.moved == moved
        assert out.tried >= 1
        if moved:
            assert max(out.depths) <= limit


def test_a_cut_another_cut_ends_on_stays():
    # The notch-to-notch move of the test above, with a second cut ending on the middle
    # of the first: moved, the first would leave the second ending in the open.
    cuts = np.array([[[5.3, 0.0], [5.3, 2.0]], [[5.3, 1.0], [9.0, 1.0]]])
    parts = split_polygon(NOTCHED_BAR, cuts, 9.0)
    shape = PlanarShape(NOTCHED_BAR)
    depths = np.array([depth_concavity(p, 0.01)[0] for p in parts])
    out = refine_cuts([of_polygon(p) for p in parts], depths, cuts, np.array([2.0, 3.7]),
                      np.array([[1.0, 0.0], [0.0, 1.0]]), vertices=shape.vertices,
                      edges=shape.edges, eps_abs=0.6, spacing=0.01, limit=0.6, scale=9.0)
    assert len(parts) == 3
    assert out.segments.tolist() == cuts.tolist()
    assert out.moved == 0


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(star_polygons())
def test_refined_parts_partition_the_polygon_and_keep_the_limit(polygon):
    raw = decompose(polygon, epsilon=0.05, refine=False)
    segments = np.array([c.segment for c in raw.cuts], dtype=float).reshape(-1, 2, 2)
    spacing = 0.005 * raw.R
    depths = np.array([depth_concavity(p, spacing)[0] for p in raw.parts])
    limit = max(raw.epsilon_abs, float(depths.max()))
    shape = PlanarShape(polygon)
    lengths = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
    out = refine_cuts([of_polygon(p) for p in raw.parts], depths, segments, lengths,
                      np.zeros((len(segments), 2)), vertices=shape.vertices,
                      edges=shape.edges, eps_abs=raw.epsilon_abs, spacing=spacing,
                      limit=limit, scale=raw.R)
    parts = to_polygons(out.parts)
    assert len(parts) == len(raw.parts)  # a local search: no part added or removed
    assert out.moved <= len(segments)
    union = shapely.union_all(parts)
    assert abs(sum(p.area for p in parts) - polygon.area) <= 1e-9 * polygon.area
    assert union.symmetric_difference(polygon).area <= 1e-9 * polygon.area
    for part, depth in zip(parts, out.depths, strict=True):
        measured = depth_concavity(part, spacing)[0]  # the independent measure
        assert measured == pytest.approx(depth, abs=1e-9 * raw.R)
        assert measured <= limit + 1e-9 * raw.R
    # each cut separates two parts: the points just either side of its middle
    for (p, q), length in zip(out.segments, out.lengths, strict=True):
        assert length == pytest.approx(np.hypot(*(q - p)))
        normal = np.array([p[1] - q[1], q[0] - p[0]]) / max(length, 1e-300)
        sides = [(p + q) / 2 + sign * 1e-6 * raw.R * normal for sign in (1, -1)]
        owners = [[i for i, part in enumerate(parts) if part.contains(shapely.Point(s))]
                  for s in sides]
        assert len(owners[0]) == len(owners[1]) == 1 and owners[0] != owners[1]


def test_concave_extremes_are_the_notch_corners():
    shape = PlanarShape(NOTCHED_BAR)
    found = shape.vertices[concave_extremes(shape.vertices, shape.edges, 0.3)]
    assert sorted(map(tuple, found.tolist())) == [(4.5, 0.5), (4.5, 1.5)]


def _mean_end_concavity(result):
    shape = PlanarShape(result.shape)
    k = boundary_concavity(shape.vertices, shape.edges, result.epsilon_abs)
    ends = np.array([c.segment for c in result.cuts]).reshape(-1, 2)
    d = np.linalg.norm(shape.vertices[None] - ends[:, None], axis=2)
    return float(np.where(d.min(axis=1) < 1e-6 * result.R, k[d.argmin(axis=1)], 0).mean())


def test_refinement_moves_camel_cuts_to_concave_ends_and_keeps_epsilon():
    raw = decompose(CAMEL, epsilon=0.06, refine=False)
    refined = decompose(CAMEL, epsilon=0.06)
    assert "cuts_refined" not in raw.solver
    assert refined.solver["cuts_refined"] >= 1
    assert refined.solver["refine_shift"] > 0
    assert len(refined.parts) == len(raw.parts)  # refinement neither adds nor removes
    assert _mean_end_concavity(refined) > _mean_end_concavity(raw)
    assert_decomposition_valid(refined)


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(star_polygons())
def test_perceptual_parts_partition_and_report_their_depth(polygon):
    strict = decompose(polygon, epsilon=0.05)
    joined = decompose(polygon, epsilon=0.05, parts="perceptual")
    assert_decomposition_valid(joined, depth_slack=np.inf)  # partition; depth may exceed
    assert len(joined.parts) <= len(strict.parts)
    spacing = 0.02 * joined.epsilon_abs
    measured = [depth_concavity(p, spacing)[0] / joined.R for p in joined.parts]
    np.testing.assert_allclose(joined.part_depth, measured, rtol=1e-9, atol=1e-12)


def _bent_tube() -> Polygon:
    angles = np.linspace(0, np.pi / 3, 30)
    outer = np.column_stack([np.cos(angles), np.sin(angles)]) * 10
    inner = np.column_stack([np.cos(angles), np.sin(angles)])[::-1] * 8
    return Polygon(np.vstack([outer, inner]))


def test_perceptual_mode_joins_a_bend_the_epsilon_mode_cuts():
    # A bent tube: no concave corner at either end of the cuts across it, and the union
    # only a little deeper than epsilon.
    strict = decompose(_bent_tube(), epsilon=0.05)
    joined = decompose(_bent_tube(), epsilon=0.05, parts="perceptual")
    assert len(strict.parts) > 1
    assert len(joined.parts) < len(strict.parts)
    assert joined.solver["perceptual_joins"] >= 1
    assert joined.max_depth > joined.epsilon  # honest: the joined part is deeper
    assert joined.max_depth <= 2 * joined.epsilon * 1.01  # and no more than the slack


def test_options_are_checked_and_reach_the_command_line(tmp_path, capsys):
    with pytest.raises(ParameterError, match="parts 'people' is not known"):
        decompose(NOTCHED_BAR, parts="people")
    bar, tube = tmp_path / "bar.wkt", tmp_path / "tube.wkt"
    bar.write_text(shapely.to_wkt(NOTCHED_BAR))
    tube.write_text(shapely.to_wkt(_bent_tube()))
    assert main(["decompose", str(bar), "-o", str(tmp_path / "raw.json"), "--epsilon",
                 "0.02", "--no-refine"]) == 0
    raw = json.loads((tmp_path / "raw.json").read_text())
    assert "cuts_refined" not in raw["solver"]
    capsys.readouterr()
    # Parts deeper than epsilon are what the perceptual mode is for: said, exit 0.
    assert main(["decompose", str(tube), "-o", str(tmp_path / "p.json"), "--epsilon",
                 "0.05", "--parts", "perceptual"]) == 0
    assert "perceptual parts: " in capsys.readouterr().out


def test_the_core_refuses_inconsistent_inputs_by_name():
    cut = np.array([[[5.3, 0.0], [5.3, 2.0]]])
    parts = split_polygon(NOTCHED_BAR, cut, 9.0)
    shape = PlanarShape(NOTCHED_BAR)
    args = dict(vertices=shape.vertices, edges=shape.edges, eps_abs=0.6, spacing=0.01,
                limit=0.6, scale=9.0)
    rings = [of_polygon(p) for p in parts]
    with pytest.raises(ValueError, match="depths: lengths differ"):
        refine_cuts(rings, np.zeros(3), cut, np.array([2.0]), np.array([[1.0, 0]]), **args)
    with pytest.raises(ValueError, match="directions: lengths differ"):
        refine_cuts(rings, np.zeros(2), cut, np.array([2.0]), np.zeros((2, 2)), **args)
