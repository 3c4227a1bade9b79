"""Disjoint sets of the integers 0 .. n-1: the parts joined across cuts (the join), the
rings joined by opening chords (the holes' opening tree).

Written out rather than taken from scipy: its ``DisjointSet`` lives in ``scipy.cluster``,
whose import (0.6 s, with scipy.spatial and scipy.linalg) was most of the first
decomposition of a polygon with holes, for a dozen lines.
"""

from __future__ import annotations

__all__ = ["UnionFind"]


class UnionFind:
    """Disjoint sets of ``range(n)``, each named by its smallest member (path halving).

    Examples
    --------
    >>> sets = UnionFind(4)
    >>> sets.join(3, 1), sets.find(3), sets.connected(1, 3), sets.connected(0, 1)
    (1, 1, True, False)
    """

    def __init__(self, n: int):
        self._root = list(range(n))

    def find(self, i: int) -> int:
        """The set of `i` (its smallest member)."""
        root = self._root
        while root[i] != i:
            root[i] = root[root[i]]
            i = root[i]
        return i

    def connected(self, a: int, b: int) -> bool:
        return self.find(a) == self.find(b)

    def join(self, a: int, b: int) -> int:
        """Joins the sets of `a` and `b`; returns the joined set (the smaller name)."""
        a, b = sorted((self.find(a), self.find(b)))
        self._root[b] = a
        return a
