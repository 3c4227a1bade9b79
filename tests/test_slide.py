"""The compiled chain-walk steps (cpp/slide.cpp): joining two parts across their cut, and
sliding a cut into the next part, judged by shapely."""

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Point

from convexdecomp import _core
from convexdecomp.metrics import EXACT_HULL_VERTICES, depth_concavity
from convexdecomp.planar.cutting import split_polygon
from convexdecomp.planar.merging import SLIDE_EVALS, SLIDE_TOLERANCE


def _ring(polygon):
    return shapely.get_coordinates(polygon.exterior)


def _radial_parts(angles, inner=0.5, outer=1.0, sides=64):
    """A ring cut along radii at `angles`: its parts, and the cuts (K, 2, 2)."""
    ring = Point(0, 0).buffer(outer, sides).difference(Point(0, 0).buffer(inner, sides))
    rays = np.column_stack([np.cos(angles), np.sin(angles)])
    cuts = np.stack([0.99 * inner * rays, 1.01 * outer * rays], axis=1)
    parts = split_polygon(ring, cuts, outer)
    # the cuts as the parts hold them: between the points where a ray meets the rings
    exact = []
    for ray in rays:
        line = shapely.LineString([0.99 * inner * ray, 1.01 * outer * ray])
        exact.append(shapely.get_coordinates(line.intersection(ring)))
    return ring, parts, np.array(exact)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(0.1, 1.5), min_size=2, max_size=5),
       st.floats(0, 2 * np.pi, allow_subnormal=False), st.integers(24, 96))
def test_joined_rings_are_the_union_of_two_neighbours(gaps, start, sides):
    _, parts, _ = _radial_parts(start + np.cumsum([0.0, *gaps]), sides=sides)
    for a in parts:
        for b in parts:
            if a is b:
                continue
            joined = _core.join_rings(_ring(a), _ring(b), 0.01, EXACT_HULL_VERTICES)
            union = shapely.union(a, b)
            if joined is None:  # neighbours share an edge; parts that do not, none
                assert union.geom_type != "Polygon" or shapely.get_num_interior_rings(union)
                continue
            polygon = shapely.Polygon(joined[0])
            # measured as GEOS's union is measured, to the bit
            assert joined[1] == depth_concavity(union, 0.01)[0]
            assert polygon.is_valid and polygon.exterior.is_ccw
            assert abs(polygon.area - union.area) <= 1e-12 * union.area + 1e-15
            assert shapely.symmetric_difference(polygon, union).area <= 1e-9 * union.area


def test_rings_without_a_shared_edge_do_not_join():
    a = _ring(shapely.box(0, 0, 1, 1))
    b = _ring(shapely.box(2, 0, 3, 1))
    corner = _ring(shapely.box(1, 1, 2, 2))  # touches a at one vertex only
    assert _core.join_rings(a, b, 0.01, EXACT_HULL_VERTICES) is None
    assert _core.join_rings(a, corner, 0.01, EXACT_HULL_VERTICES) is None
    with pytest.raises(ValueError, match="closed rings"):
        _core.join_rings(a[:2], b, 0.01, EXACT_HULL_VERTICES)


def test_a_cut_split_where_another_ends_on_it_joins_along_both_pieces():
    # (1, 0.5) is a vertex of both boxes: the shared side is two edges
    left = np.array([(0, 0), (1, 0), (1, 0.5), (1, 1), (0, 1), (0, 0)], dtype=float)
    right = np.array([(1, 0), (2, 0), (2, 1), (1, 1), (1, 0.5), (1, 0)], dtype=float)
    ring, depth = _core.join_rings(left, right[::-1].copy(), 0.01, EXACT_HULL_VERTICES)
    joined = shapely.Polygon(ring)
    assert joined.equals(shapely.box(0, 0, 2, 1)) and joined.exterior.is_ccw
    assert [1.0, 0.5] not in ring.tolist() and depth == 0.0


