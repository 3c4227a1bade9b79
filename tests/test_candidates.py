"""The candidate chords over all sweeps of a polygon and the cover's rows over them
(planar/candidates.py over cpp/candidates.cpp), judged by splitting the polygon."""

import numpy as np
import pytest
import shapely

from convexdecomp.planar.candidates import Candidates
from convexdecomp.planar.cutting import split_polygon
from convexdecomp.planar.shape import PlanarShape

COMB = shapely.Polygon([(0, 0), (7, 0), (7, 3), (6, 3), (6, 1), (5, 1), (5, 3), (4, 3),
                        (4, 1), (3, 1), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)])
# No direction in which a level line runs along an edge: each chord is one cut.
DIRECTIONS = [np.array([np.cos(t), np.sin(t)]) for t in (0.3, 1.2, 2.0)]


def comb_candidates() -> Candidates:
    candidates = Candidates(PlanarShape(COMB), tolerance=1e-9)
    for d in DIRECTIONS:
        candidates.add_direction(d)
    candidates.activate_from(np.array([[1.0, 1.0], [3.0, 1.0], [5.0, 1.0], [6.0, 1.0]]))
    candidates.refresh()
    return candidates


def face_of(faces: list, points: np.ndarray) -> np.ndarray:
    """Which face holds each point, by shapely (the independent judge)."""
    inside = [shapely.contains_xy(f, points[:, 0], points[:, 1]) for f in faces]
    return np.where(np.any(inside, axis=0), np.argmax(inside, axis=0), -1)


