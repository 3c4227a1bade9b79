"""Minimum-cost set cover over candidate cuts (DESIGN.md section 1 step 5, section 3).

Rows are requirements (a mutex pair to separate, or a path that some cut must cross);
columns are candidate cuts; A[i, j] is True when cut j satisfies requirement i. We solve

    min c.x  subject to  A x >= 1,  x in {0, 1}

after removing what cannot matter, in the compiled core (``cpp/cover.cpp``): duplicate and
dominated rows (a row that contains another row is implied by it), empty, duplicate and
dominated columns (a column whose rows are a subset of a no-more-expensive column's rows is
never needed), repeated until nothing changes. What is left is one integer program for
HiGHS through ``highspy``, its output switched off: the LP relaxation first, and
branch-and-bound only when the LP is fractional (one or two calls). The solver stops on a
*work* limit (branch-and-bound nodes), never on the clock, so one input gives one answer
on any machine under any load; a greedy cover is the fallback if the limit leaves a worse
incumbent, and the gap is reported. ``method="lp-greedy"`` is the paper's rule instead:
take cuts in decreasing LP value until every row is covered.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from . import _core
from .errors import DecompositionTimeout

__all__ = ["CoverSolution", "CoverRows", "Relaxation", "solve_cover", "METHODS", "NODE_LIMIT"]

METHODS = ("ilp", "lp-greedy")
#: Default most branch-and-bound nodes of one cover: a deterministic work limit.
NODE_LIMIT = 1_000
#: Covers with more entries than this are solved by row generation, this many rows at a
#: time (the median silhouette's cover has about 100,000 entries).
ROW_GENERATION_ENTRIES = 5_000_000
ROW_BATCH = 1_000
#: Branch-and-bound runs without presolve up to this many columns (see _solve_highs).
SMALL_MILP_COLUMNS = 100


@dataclass(frozen=True)
class CoverRows:
    """A 0/1 matrix as the sorted column list of each row: row r is
    ``indices[indptr[r]:indptr[r + 1]]`` (CSR without values). The planar engine's rows
    come straight from the compiled core in this form (a row holds the few chords on one
    tree path, so a dense matrix of pairs x candidates would be mostly zeros).

    Examples
    --------
    >>> m = CoverRows.from_dense(np.array([[1, 0, 1], [0, 1, 0]], dtype=bool))
    >>> m.shape, m.indptr.tolist(), m.dense().astype(int).tolist()
    ((2, 3), [0, 2, 3], [[1, 0, 1], [0, 1, 0]])
    """

    indptr: np.ndarray
    indices: np.ndarray
    n_cols: int

    @classmethod
    def from_dense(cls, dense: np.ndarray) -> CoverRows:
        """The rows of a (R, C) boolean array."""
        dense = np.asarray(dense, dtype=bool)
        rows, cols = np.nonzero(dense)
        indptr = np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=len(dense)))])
        return cls(indptr.astype(np.int64), cols.astype(np.int32), dense.shape[1])

    @property
    def shape(self) -> tuple[int, int]:
        return (len(self.indptr) - 1, self.n_cols)

    def take(self, rows: np.ndarray) -> CoverRows:
        """Only `rows`, in their order."""
        indptr, indices = _core.take_rows(self.indptr, self.indices,
                                          np.ascontiguousarray(rows, dtype=np.int64))
        return CoverRows(indptr, indices, self.n_cols)

    def covered_by(self, columns: np.ndarray) -> np.ndarray:
        """(R,) bool: the rows that some of `columns` covers."""
        return _core.rows_covered(self.indptr, self.indices,
                                  np.ascontiguousarray(columns, dtype=np.int64),
                                  self.n_cols).view(bool)

    def columns(self, cols: np.ndarray) -> CoverRows:
        """Only the columns `cols`, numbered 0, 1, ... in their order (each row keeps
        its entries in those columns; sorted `cols` keep each row's sorted)."""
        indptr, indices = _core.take_columns(self.indptr, self.indices, self.n_cols,
                                             np.ascontiguousarray(cols, dtype=np.int64))
        return CoverRows(indptr, indices, len(cols))

    def by_column(self) -> tuple[np.ndarray, np.ndarray]:
        """The matrix column-wise: (start, rows), column c's rows (increasing) being
        ``rows[start[c]:start[c + 1]]``, both 32-bit."""
        return _core.by_column(self.indptr, self.indices, self.n_cols)

    def dense(self, rows: np.ndarray | None = None,
              cols: np.ndarray | None = None) -> np.ndarray:
        """The (R, C) boolean array, or only `rows` and `cols` of it."""
        part = self if rows is None else self.take(np.asarray(rows))
        if cols is not None:
            part = part.columns(np.asarray(cols))
        out = np.zeros(part.shape, dtype=bool)
        out[part._entry_rows(), part.indices] = True
        return out

    def _entry_rows(self) -> np.ndarray:
        """(entries,) int32: the row of each entry."""
        return np.repeat(np.arange(self.shape[0], dtype=np.int32), np.diff(self.indptr))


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
    #: The reduction and LP this solution came from (None from row generation), for an
    #: exact solve of the same cover (:func:`solve_cover`'s `relaxed`).
    relaxation: Relaxation | None = field(default=None, repr=False)

    @property
    def gap(self) -> float:
        """Relative optimality gap (cost - bound) / cost, 0 when proven optimal."""
        if self.cost <= 0:
            return 0.0
        return max(0.0, (self.cost - self.lower_bound) / self.cost)


def solve_cover(
    matrix: np.ndarray | CoverRows,
    cost: np.ndarray,
    *,
    method: str = "ilp",
    node_limit: int = NODE_LIMIT,
    exact: bool = True,
    start: np.ndarray | None = None,
    deadline: float | None = None,
    relaxed: Relaxation | None = None,
) -> CoverSolution:
    """Solve the set cover ``min cost.x, matrix @ x >= 1, x binary``.

    Parameters
    ----------
    matrix : (R, C) bool, or :class:`CoverRows`
        Row i is covered by every column j with ``matrix[i, j]``. Rows must be non-empty.
    cost : (C,) float
        Non-negative cost of each column.
    method : {"ilp", "lp-greedy"}
        Exact MILP (default) or the paper's LP relaxation then greedy rounding.
    node_limit : int
        Most branch-and-bound nodes; past it the best cover found is returned with its
        gap. A work limit, so the answer does not depend on the machine or its load.
    exact : bool
        False stops after the LP and its roundings (one solver call): a cover within
        the reported gap, for the rounds of a loop whose cover only has to show which
        parts are still too deep.
    start : array of column indices, optional
        A known cover (say the previous round's); the exact solve starts from it when
        it covers every row.
    deadline : float, optional
        A ``time.perf_counter()`` value: the user's timeout. Past it the solver stops
        and :class:`~convexdecomp.errors.DecompositionTimeout` is raised (the clock
        never decides a result, only whether there is one).
    relaxed : Relaxation, optional
        The ``relaxation`` of an earlier solution of this same `matrix` (the same
        :class:`CoverRows` object) and `cost`: its reduction and LP are taken as they
        are instead of being computed again (a round's rounding, then the exact solve).

    Returns
    -------
    CoverSolution
        ``stats["milp_calls"]`` counts the solver calls (0 when the reduction alone
        decides, as when every remaining row has one column).

    Examples
    --------
    >>> a = np.array([[1, 1, 0], [0, 1, 1]], dtype=bool)
    >>> solve_cover(a, np.array([1.0, 1.5, 1.0])).chosen.tolist()
    [1]
    """
    packed = matrix if isinstance(matrix, CoverRows) else CoverRows.from_dense(matrix)
    cost = np.ascontiguousarray(cost, dtype=float)
    n_rows, n_cols = packed.shape
    if n_rows == 0:
        return CoverSolution(np.empty(0, int), 0.0, 0.0, 0, n_cols, 0, 0, 0, True,
                             {"milp_calls": 0})
    if not (np.diff(packed.indptr) > 0).all():
        raise ValueError("every row needs at least one column")
    settings = _Settings(method, node_limit, exact, deadline)
    if start is not None and not packed.covered_by(np.asarray(start, dtype=np.int64)).all():
        start = None
    if relaxed is not None:
        if relaxed.matrix is not packed or not np.array_equal(relaxed.cost, cost):
            raise ValueError("relaxed is the relaxation of another cover: pass the same "
                             "CoverRows and costs it was solved with, or none")
        return _solve_all(packed, cost, settings, start, relaxed)
    if len(packed.indices) <= ROW_GENERATION_ENTRIES:
        return _solve_all(packed, cost, settings, start)
    # Row generation for the largest covers (tens of millions of entries on a gear-like
    # silhouette): most rows are implied by a few others, so solve over a working set,
    # the most constrained rows (fewest columns) first, and add the rows its solution
    # leaves uncovered until none is. The working set's optimum covering every row is
    # optimal for all of them, and its bound is a bound for all of them.
    by_size = np.argsort(np.diff(packed.indptr), kind="stable")
    working = np.zeros(n_rows, dtype=bool)
    working[by_size[:ROW_BATCH]] = True
    calls = 0
    while True:
        solution = _solve_all(packed.take(np.nonzero(working)[0]), cost, settings, start)
        calls += solution.stats["milp_calls"]
        uncovered = ~packed.covered_by(solution.chosen)
        if not uncovered.any():
            break
        batch = max(ROW_BATCH, int(working.sum()) // 2)  # a handful of solves
        working[by_size[uncovered[by_size]][:batch]] = True
    solution.rows = n_rows
    solution.stats = {**solution.stats, "milp_calls": calls,
                      "working_rows": int(working.sum())}
    solution.relaxation = None  # of the working rows, not of `matrix`
    return solution


@dataclass(frozen=True)
class _Settings:
    """How one cover is solved (see :func:`solve_cover`)."""

    method: str
    node_limit: int
    exact: bool
    deadline: float | None


@dataclass(frozen=True)
class Relaxation:
    """What a cover's solve computes before it rounds (:func:`_relax`): the cover it
    belongs to, its reduction (the rows and columns kept, and the cover over them), and
    the LP over what is left: (x, bound, reduced costs), None where the reduction alone
    decided (every row kept has one column)."""

    matrix: CoverRows
    cost: np.ndarray
    rows: np.ndarray
    cols: np.ndarray
    sub: CoverRows
    blocks: int
    lp: tuple | None


def _relax(packed: CoverRows, cost: np.ndarray, settings: _Settings) -> Relaxation:
    """Reduce every row of `packed` at once, and solve the LP over what is left."""
    rows, cols = _core.reduce_cover(packed.indptr, packed.indices, packed.n_cols, cost)
    # What is left stays sparse: a jagged star's reduced cover has millions of cells
    # and a few in a hundred set, and dense it took longer than its LP.
    sub = packed.take(rows).columns(cols)
    blocks = _core.cover_blocks(sub.indptr, sub.indices, sub.n_cols)
    lp = None
    if not (np.diff(sub.indptr) == 1).all():
        x, bound, _, reduced_cost = _solve_highs(sub, cost[cols], integer=False,
                                                 settings=settings)
        lp = (x, bound, reduced_cost)
    return Relaxation(packed, cost, rows, cols, sub, blocks, lp)


def _solve_all(packed: CoverRows, cost: np.ndarray, settings: _Settings,
               start: np.ndarray | None, relaxed: Relaxation | None = None) -> CoverSolution:
    """Reduce every row of `packed` at once (unless `relaxed` did) and solve what is
    left."""
    reused = relaxed is not None
    if relaxed is None:
        relaxed = _relax(packed, cost, settings)
    rows, cols, sub = relaxed.rows, relaxed.cols, relaxed.sub
    sub_cost = cost[cols]
    if relaxed.lp is None:  # the reduction decided: each row has one column
        pick = np.unique(sub.indices)
        bound, optimal, calls = float(sub_cost[pick].sum()), True, 0
    else:
        # The known cover in the reduced columns: a dropped column's rows are a subset
        # of a kept one's, so the rounding completes it (and the local search prunes).
        known = None if start is None else np.nonzero(np.isin(cols, start))[0]
        pick, bound, optimal, calls = _solve_reduced(sub, sub_cost, settings, known,
                                                     relaxed.lp)
        calls -= reused  # its LP ran in the solve that made `relaxed`
    chosen = np.sort(cols[pick])
    total = float(cost[chosen].sum())
    return CoverSolution(
        chosen=chosen, cost=total, lower_bound=min(bound, total), rows=packed.shape[0],
        cols=packed.n_cols,
        reduced_rows=len(rows), reduced_cols=len(cols), blocks=relaxed.blocks,
        optimal=optimal, stats={"milp_calls": calls}, relaxation=relaxed,
    )


def _solve_reduced(matrix: CoverRows, cost: np.ndarray, settings: _Settings,
                   known: np.ndarray | None, lp: tuple):
    """(picked columns, lower bound, proven optimal, solver calls with the LP's) of a
    reduced cover, from its LP relaxation `lp` (x, bound, reduced costs).

    If the LP is integral it is optimal. Otherwise the best of its roundings
    (:func:`_round`) is an upper bound U; where U meets the LP
    bound it is optimal, and where only the rounding was asked for (``exact`` False, or
    ``lp-greedy``) it stands with its gap. Else *reduced-cost fixing* removes every
    column whose reduced cost d_j exceeds U - z_LP (an integer solution using column j
    costs at least z_LP + d_j > U, so the optimum never uses it) and only the rest goes
    to branch-and-bound (the second call), started from U's cover.
    """
    x, lp_bound, reduced_cost = lp
    if np.all(np.minimum(x, 1 - x) < 1e-7):
        return np.nonzero(x > 0.5)[0], lp_bound, True, 1
    if settings.method == "lp-greedy":  # the paper's rule, as the paper states it
        return (_core.lp_order_cover(matrix.indptr, matrix.indices, matrix.n_cols, cost, x),
                lp_bound, False, 1)
    rounded = _round(matrix, cost, x, known)
    upper = float(cost[rounded].sum())
    if upper <= lp_bound * (1 + 1e-9) + 1e-12:
        return rounded, lp_bound, True, 1
    if not settings.exact:
        return rounded, lp_bound, False, 1
    keep = reduced_cost <= upper - lp_bound + 1e-9 * max(1.0, abs(upper))
    keep[rounded] = True
    cols = np.nonzero(keep)[0]
    y, bound, optimal, _ = _solve_highs(matrix.columns(cols), cost[cols], integer=True,
                                        settings=settings,
                                        start=np.searchsorted(cols, rounded))
    pick = cols[np.nonzero(y > 0.5)[0]] if y is not None else None
    if pick is None or not matrix.covered_by(pick).all() or cost[pick].sum() > upper:
        return rounded, lp_bound, False, 2  # the node limit left a worse incumbent
    return pick, max(bound, lp_bound), optimal, 2


def _solve_highs(matrix: CoverRows, cost: np.ndarray, *, integer: bool,
                 settings: _Settings, start: np.ndarray | None = None):
    """(x, lower bound, proven optimal, reduced costs) of the cover program, HiGHS silent
    and bounded by nodes only; `start` (columns) is handed to branch-and-bound as its
    first incumbent."""
    import highspy  # only when a cover needs the solver (start-up budget)

    n_rows, n_cols = matrix.shape
    col_start, row_index = matrix.by_column()
    kind = highspy.HighsVarType.kInteger if integer else highspy.HighsVarType.kContinuous
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("threads", 1)
    h.setOptionValue("random_seed", 0)
    h.setOptionValue("mip_rel_gap", 0.0)
    h.setOptionValue("mip_max_nodes", int(settings.node_limit))
    # Measured on the hardest silhouettes (device7: 667 rows x 576 columns, LP gap 9 %):
    # restarting presolve after the root and the RINS/RENS sub-MIPs cost seconds there and
    # change nothing on the others.
    h.setOptionValue("mip_allow_restart", False)
    h.setOptionValue("mip_heuristic_run_rins", False)
    h.setOptionValue("mip_heuristic_run_rens", False)
    if not integer or n_cols <= SMALL_MILP_COLUMNS:
        # The rows come reduced by dominance (cpp/cover.cpp): HiGHS's presolve finds
        # little more and was three quarters of the LP's time (20 LPs of 89-380 rows from
        # four silhouettes: 356 ms with it, 99 ms without, the same optimal values; where
        # the LP has several optima it may return another, and the rounding follows it).
        # A small branch-and-bound likewise (35 MILPs of 8-156 columns from MPEG-7
        # rounds: 0.85 s with it, 0.47 s without those of at most 100 columns, the same
        # covers); on larger ones presolve pays (six of 330-620 columns: 1.7x slower
        # without it).
        h.setOptionValue("presolve", "off")
    if settings.deadline is not None:
        # The user's timeout only: a run that reaches it raises instead of answering.
        left = settings.deadline - time.perf_counter()
        if left <= 0:
            raise _timeout()
        h.setOptionValue("time_limit", left)
    # The model as flat arrays (a HighsLp's attributes are converted one by one: a
    # quarter of a small LP's time went there).
    h.passModel(n_cols, n_rows, len(row_index), int(highspy.MatrixFormat.kColwise),
                int(highspy.ObjSense.kMinimize), 0.0, np.ascontiguousarray(cost, dtype=float),
                np.zeros(n_cols), np.ones(n_cols), np.ones(n_rows),
                np.full(n_rows, highspy.kHighsInf), col_start, row_index,
                np.ones(len(row_index)), np.full(n_cols, int(kind), dtype=np.int32))
    if start is not None:
        incumbent = highspy.HighsSolution()
        values = np.zeros(n_cols)
        values[start] = 1.0
        incumbent.col_value = values.tolist()
        incumbent.value_valid = True
        h.setSolution(incumbent)
    h.run()
    status = h.getModelStatus()
    if status == highspy.HighsModelStatus.kTimeLimit:
        raise _timeout()
    info = h.getInfo()
    solved = status == highspy.HighsModelStatus.kOptimal
    if not integer:
        if not solved:
            raise RuntimeError(f"LP relaxation failed: {h.modelStatusToString(status)}")
        solution = h.getSolution()
        return (np.asarray(solution.col_value), float(info.objective_function_value), True,
                np.asarray(solution.col_dual))
    has_solution = int(info.primal_solution_status) == 2  # kSolutionStatusFeasible
    x = np.asarray(h.getSolution().col_value) if has_solution else None
    bound = float(info.mip_dual_bound) if np.isfinite(info.mip_dual_bound) else 0.0
    return x, bound, solved, None


def _timeout() -> DecompositionTimeout:
    return DecompositionTimeout("stopped in the 'solve' stage: the decomposition ran past "
                                "its timeout")


def _round(matrix: CoverRows, cost: np.ndarray, x: np.ndarray,
           known: np.ndarray | None = None) -> np.ndarray:
    """The cheapest of several covers, each improved by single drops and swaps until
    none makes it cheaper (most expensive column first): the paper's LP-order rounding,
    Chvatal's greedy on the cost per newly covered row, and `known` (a cover from an
    earlier solve) completed by that greedy. Each is a function of its input alone
    (ties go to the lowest column), so the result is the same anywhere; the compiled
    core builds them (``cpp/rounding.cpp``)."""
    known = np.empty(0, np.int64) if known is None else np.asarray(known, np.int64)
    covers = _core.round_cover(matrix.indptr, matrix.indices, matrix.n_cols, cost, x, known)
    return min(covers, key=lambda c: (float(cost[c].sum()), len(c)))
