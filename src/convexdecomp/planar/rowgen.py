"""A round's cover by row generation (DESIGN.md section 1 step 3): the rows of a working
set of the mutex pairs, solved, and the pairs its cuts leave unseparated added, until
none is left."""

from __future__ import annotations

import numpy as np

from ..cover import CoverRows
from .candidates import Candidates
from .run import Run

__all__ = ["RoundCover", "first_working_set", "WORKING_PAIRS", "ROW_BATCH"]

#: A cover of more pairs than this starts from this many of them, spread evenly, and
#: takes the rest only where its cuts leave them unseparated (row generation).
WORKING_PAIRS = 3_000
#: Pairs added to a cover's working set at once, at least (or half the working set).
ROW_BATCH = 1_000


def first_working_set(n_pairs: int) -> np.ndarray:
    """(n,) bool: the pairs whose rows the first round's cover starts from: all of a
    cover of at most WORKING_PAIRS pairs, else that many spread evenly over the pairs
    (they come by direction and level, so every part of the shape has some)."""
    working = np.zeros(n_pairs, dtype=bool)
    if n_pairs <= WORKING_PAIRS:
        working[:] = True
    else:
        working[np.linspace(0, n_pairs - 1, WORKING_PAIRS).astype(np.int64)] = True
    return working


class RoundCover:
    """One round's cover by row generation: the rows of a working set of pairs only,
    solved; the pairs its cuts leave unseparated (a test against the chosen chords
    alone: a few entries a pair) join the working set, at least ROW_BATCH at a time,
    until none is left. The rows of a detailed shape are mostly implied by a few (a gear-like
    silhouette has 33,000 pairs and 17,000 candidates, tens of millions of entries):
    building and checking all of them each round was most of its time."""

    def __init__(self, run: Run, candidates: Candidates, points_a: np.ndarray,
                 points_b: np.ndarray, working: np.ndarray):
        self.run, self.candidates = run, candidates
        self.points_a, self.points_b = points_a, points_b
        self.working = working.copy()
        # Pairs whose row is empty: every chord that separates them is barred (a slit's
        # wall), so no cover can serve them and they are left to verification.
        self.unservable = np.zeros(len(points_a), dtype=bool)
        self.built = CoverRows(np.zeros(1, dtype=np.int64), np.empty(0, dtype=np.int32),
                               len(candidates.costs))

    def _checker(self):
        """The deadline check the core calls (None without a deadline)."""
        return self.run.clock.checker("matrix")

    def _add_rows(self, pairs: np.ndarray) -> None:
        rows, row_of = self.candidates.rows(self.points_a, self.points_b, pairs,
                                            check=self._checker())
        sizes = np.diff(rows.indptr)
        self.unservable[pairs[sizes[row_of] == 0]] = True
        # Copied only where something changes: a gear-like silhouette's first rows of a
        # round are 17 million entries, and three copies of them were 0.6 s of its 4.
        if not sizes.all():
            rows = rows.take(np.nonzero(sizes)[0])
        built = self.built
        if built.shape[0] == 0:
            self.built = CoverRows(rows.indptr, rows.indices, built.n_cols)
            return
        self.built = CoverRows(
            np.concatenate([built.indptr, rows.indptr[1:] + built.indptr[-1]]),
            np.concatenate([built.indices, rows.indices]), built.n_cols)

    def _record(self) -> None:
        """The largest cover the rounds solved: ``solver["cover_rows"]``, its entries."""
        stats = self.run.stats
        stats["cover_rows"] = max(stats.get("cover_rows", 0), self.built.shape[0])
        stats["cover_entries"] = max(stats.get("cover_entries", 0), len(self.built.indices))

    def unseparated(self, columns: np.ndarray) -> np.ndarray:
        """The pairs that `columns` leave unseparated, of those some candidate can serve
        (a working pair with a row is covered by any cover of the rows built)."""
        separated = self.candidates.separated(self.points_a, self.points_b, columns,
                                              self._checker())
        return np.nonzero(~separated & ~self.unservable)[0]

    def solve(self):
        """The rounding of the cover of every pair, with the rows that it took."""
        clock = self.run.clock
        self._add_rows(np.nonzero(self.working)[0])
        clock.lap("matrix")
        while True:
            solution = self.run.cover(self.built, self.candidates.costs, exact=False)
            clock.lap("solve")
            self._record()
            if self.working.all():
                return solution
            missing = self.unseparated(solution.chosen)
            if not len(missing):
                clock.lap("matrix")
                return solution
            # At least ROW_BATCH, and half the working set: a handful of solves a round.
            missing = missing[:max(ROW_BATCH, int(self.working.sum()) // 2)]
            self.working[missing] = True
            self._add_rows(missing)
            clock.lap("matrix")
