import itertools
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from convexdecomp.cover import CoverRows, solve_cover


def brute_force(matrix, cost):
    n = matrix.shape[1]
    best = np.inf
    for k in range(n + 1):
        for subset in itertools.combinations(range(n), k):
            if matrix[:, list(subset)].any(axis=1).all():
                best = min(best, cost[list(subset)].sum())
    return best


@pytest.mark.parametrize("seed", range(5))
def test_ilp_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    for _ in range(40):
        rows, cols = rng.integers(1, 7), rng.integers(1, 9)
        matrix = rng.random((rows, cols)) < 0.4
        matrix[np.arange(rows), rng.integers(0, cols, rows)] = True
        cost = rng.integers(1, 5, cols).astype(float)
        solution = solve_cover(matrix, cost)
        assert matrix[:, solution.chosen].any(axis=1).all()
        assert solution.cost == pytest.approx(brute_force(matrix, cost))
        assert solution.gap == pytest.approx(0.0, abs=1e-9)


def test_lp_greedy_is_feasible_and_not_better_than_ilp():
    rng = np.random.default_rng(7)
    matrix = rng.random((30, 40)) < 0.15
    matrix[np.arange(30), rng.integers(0, 40, 30)] = True
    cost = rng.random(40) + 0.5
    exact = solve_cover(matrix, cost)
    greedy = solve_cover(matrix, cost, method="lp-greedy")
    assert matrix[:, greedy.chosen].any(axis=1).all()
    assert greedy.cost >= exact.cost - 1e-9
    assert greedy.lower_bound <= exact.cost + 1e-9


def test_empty_row_is_an_error():
    with pytest.raises(ValueError, match="at least one column"):
        solve_cover(np.array([[False, False]]), np.ones(2))


def test_row_generation_finds_the_same_optimum(monkeypatch):
    import convexdecomp.cover as cover

    rng = np.random.default_rng(3)
    matrix = rng.random((400, 60)) < 0.08
    matrix[np.arange(400), rng.integers(0, 60, 400)] = True
    cost = rng.integers(1, 6, 60).astype(float)
    whole = solve_cover(matrix, cost)
    monkeypatch.setattr(cover, "ROW_GENERATION_ENTRIES", 10)
    monkeypatch.setattr(cover, "ROW_BATCH", 25)
    generated = solve_cover(matrix, cost)
    assert generated.stats["working_rows"] < 400  # it did not need every row
    assert matrix[:, generated.chosen].any(axis=1).all()
    assert generated.cost == pytest.approx(whole.cost)


def test_cover_rows_take_and_coverage():
    from convexdecomp.cover import CoverRows

    dense = np.array([[1, 0, 1], [0, 1, 0], [1, 1, 0]], dtype=bool)
    rows = CoverRows.from_dense(dense)
    np.testing.assert_array_equal(rows.take(np.array([2, 0])).dense(), dense[[2, 0]])
    np.testing.assert_array_equal(rows.covered_by(np.array([2])), [True, False, False])


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_rows_restricted_to_columns_and_read_by_column(seed):
    rng = np.random.default_rng(seed)
    dense = rng.random((rng.integers(0, 12), rng.integers(1, 12))) < 0.3  # empty rows too
    rows = CoverRows.from_dense(dense)
    cols = np.sort(rng.choice(dense.shape[1], rng.integers(0, dense.shape[1] + 1),
                              replace=False))
    np.testing.assert_array_equal(rows.columns(cols).dense(), dense[:, cols])
    shuffled = rng.permutation(cols)  # in any order: numbered in that order
    np.testing.assert_array_equal(rows.columns(shuffled).dense(), dense[:, shuffled])
    start, row = rows.by_column()
    col, row_expected = np.nonzero(dense.T)  # by column, then row
    np.testing.assert_array_equal(row, row_expected)
    np.testing.assert_array_equal(np.diff(start), np.bincount(col, minlength=dense.shape[1]))


