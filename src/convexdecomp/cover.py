"""Minimum-cost set cover over candidate cuts (DESIGN.md section 1 step 5, section 3).

Rows are requirements (a mutex pair to separate, or a path that some cut must cross);
columns are candidate cuts; A[i, j] is True when cut j satisfies requirement i. We solve

    min c.x  subject to  A x >= 1,  x in {0, 1}

after removing what cannot matter: duplicate and dominated rows (a row that contains
another row is implied by it), duplicate and dominated columns (a column whose rows are a
subset of a no-more-expensive column's rows is never needed). The reduced matrix is split
into independent blocks (connected components of the row-column graph) and each block is
solved on its own: the LP relaxation first, and HiGHS branch-and-bound
(:func:`scipy.optimize.milp`) only where the LP is fractional, always under a time limit.
``method="lp-greedy"`` is the paper's rule instead: take cuts in decreasing LP value
until every row is covered.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, linprog, milp
from scipy.sparse import coo_matrix, csr_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["CoverSolution", "solve_cover", "METHODS", "RowSource", "DenseRows"]

METHODS = ("ilp", "lp-greedy")
#: Rows solved at once; a larger matrix is solved by row generation, this many rows at a
#: time.
ROW_BATCH = 48
#: Above this many entries in A A^T (A^T A), dominated rows (columns) are left to the
#: MILP presolve.
MAX_DOMINANCE_WORK = 5e6


@dataclass
class CoverSolution:
    """Chosen columns and what it took to choose them."""

    chosen: np.ndarray
    cost: float
    lower_bound: float
    rows: int
    cols: int
    reduced_rows: int
    reduced_cols: int
    blocks: int
    optimal: bool
    stats: dict = field(default_factory=dict)

    @property
    def gap(self) -> float:
        """Relative optimality gap (cost - bound) / cost, 0 when proven optimal."""
        if self.cost <= 0:
            return 0.0
        return max(0.0, (self.cost - self.lower_bound) / self.cost)


class RowSource(Protocol):
    """A cover matrix that is built on demand (too large to hold at once): its shape,
    the number of columns in each row, some of its rows, and some of its columns."""

    shape: tuple[int, int]

    def row_sizes(self) -> np.ndarray: ...
    def take_rows(self, rows: np.ndarray) -> np.ndarray: ...
    def take_columns(self, columns: np.ndarray) -> np.ndarray: ...


class DenseRows:
    """A :class:`RowSource` over a matrix held in memory."""

    def __init__(self, matrix: np.ndarray):
        self.matrix = np.asarray(matrix, dtype=bool)
        self.shape = self.matrix.shape

    def row_sizes(self) -> np.ndarray:
        return self.matrix.sum(axis=1)

    def take_rows(self, rows: np.ndarray) -> np.ndarray:
        return self.matrix[rows]

    def take_columns(self, columns: np.ndarray) -> np.ndarray:
        return self.matrix[:, columns]


def solve_cover(
    matrix: np.ndarray | RowSource,
    cost: np.ndarray,
    *,
    method: str = "ilp",
    time_limit: float = 2.0,
) -> CoverSolution:
    """Solve the set cover ``min cost.x, matrix @ x >= 1, x binary``.

    Parameters
    ----------
    matrix : (R, C) bool, or a :class:`RowSource`
        Row i is covered by every column j with ``matrix[i, j]``. Rows must be non-empty.
        A row source is asked only for the rows of the working set and for the chosen
        columns, so the whole matrix never has to exist at once.
    cost : (C,) float
        Non-negative cost of each column.
    method : {"ilp", "lp-greedy"}
        Exact MILP (default) or the paper's LP relaxation then greedy rounding.
    time_limit : float
        Seconds allowed to each block's MILP; the gap is reported if it runs out.

    Returns
    -------
    CoverSolution

    Examples
    --------
    >>> a = np.array([[1, 1, 0], [0, 1, 1]], dtype=bool)
    >>> solve_cover(a, np.array([1.0, 1.5, 1.0])).chosen.tolist()
    [1]
    """
    source = matrix if hasattr(matrix, "take_rows") else DenseRows(matrix)
    cost = np.asarray(cost, dtype=float)
    n_rows, n_cols = source.shape
    if n_rows == 0:
        return CoverSolution(np.empty(0, int), 0.0, 0.0, 0, n_cols, 0, 0, 0, True,
                             {"milp_calls": 0})
    size = source.row_sizes()
    if not (size > 0).all():
        raise ValueError("every row needs at least one column")
    if n_rows <= ROW_BATCH:
        return _solve_all(source.take_rows(np.arange(n_rows)), cost, method, time_limit)
    # Row generation: most rows are implied by a few others, so solve over a working set
    # of rows, most constrained (fewest columns) first, and add the rows its solution
    # leaves uncovered until none is. The working set's optimum covering every row is
    # optimal for all of them, and its bound is a bound for all of them.
    by_size = np.argsort(size, kind="stable")
    working = np.zeros(n_rows, dtype=bool)
    working[by_size[:ROW_BATCH]] = True
    milp_calls = 0
    while True:
        solution = _solve_all(source.take_rows(np.nonzero(working)[0]), cost, method,
                              time_limit)
        milp_calls += solution.stats["milp_calls"]
        uncovered = ~source.take_columns(solution.chosen).any(axis=1)
        if not uncovered.any():
            break
        working[by_size[uncovered[by_size]][:ROW_BATCH]] = True
    solution.rows = n_rows
    solution.stats = {"milp_calls": milp_calls, "working_rows": int(working.sum())}
    return solution


def _solve_all(matrix: np.ndarray, cost: np.ndarray, method: str,
               time_limit: float) -> CoverSolution:
    """Reduce `matrix`, split it into blocks and solve each (every row at once)."""
    n_rows, n_cols = matrix.shape
    rows, cols = _reduce(matrix, cost)
    sub = matrix[np.ix_(rows, cols)]
    sub_cost = cost[cols]
    n_blocks, row_block, col_block = _blocks(sub)
    chosen, total, bound, optimal = [], 0.0, 0.0, True
    milp_calls = 0
    for b in range(n_blocks):
        r = np.nonzero(row_block == b)[0]
        c = np.nonzero(col_block == b)[0]
        if len(r) == 0:  # a column that no remaining row needs
            continue
        block = sub[np.ix_(r, c)]
        pick, block_bound, block_optimal, used_milp = _solve_block(
            block, sub_cost[c], method, time_limit
        )
        milp_calls += used_milp
        chosen.extend(cols[c[pick]].tolist())
        total += float(sub_cost[c[pick]].sum())
        bound += block_bound
        optimal &= block_optimal
    return CoverSolution(
        chosen=np.array(sorted(chosen), dtype=int), cost=total, lower_bound=bound,
        rows=n_rows, cols=n_cols, reduced_rows=len(rows), reduced_cols=len(cols),
        blocks=n_blocks, optimal=optimal, stats={"milp_calls": milp_calls},
    )


def _reduce(matrix: np.ndarray, cost: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the rows and columns left after duplicate and dominance removal.

    Containment is read off sparse products (A A^T for rows, A^T A for columns): only
    rows or columns that share an entry are ever compared.
    """
    cols = np.nonzero(matrix.any(axis=0))[0]
    # Identical columns: keep the cheapest (lowest index on ties) of each pattern.
    packed = np.packbits(matrix[:, cols], axis=0).T
    order = np.lexsort((cols, cost[cols]))
    _, first = np.unique(packed[order], axis=0, return_index=True)
    cols = np.sort(cols[order[first]])
    _, first = np.unique(np.packbits(matrix[:, cols], axis=1), axis=0, return_index=True)
    rows = np.sort(first)
    for _ in range(20):
        sub = csr_matrix(matrix[np.ix_(rows, cols)].astype(np.int32))
        row_size = np.asarray(sub.sum(axis=1)).ravel()
        col_size = np.asarray(sub.sum(axis=0)).ravel()
        if float(np.sum(col_size.astype(float) ** 2)) > MAX_DOMINANCE_WORK:
            break  # A A^T would be too large: HiGHS' presolve removes dominated rows too
        overlap = (sub @ sub.T).tocoo()
        # Row i contains row j (so covering j covers i): drop i; of equal rows keep one.
        i, j = overlap.row, overlap.col
        contains = (overlap.data == row_size[j]) & (
            (row_size[i] > row_size[j]) | ((row_size[i] == row_size[j]) & (i > j)))
        drop_rows = np.zeros(len(rows), dtype=bool)
        drop_rows[i[contains]] = True
        if float(np.sum(row_size.astype(float) ** 2)) > MAX_DOMINANCE_WORK:
            # A^T A has up to sum(row size^2) entries; HiGHS' presolve removes
            # dominated columns itself, so past this size we leave them to it.
            rows = rows[~drop_rows]
            break
        shared = (sub.T @ sub).tocoo()
        j, k = shared.row, shared.col
        c = cost[cols]
        cheaper = (c[k] < c[j]) | ((c[k] == c[j]) & (k < j))
        dominated = (shared.data == col_size[j]) & (j != k) & cheaper
        drop_cols = np.zeros(len(cols), dtype=bool)
        drop_cols[j[dominated]] = True
        if not drop_rows.any() and not drop_cols.any():
            break
        rows, cols = rows[~drop_rows], cols[~drop_cols]
    return rows, cols


