"""Directions of the height (Morse) functions f(p) = <p, d>.

In 2D the paper samples t angles k*pi/t on the half circle. We turn the whole set by a
tiny fixed angle (:data:`ANGLE_OFFSET`): shapes traced from pixels have many vertices at
exactly equal x or y, and a sweep along an exact axis would see many ties. The turn keeps
every pair of heights apart without changing how evenly the directions are spread, and it
is the same for every shape, so results stay deterministic and rotation by 90 degrees maps
the set onto itself (for even t).
"""

import numpy as np

__all__ = ["ANGLE_OFFSET", "half_circle_directions", "half_sphere_directions",
           "direction_of_normal"]

#: Fixed turn of every sampled direction, in radians (see module docstring).
ANGLE_OFFSET = 1e-3


def half_circle_directions(count: int) -> np.ndarray:
    """Return `count` unit directions evenly spread on the half circle.

    Parameters
    ----------
    count : int
        Number of directions t (the paper uses 16).

    Returns
    -------
    (count, 2) float ndarray
        Row k is (cos a_k, sin a_k) with a_k = k*pi/count + ANGLE_OFFSET.

    Examples
    --------
    >>> half_circle_directions(4).round(3)
    array([[ 1.   ,  0.001],
           [ 0.706,  0.708],
           [-0.001,  1.   ],
           [-0.708,  0.706]])
    """
    angles = np.arange(count) * np.pi / count + ANGLE_OFFSET
    return np.column_stack([np.cos(angles), np.sin(angles)])


def direction_of_normal(normal: np.ndarray) -> np.ndarray:
    """Return the unit direction for a normal vector, folded onto the sampled half circle.

    A height function and its negative have the same Reeb graph, so d and -d are one
    direction; we keep the one with angle in [0, pi) and add the same tiny turn as the
    sampled set, for the same reason (no ties on axis-aligned edges).

    Examples
    --------
    >>> direction_of_normal(np.array([0.0, -2.0])).round(3)
    array([-0.001,  1.   ])
    """
    angle = float(np.arctan2(normal[1], normal[0])) % np.pi + ANGLE_OFFSET
    return np.array([np.cos(angle), np.sin(angle)])


def half_sphere_directions(dim: int, count: int, iterations: int = 200) -> np.ndarray:
    """`count` unit directions spread evenly on the half sphere S^(dim-1) (d and -d are
    one direction), the same every time.

    2D gives :func:`half_circle_directions`. In higher dimensions the points start from a
    fixed pseudo-random draw and repel each other and each other's antipodes (energy
    1/distance) for a fixed number of projected gradient steps; each is then folded so
    that its last non-zero coordinate is positive.

    Examples
    --------
    >>> d = half_sphere_directions(3, 33)
    >>> d.shape, bool(np.allclose(np.linalg.norm(d, axis=1), 1))
    ((33, 3), True)
    >>> bool(np.array_equal(d, half_sphere_directions(3, 33)))  # deterministic
    True
    """
    if dim == 2:
        return half_circle_directions(count)
    if dim < 2 or count < 1:
        raise ValueError(f"need dim >= 2 and count >= 1, got dim={dim}, count={count}")
    points = np.random.default_rng(20100613).standard_normal((count, dim))
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    step = 0.5 / count
    for _ in range(iterations):
        both = np.concatenate([points, -points])  # the antipodes count as neighbours
        diff = points[:, None, :] - both[None, :, :]
        dist = np.linalg.norm(diff, axis=2)
        dist[np.arange(count), np.arange(count)] = np.inf
        force = (diff / dist[..., None] ** 3).sum(axis=1)
        force -= (force * points).sum(axis=1, keepdims=True) * points  # along the sphere
        points = points + step * force / max(np.linalg.norm(force, axis=1).max(), 1e-12)
        points /= np.linalg.norm(points, axis=1, keepdims=True)
    last = np.array([row[np.nonzero(np.abs(row) > 1e-12)[0][-1]] for row in points])
    return points * np.sign(last)[:, None]
