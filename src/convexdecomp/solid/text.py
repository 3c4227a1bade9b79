"""The export files' text: numbers to a fixed number of places, and OBJ objects (exact
vertices, or rounded as the collider files are). Nothing here knows a result."""

from __future__ import annotations

import numpy as np

__all__ = ["obj_lines", "fixed"]


def obj_lines(vertices, faces, name: str, first: int = 1,
              decimals: int | None = None) -> list[str]:
    """OBJ lines of one object: ``o name``, its vertices and its faces numbered from
    `first`. Vertices are exact (17 digits, so a convex hull read back is still convex),
    or with `decimals`, rounded to that many places (trailing zeros dropped).

    Examples
    --------
    >>> obj_lines([[0.1234567, 2.0, -1e-9]], [[0, 0, 0]], "h", decimals=4)[1]
    'v 0.1235 2 -0'
    """
    lines = [f"o {name}"]
    if decimals is None:
        lines += [f"v {x:.17g} {y:.17g} {z:.17g}"
                  for x, y, z in np.asarray(vertices).tolist()]
    else:
        lines += ["v " + " ".join(fixed(np.asarray(vertices, float).ravel(), decimals)[k:k + 3])
                  for k in range(0, 3 * len(vertices), 3)]
    lines += [f"f {a + first} {b + first} {c + first}"
              for a, b, c in np.asarray(faces).tolist()]
    return lines


def fixed(values, decimals: int) -> list[str]:
    """Each value with `decimals` places, trailing zeros and point dropped.

    Examples
    --------
    >>> fixed([1.5, 2.0, 0.333333], 3), fixed([100.4], 0)
    (['1.5', '2', '0.333'], ['100'])
    """
    text = np.char.mod(f"%.{int(decimals)}f", np.asarray(values, float))
    if decimals > 0:  # "1.500" -> "1.5", "2.000" -> "2" (and never "100" -> "1")
        text = np.char.rstrip(np.char.rstrip(text, "0"), ".")
    return text.tolist()