def _blocks(matrix: np.ndarray) -> tuple[int, np.ndarray, np.ndarray]:
    """Connected components of the bipartite row-column graph."""
    n_rows, n_cols = matrix.shape
    r, c = np.nonzero(matrix)
    graph = coo_matrix(
        (np.ones(len(r)), (r, c + n_rows)), shape=(n_rows + n_cols, n_rows + n_cols)
    )
    n, label = connected_components(graph, directed=False)
    return n, label[:n_rows], label[n_rows:]


def _solve_block(block, cost, method, time_limit):
    """Solve one block; returns (picked columns, lower bound, proven optimal, used MILP).

    The LP relaxation comes first. If it is integral it is optimal. Otherwise its greedy
    rounding gives an upper bound U, and *reduced-cost fixing* removes every column whose
    reduced cost d_j exceeds U - z_LP: an integer solution using column j costs at least
    z_LP + d_j > U, so the optimum never uses it. Only the rest goes to branch-and-bound.
    """
    n_rows, n_cols = block.shape
    if n_cols == 1:
        return np.array([0]), float(cost[0]), True, False
    a = csr_matrix(block.astype(float))
    lp = linprog(cost, A_ub=-a, b_ub=-np.ones(n_rows), bounds=(0, 1), method="highs")
    if lp.x is None:
        raise RuntimeError(f"LP relaxation failed: {lp.message}")
    x, lp_bound = lp.x, float(lp.fun)
    if np.all(np.minimum(x, 1 - x) < 1e-7):
        return np.nonzero(x > 0.5)[0], lp_bound, True, False
    greedy = _greedy_round(block, cost, x)
    if method == "lp-greedy":
        return greedy, lp_bound, False, False
    upper = float(cost[greedy].sum())
    reduced_cost = np.asarray(lp.lower.marginals)
    keep = reduced_cost <= upper - lp_bound + 1e-9 * max(1.0, abs(upper))
    keep[greedy] = True
    cols = np.nonzero(keep)[0]
    sub = csr_matrix(block[:, cols].astype(float))
    res = milp(
        cost[cols],
        constraints=LinearConstraint(sub, lb=np.ones(n_rows), ub=np.full(n_rows, np.inf)),
        bounds=Bounds(np.zeros(len(cols)), np.ones(len(cols))),
        integrality=np.ones(len(cols)),
        options={"time_limit": float(time_limit), "mip_rel_gap": 0.0},
    )
    if res.x is None:
        return greedy, lp_bound, False, True
    picked = cols[np.nonzero(res.x > 0.5)[0]]
    if cost[picked].sum() > upper:  # time ran out on a worse incumbent
        return greedy, lp_bound, False, True
    bound = float(getattr(res, "mip_dual_bound", None) or lp_bound)
    return picked, max(bound, lp_bound), res.status == 0, True


def _greedy_round(block, cost, x):
    """The paper's rounding: take columns by decreasing LP value until all rows are covered,
    then drop any taken column that is no longer needed (most expensive first)."""
    order = np.lexsort((cost, -x))
    covered = np.zeros(block.shape[0], dtype=bool)
    taken = []
    for j in order:
        if covered.all():
            break
        if (block[:, j] & ~covered).any():
            taken.append(j)
            covered |= block[:, j]
    taken = sorted(taken, key=lambda j: -cost[j])
    for j in list(taken):
        rest = [k for k in taken if k != j]
        if rest and block[:, rest].any(axis=1).all():
            taken = rest
    return np.array(sorted(taken), dtype=int)