def inside_points(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    points = rng.uniform([0, 0], [7, 3], (8 * n, 2))
    keep = shapely.contains_xy(COMB.buffer(-0.05), points[:, 0], points[:, 1])
    return points[keep][:n]


@pytest.mark.parametrize("seed", range(3))
def test_a_row_lists_exactly_the_candidates_whose_chord_splits_the_pair(seed):
    candidates = comb_candidates()
    assert len(candidates.lengths) >= 4
    a, b = inside_points(40, seed), inside_points(40, seed + 100)
    rows, row_of = candidates.rows(a, b)
    dense = rows.dense()[row_of]  # (pairs, columns)
    assert dense.any() and not dense.all()
    for j, segment in enumerate(candidates.segments):
        faces = split_polygon(COMB, segment[None], 7.0)
        assert len(faces) == 2  # every candidate chord runs inside, end to end
        apart = face_of(faces, a) != face_of(faces, b)
        np.testing.assert_array_equal(dense[:, j], apart)


def test_rows_of_grown_pairs_match_a_fresh_object_and_columns_restrict_them():
    # The core locates each pair once per sweep and keeps the nodes: pairs appended
    # later get the rows a fresh object gives them; `columns` keeps only those columns.
    a, b = inside_points(60, 7), inside_points(60, 8)
    kept = comb_candidates()
    kept.rows(a[:20], b[:20])
    grown, grown_of = kept.rows(a, b, pairs=np.arange(20, 60))
    fresh, fresh_of = comb_candidates().rows(a, b, pairs=np.arange(20, 60))
    np.testing.assert_array_equal(grown.dense()[grown_of], fresh.dense()[fresh_of])
    some = np.array([0, 2])
    restricted = kept.separated(a, b, some)
    full = fresh.dense()[fresh_of]
    np.testing.assert_array_equal(restricted[20:], full[:, some].any(axis=1))


def test_pairs_activate_a_separating_chord_in_their_own_direction():
    candidates = Candidates(PlanarShape(COMB), tolerance=1e-9)
    for d in DIRECTIONS:
        candidates.add_direction(d)
    # Two teeth tips, apart: some chord of the first sweep separates them.
    a, b = np.array([[0.5, 2.5]]), np.array([[2.5, 2.5]])
    ok = candidates.activate_pairs(np.array([0]), a, b, np.array([[0.0, 3.0]]))
    assert ok.tolist() == [True]
    candidates.refresh()
    assert len(candidates.lengths) >= 1
    assert (candidates.directions == DIRECTIONS[0]).all()
    rows, row_of = candidates.rows(a, b)
    assert np.diff(rows.indptr)[row_of].tolist() == [len(candidates.lengths)]
    with pytest.raises(ValueError, match="direction is not a sweep"):
        candidates.activate_pairs(np.array([5]), a, b, np.array([[0.0, 3.0]]))


def test_kept_rows_after_new_columns_and_sweeps_match_fresh_rows():
    # A pair's row is kept over rounds: after a refresh that adds candidates (in old and
    # new sweeps) only the new columns are walked, the kept entries renumbered. The rows
    # must equal those of an object that never kept any.
    a, b = inside_points(50, 11), inside_points(50, 12)
    more = np.array([np.cos(2.7), np.sin(2.7)])
    corners = np.array([[2.0, 1.0], [4.0, 1.0]])

    def grown(ask_early: bool):
        candidates = comb_candidates()
        if ask_early:
            candidates.rows(a, b, pairs=np.arange(30))
        candidates.add_direction(more)
        candidates.activate_from(corners)
        candidates.refresh()
        return candidates.rows(a, b, pairs=np.arange(50))

    kept, kept_of = grown(ask_early=True)
    fresh, fresh_of = grown(ask_early=False)
    assert kept.n_cols == fresh.n_cols > len(comb_candidates().lengths)
    np.testing.assert_array_equal(kept.indptr, fresh.indptr)
    np.testing.assert_array_equal(kept.indices, fresh.indices)
    np.testing.assert_array_equal(kept_of, fresh_of)


@pytest.mark.parametrize("which", ["rows", "separated"])
def test_the_deadline_is_checked_between_sweeps_while_points_are_located(which):
    # Locating new points is the first thing both calls do, sweep by sweep (a jagged
    # star's first rows locate 100,000 points in 60 sweeps, a second and more): the
    # deadline is checked before each sweep, and a call stopped there leaves what was
    # located valid.
    a, b = inside_points(40, 7), inside_points(40, 8)

    def call(candidates, check):
        if which == "rows":
            return candidates.rows(a, b, check=check)
        return candidates.separated(a, b, np.arange(len(candidates.lengths)), check)

    candidates = comb_candidates()
    calls = []
    call(candidates, lambda: calls.append(1))
    first = len(calls)
    call(candidates, lambda: calls.append(1))  # the points are located already
    assert first - (len(calls) - first) == len(DIRECTIONS)  # one check per sweep more

    class Late(Exception):
        pass

    def late():
        raise Late

    stopped = comb_candidates()
    with pytest.raises(Late):
        call(stopped, late)
    rows, row_of = stopped.rows(a, b)
    fresh, fresh_of = comb_candidates().rows(a, b)
    np.testing.assert_array_equal(rows.dense()[row_of], fresh.dense()[fresh_of])


def test_a_direction_within_a_microradian_is_the_sweep_already_there():
    candidates = comb_candidates()
    turned = np.array([np.cos(1.2 + 5e-7), np.sin(1.2 + 5e-7)])
    assert candidates.add_direction(turned) == 1  # the second direction's sweep
    assert candidates.add_direction(-DIRECTIONS[2]) == 2  # the same height, reversed
    assert len(candidates.sweeps) == 3
    apart = np.array([np.cos(1.2 + 1e-5), np.sin(1.2 + 1e-5)])
    assert candidates.add_direction(apart) == 3
    assert len(candidates.sweeps) == 4


def test_length_costs_read_by_the_core_are_the_chords_lengths():
    # The default cost (None) and the same cost as a function: the same columns.
    by_core = comb_candidates()
    by_function = Candidates(PlanarShape(COMB), tolerance=1e-9,
                             cost=lambda segments, lengths: np.asarray(lengths) * 1.0)
    for d in DIRECTIONS:
        by_function.add_direction(d)
    by_function.activate_from(np.array([[1.0, 1.0], [3.0, 1.0], [5.0, 1.0], [6.0, 1.0]]))
    by_function.refresh()
    assert by_core.costs.tolist() == by_function.costs.tolist()
    assert by_core.costs.tolist() == by_core.lengths.tolist()
    assert by_core.segments.tolist() == by_function.segments.tolist()
    # a cost that is not the length reaches the columns
    doubled = Candidates(PlanarShape(COMB), tolerance=1e-9,
                         cost=lambda segments, lengths: 2 * np.asarray(lengths))
    for d in DIRECTIONS:
        doubled.add_direction(d)
    doubled.activate_from(np.array([[1.0, 1.0], [3.0, 1.0], [5.0, 1.0], [6.0, 1.0]]))
    doubled.refresh()
    assert doubled.costs.tolist() == (2 * by_core.lengths).tolist()


def test_the_shapes_pairs_are_each_sweeps_pairs_in_turn():
    from convexdecomp import _core
    from convexdecomp.mutex import MARGIN
    from convexdecomp.planar.rounds import shape_mutex_pairs

    shape = PlanarShape(COMB)
    a, b, windows, found_in = shape_mutex_pairs(shape, DIRECTIONS, 0.5)
    for k, d in enumerate(DIRECTIONS):
        ka, kb, kw, _ = _core.sweeps_mutex_pairs([shape.sweep(d).core], 0.5, MARGIN, None)
        mine = found_in == k
        assert len(ka) > 0
        # each sweep's pairs come first, in the sweep's own order, then the pockets'
        first = np.nonzero(mine)[0][:len(ka)]
        assert a[first].tolist() == ka.tolist() and b[first].tolist() == kb.tolist()
        assert windows[first].tolist() == kw.tolist()
    calls = []
    shape_mutex_pairs(shape, DIRECTIONS, 0.5, check=lambda: calls.append(1))
    assert len(calls) == len(DIRECTIONS)  # the deadline between directions