def test_independent_blocks_are_counted():
    # Two blocks: rows 0-1 over columns 0-2, row 2 over columns 3-4 (reduction keeps both).
    matrix = np.array([[1, 1, 0, 0, 0], [0, 1, 1, 0, 0], [0, 0, 0, 1, 1]], dtype=bool)
    from convexdecomp import _core

    def blocks(dense):
        rows = CoverRows.from_dense(dense)
        return _core.cover_blocks(rows.indptr, rows.indices, rows.n_cols)

    assert blocks(matrix) == 2
    assert blocks(np.ones((3, 3), dtype=bool)) == 1
    assert blocks(np.eye(4, dtype=bool)) == 4
    with pytest.raises(ValueError, match="sorted, unique, in range"):
        _core.cover_blocks(np.array([0, 2]), np.array([1, 0], dtype=np.int32), 2)


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_roundings_are_covers_no_single_drop_or_swap_improves(seed):
    # Every cover the core's rounding returns covers every row; none has a column that
    # could go (every column covers some row alone); no lone-row set of a column is
    # covered by a cheaper column; and the same input gives the same covers.
    from convexdecomp import _core

    rng = np.random.default_rng(seed)
    n_rows, n_cols = rng.integers(1, 25), rng.integers(1, 25)
    matrix = rng.random((n_rows, n_cols)) < rng.uniform(0.05, 0.5)
    matrix[np.arange(n_rows), rng.integers(0, n_cols, n_rows)] = True
    cost = rng.integers(1, 4, n_cols).astype(float)  # ties decide
    x = np.round(rng.random(n_cols) * 2) / 2
    known = np.nonzero(rng.random(n_cols) < 0.2)[0].astype(np.int64)
    rows = CoverRows.from_dense(matrix)
    covers = _core.round_cover(rows.indptr, rows.indices, rows.n_cols, cost, x, known)
    assert len(covers) == (3 if len(known) else 2)
    again = _core.round_cover(rows.indptr, rows.indices, rows.n_cols, cost, x, known)
    for cover, repeat in zip(covers, again, strict=True):
        np.testing.assert_array_equal(cover, repeat)
        assert matrix[:, cover].any(axis=1).all()
        times = matrix[:, cover].sum(axis=1)
        for j in cover:
            alone = matrix[:, j] & (times == 1)
            assert alone.any()  # else dropping j would still cover every row
            fits = matrix[alone].all(axis=0)
            fits[j] = False
            assert not (fits & (cost < cost[j] * (1 - 1e-12))).any()
    lp_order = _core.lp_order_cover(rows.indptr, rows.indices, rows.n_cols, cost, x)
    assert matrix[:, lp_order].any(axis=1).all()


@pytest.mark.parametrize("seed", range(4))
def test_rounding_is_a_cover_whose_gap_bounds_the_optimum(seed):
    # exact=False stops after the LP and its roundings: a cover, never cheaper than the
    # optimum, whose reported bound is below it; started from it the exact solve agrees
    # with the plain one.
    rng = np.random.default_rng(seed)
    matrix = rng.random((60, 80)) < 0.12
    matrix[np.arange(60), rng.integers(0, 80, 60)] = True
    cost = rng.random(80) + 0.5
    exact = solve_cover(matrix, cost)
    rounded = solve_cover(matrix, cost, exact=False)
    assert matrix[:, rounded.chosen].any(axis=1).all()
    assert rounded.cost >= exact.cost - 1e-9
    assert rounded.lower_bound <= exact.cost + 1e-9
    assert rounded.stats["milp_calls"] <= 1
    if rounded.optimal:
        assert rounded.cost == pytest.approx(exact.cost)
    started = solve_cover(matrix, cost, start=rounded.chosen)
    assert started.cost == pytest.approx(exact.cost)


def test_a_passed_deadline_stops_the_solver():
    from convexdecomp.errors import DecompositionTimeout

    rng = np.random.default_rng(3)
    matrix = rng.random((40, 60)) < 0.2
    matrix[np.arange(40), rng.integers(0, 60, 40)] = True
    with pytest.raises(DecompositionTimeout, match="timeout"):
        solve_cover(matrix, rng.random(60) + 0.5, deadline=time.perf_counter() - 1.0)


def test_column_reads_refuse_columns_out_of_range():
    rows = CoverRows.from_dense(np.eye(3, dtype=bool))
    with pytest.raises(ValueError, match="a column is out of range"):
        rows.columns(np.array([0, 3]))
    bad = CoverRows(rows.indptr, np.array([0, 1, 5], dtype=np.int32), 3)
    with pytest.raises(ValueError, match="an entry's column is out of range"):
        bad.by_column()
