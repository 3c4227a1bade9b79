"""Vectorised array helpers the engines share."""

from __future__ import annotations

import numpy as np

__all__ = ["groups", "ranges", "referenced", "cross3", "readonly", "hull_arrays"]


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


def referenced(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The vertices some face uses, in their order, and the faces renumbered to them.

    Examples
    --------
    >>> v, f = referenced(np.arange(8.0).reshape(4, 2), np.array([[3, 1, 3]]))
    >>> v.tolist(), f.tolist()
    ([[2.0, 3.0], [6.0, 7.0]], [[1, 0, 1]])
    """
    used = np.zeros(len(vertices), dtype=bool)
    used[faces] = True
    if used.all():
        return vertices, faces
    return vertices[used], (np.cumsum(used) - 1)[faces]


def cross3(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Row-wise cross products of two (N, 3) arrays.

    Six column products: numpy's ``np.cross`` takes several times longer on millions of
    rows (a mesh's triangles).

    Examples
    --------
    >>> cross3(np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]])).tolist()
    [[0.0, 0.0, 1.0]]
    """
    out = np.empty(np.broadcast_shapes(u.shape, w.shape))
    out[:, 0] = u[:, 1] * w[:, 2] - u[:, 2] * w[:, 1]
    out[:, 1] = u[:, 2] * w[:, 0] - u[:, 0] * w[:, 2]
    out[:, 2] = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
    return out


def readonly(array) -> np.ndarray:
    """A float copy of `array` that cannot be written to (results are immutable).

    Examples
    --------
    >>> readonly([1, 2]).flags.writeable
    False
    """
    array = np.array(array, dtype=float)
    array.flags.writeable = False
    return array


def hull_arrays(hull) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of a hull: a trimesh, or a scipy ConvexHull (its own
    vertices only, triangles renumbered to them).

    Examples
    --------
    >>> from scipy.spatial import ConvexHull
    >>> square = ConvexHull([[0.5, 0.5], [0, 0], [1, 0], [1, 1], [0, 1]])
    >>> vertices, edges = hull_arrays(square)
    >>> len(vertices), int(edges.max())
    (4, 3)
    """
    if hasattr(hull, "faces"):  # trimesh
        return np.asarray(hull.vertices, dtype=float), np.asarray(hull.faces, dtype=np.int64)
    remap = np.full(len(hull.points), -1, dtype=np.int64)
    remap[hull.vertices] = np.arange(len(hull.vertices))
    return hull.points[hull.vertices], remap[hull.simplices]
