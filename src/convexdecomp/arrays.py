"""Two vectorised index helpers the engines share."""

from __future__ import annotations

import numpy as np

__all__ = ["groups", "ranges"]


def groups(labels: np.ndarray, count: int) -> list[np.ndarray]:
    """Indices of each label 0..count-1 in `labels`, ascending (one sort, not a scan per
    label).

    Examples
    --------
    >>> [g.tolist() for g in groups(np.array([1, 0, 1, 2]), 3)]
    [[1], [0, 2], [3]]
    """
    order = np.argsort(labels, kind="stable")
    bounds = np.searchsorted(labels[order], np.arange(count + 1))
    return [order[bounds[i]:bounds[i + 1]] for i in range(count)]


def ranges(start: np.ndarray, stop: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(owner, index) for every index in [start[i], stop[i]), owners ascending.

    Examples
    --------
    >>> [a.tolist() for a in ranges(np.array([0, 5]), np.array([2, 8]))]
    [[0, 0, 1, 1, 1], [0, 1, 5, 6, 7]]
    """
    count = np.maximum(stop - start, 0)
    owner = np.repeat(np.arange(len(start)), count)
    index = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    return owner, index + np.repeat(start, count)