@settings(max_examples=40, deadline=None)
@given(st.floats(0.2, 0.8), st.floats(0.6, 1.4), st.floats(0.05, 0.3))
def test_a_slid_cut_keeps_the_parts_and_the_limit(first, second, limit):
    # Four quarters of a ring; the cut between the first two slides into the second
    # towards its cut to the third.
    angles = np.array([0.0, first, first + second, np.pi])
    ring, parts, cuts = _radial_parts(angles)
    spacing = 0.005
    mids = cuts.mean(axis=1)
    owner = [[int(np.argmin([p.distance(shapely.Point(m + d)) for p in parts]))
              for d in (1e-4 * np.array([-m[1], m[0]]), -1e-4 * np.array([-m[1], m[0]]))]
             for m in mids]
    behind, part = parts[owner[1][1]], parts[owner[1][0]]
    assert {owner[1][0], owner[1][1]} & {owner[2][0], owner[2][1]} == {owner[1][0]}
    union_depth = depth_concavity(shapely.union(behind, part), spacing)[0]
    slid = _core.slide_cut(_ring(behind), _ring(part), cuts[1], cuts[2], union_depth, limit,
                           1e-9, spacing, EXACT_HULL_VERTICES, SLIDE_TOLERANCE, SLIDE_EVALS)
    own = depth_concavity(behind, spacing)[0]
    if union_depth <= limit or own > limit:
        return  # nothing to slide: the union holds, or behind does not
    if slid is None:
        return  # the rest would not hold (checked below when it does)
    chord, grown, grown_depth, rest, rest_depth = slid
    grown, rest = shapely.Polygon(grown), shapely.Polygon(rest)
    assert grown.is_valid and rest.is_valid
    assert grown.exterior.is_ccw and rest.exterior.is_ccw
    # the two parts are the two it was given, the cut moved between them
    both = shapely.union(behind, part)
    assert abs(grown.area + rest.area - both.area) <= 1e-9 * both.area
    assert shapely.symmetric_difference(shapely.union(grown, rest), both).area <= 1e-9
    assert grown.area > behind.area
    assert np.all(shapely.distance(part.exterior, shapely.points(chord)) < 1e-9)
    # both within the limit, by the very measure every part is held to
    assert grown_depth <= limit and rest_depth <= limit
    assert abs(depth_concavity(grown, spacing)[0] - grown_depth) <= spacing
    assert rest_depth == depth_concavity(rest, spacing)[0]


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(0.2, 1.2), min_size=3, max_size=7),
       st.floats(0, 2 * np.pi, allow_subnormal=False), st.floats(0.02, 0.4))
def test_merged_parts_partition_the_ring_and_each_join_keeps_the_limit(gaps, start, limit):
    # (No subnormal start: a ray at 5e-324 rad passes the ring's vertices at (0.5, 0) and
    # (1, 0) by less than the smallest double, where the exact predicates' error bounds
    # no longer hold, and the split of the ring lost a face.)
    from convexdecomp.planar.merging import merge_parts
    from convexdecomp.planar.parts import of_polygon, to_polygons

    angles = start + np.cumsum([0.0, *gaps])
    ring, parts, cuts = _radial_parts(angles[angles < start + 2 * np.pi - 0.1])
    spacing = 0.005
    depths = np.array([depth_concavity(p, spacing)[0] for p in parts])
    lengths = np.linalg.norm(cuts[:, 1] - cuts[:, 0], axis=1)
    merged, merged_depths, joined = merge_parts(
        [of_polygon(p) for p in parts], depths, cuts, lengths, offset=1e-6,
        spacing=spacing, limit=limit)
    out = to_polygons(merged)
    assert len(out) == len(parts) - joined
    assert sum(p.area for p in out) == pytest.approx(ring.area, rel=1e-12)
    assert shapely.union_all(out).symmetric_difference(ring).area < 1e-9
    areas = [p.area for p in out]
    assert areas == sorted(areas, reverse=True)  # largest first
    before = {p.wkb for p in parts}
    for part, depth in zip(out, merged_depths, strict=True):
        assert depth == pytest.approx(depth_concavity(part, spacing)[0], abs=1e-12)
        if part.wkb not in before:  # a union: it keeps the limit
            assert depth <= limit
    if joined == 0 and len(parts) > 1:  # no two neighbours' union keeps the limit
        for a, b in zip(parts, parts[1:] + parts[:1], strict=True):
            union = shapely.union_all([a, b])
            if union.geom_type == "Polygon" and not union.interiors:
                assert depth_concavity(union, spacing)[0] > limit - 1e-9


