"""Directions of the height (Morse) functions f(p) = <p, d>.

In 2D the paper samples t angles k*pi/t on the half circle. We turn the whole set by a
tiny fixed angle (:data:`ANGLE_OFFSET`): shapes traced from pixels have many vertices at
exactly equal x or y, and a sweep along an exact axis would see many ties. The turn keeps
every pair of heights apart without changing how evenly the directions are spread, and it
is the same for every shape, so results stay deterministic and rotation by 90 degrees maps
the set onto itself (for even t).
"""

import numpy as np

__all__ = ["ANGLE_OFFSET", "half_circle_directions", "direction_of_normal"]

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