def test_merging_refuses_inconsistent_inputs_by_name():
    _, parts, cuts = _radial_parts(np.array([0.0, 2.0, 4.0]))
    rings = [[_ring(p)] for p in parts]
    xy = np.concatenate([r[0] for r in rings])
    ring_start = np.array([0, *np.cumsum([len(r[0]) for r in rings])], dtype=np.int64)
    part_start = np.arange(len(rings) + 1, dtype=np.int64)
    lengths = np.linalg.norm(cuts[:, 1] - cuts[:, 0], axis=1)
    args = (xy, ring_start, part_start, np.zeros(len(rings)), cuts, lengths,
            np.full(len(cuts), 0.1), 1e-6, 0.01, EXACT_HULL_VERTICES)
    assert _core.merge_parts(*args)[2] >= 0
    with pytest.raises(ValueError, match="limits: lengths differ"):
        _core.merge_parts(*args[:6], np.ones(1), *args[7:])
    with pytest.raises(ValueError, match="spacing must be positive"):
        _core.merge_parts(*args[:8], 0.0, args[9])
    with pytest.raises(ValueError, match="every ring must be closed"):
        _core.merge_parts(xy[:-1], np.append(ring_start[:-1], len(xy) - 1), *args[2:])


@settings(max_examples=25, deadline=None)
@given(st.integers(3, 9), st.floats(0, 2 * np.pi, allow_subnormal=False),
       st.floats(0.05, 0.4), st.floats(0.3, 0.7))
def test_the_chain_walk_keeps_a_partition_within_its_target(n_cuts, start, limit, inner):
    from convexdecomp.planar.merging import SHIFT_TARGET, shift_joins
    from convexdecomp.planar.parts import of_polygon, ring_segments, to_polygons

    angles = start + np.linspace(0, 2 * np.pi, n_cuts, endpoint=False)
    ring, parts, cuts = _radial_parts(angles, inner=inner, sides=48)
    spacing = 0.005
    depths = np.array([depth_concavity(p, spacing)[0] for p in parts])
    lengths = np.linalg.norm(cuts[:, 1] - cuts[:, 0], axis=1)
    rays = np.column_stack([np.cos(angles), np.sin(angles)])
    boundary = np.concatenate([ring_segments(r) for r in of_polygon(ring)])
    out = shift_joins(boundary, [of_polygon(p) for p in parts], depths, cuts, lengths, rays,
                      spacing=spacing, limit=limit, scale=1.0)
    polygons = to_polygons(out.parts)
    assert len(polygons) == len(parts) - out.joined
    assert len(out.segments) == len(cuts) - out.joined  # a removed part takes its cut
    assert sum(p.area for p in polygons) == pytest.approx(ring.area, rel=1e-9)
    assert shapely.union_all(polygons).symmetric_difference(ring).area < 1e-9
    before = {p.wkb for p in parts}
    for part, depth in zip(polygons, out.depths, strict=True):
        assert depth == pytest.approx(depth_concavity(part, spacing)[0], abs=1e-9)
        if part.wkb not in before:  # made by the walk: held to its target
            assert depth <= SHIFT_TARGET * limit + 1e-12
    for (p, q), length in zip(out.segments, out.lengths, strict=True):
        assert length == pytest.approx(np.hypot(*(q - p)))
        sides = [(p + q) / 2 + s * 1e-6 * np.array([p[1] - q[1], q[0] - p[0]]) / length
                 for s in (1, -1)]
        owners = [[i for i, g in enumerate(polygons) if g.contains(shapely.Point(x))]
                  for x in sides]
        assert len(owners[0]) == len(owners[1]) == 1 and owners[0] != owners[1]


def test_the_chain_walk_refuses_inconsistent_inputs_by_name():
    _, parts, cuts = _radial_parts(np.array([0.0, 2.0, 4.0]))
    rings = [_ring(p) for p in parts]
    xy = np.concatenate(rings)
    ring_start = np.array([0, *np.cumsum([len(r) for r in rings])], dtype=np.int64)
    part_start = np.arange(len(rings) + 1, dtype=np.int64)
    lengths = np.linalg.norm(cuts[:, 1] - cuts[:, 0], axis=1)
    args = [np.zeros((1, 2, 2)), xy, ring_start, part_start, np.zeros(len(rings)), cuts,
            lengths, np.zeros((len(cuts), 2)), 0.01, 0.1, 1e-6, EXACT_HULL_VERTICES,
            SLIDE_TOLERANCE, SLIDE_EVALS, 0.8, False]
    assert len(_core.shift_joins(*args)[1]) >= 1
    with pytest.raises(ValueError, match="directions: lengths differ"):
        _core.shift_joins(*args[:7], np.zeros((1, 2)), *args[8:])
    with pytest.raises(ValueError, match="depths: lengths differ"):
        _core.shift_joins(*args[:4], np.zeros(1), *args[5:])
