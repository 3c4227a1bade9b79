"""Checking the options of a decomposition before any work starts (both engines and the
batch runner use it)."""

from __future__ import annotations

import numpy as np

from .costs import check_cost
from .cover import METHODS, NODE_LIMIT
from .errors import ParameterError
from .memory import parse_memory

__all__ = ["check_options", "check_colliders", "PART_MODES", "SOLID_FITS", "SOLID_STRATEGIES",
           "COLLIDER_MODES"]

#: What the parts promise: every part within epsilon, or joined where people would not cut.
PART_MODES = ("epsilon", "perceptual")
#: How the 3D / n-D engine cuts a piece over the bound: planes through its deepest pocket
#: first, or the paper's mutex-pair cover first (:func:`convexdecomp.decompose_solid`).
SOLID_STRATEGIES = ("planes", "reeb")
#: What epsilon bounds in 3D / n-D: each hull's surface to the whole solid (collision-aware,
#: the default for meshes) or each hull to its own part (the paper's).
SOLID_FITS = ("solid", "part")
#: What a 3D part becomes: its hull, or a primitive where one fits ('auto'), which may
#: also cover neighbouring parts ('primitives'); the command line's choices too.
COLLIDER_MODES = ("hulls", "auto", "primitives")


def check_options(*, epsilon: float | None = None, epsilon_abs: float | None = None,
                  directions: int | None = 16, method: str = "ilp",
                  node_limit: int = NODE_LIMIT,
                  timeout: float | None = None, cost: str = "length",
                  parts: str = "epsilon", max_memory: int | str | None = None,
                  strategy: str = "planes", fit: str | None = None) -> None:
    """Raise :class:`ParameterError` naming the first option of :func:`decompose` that is bad.

    Lets a caller (the batch runner) refuse bad options before any work starts.

    Examples
    --------
    >>> check_options(epsilon=0.1)
    >>> check_options(epsilon=-1)
    Traceback (most recent call last):
    ...
    convexdecomp.errors.ParameterError: epsilon must be a positive number, got -1
    """
    if epsilon is not None and epsilon_abs is not None:
        raise ParameterError("give epsilon (a fraction of R) or epsilon_abs, not both")
    for name, value in (("epsilon", epsilon), ("epsilon_abs", epsilon_abs)):
        if value is not None and not (np.isfinite(value) and value > 0):
            raise ParameterError(f"{name} must be a positive number, got {value!r}")
    if directions is not None and (not isinstance(directions, int | np.integer)
                                   or directions < 2):
        raise ParameterError(f"directions must be an integer >= 2, got {directions!r}")
    if method not in METHODS:
        raise ParameterError(f"method {method!r} is not valid, must be one of {METHODS}")
    if not (isinstance(node_limit, int | np.integer) and node_limit > 0):
        raise ParameterError(f"node_limit must be a positive integer (branch-and-bound "
                             f"nodes of one cover), got {node_limit!r}")
    if timeout is not None and not timeout > 0:
        raise ParameterError(f"timeout must be a positive number of seconds, got {timeout!r}")
    check_cost(cost)
    if parts not in PART_MODES:
        raise ParameterError(f"parts {parts!r} is not known, must be one of "
                             f"{', '.join(PART_MODES)}")
    if strategy not in SOLID_STRATEGIES:
        raise ParameterError(f"strategy {strategy!r} is not valid, must be one of "
                             f"{SOLID_STRATEGIES}")
    if fit is not None and fit not in SOLID_FITS:
        raise ParameterError(f"fit {fit!r} is not valid, must be one of {SOLID_FITS}")
    if max_memory is not None:
        parse_memory(max_memory)


def check_colliders(colliders: str, kind: str | None = None) -> None:
    """Refuse an unknown mode, or primitives for an input that is not a mesh.

    Examples
    --------
    >>> check_colliders("auto", "mesh")
    >>> check_colliders("boxes")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    convexdecomp.errors.ParameterError: colliders 'boxes' is not valid, must be one of ...
    """
    if colliders not in COLLIDER_MODES:
        raise ParameterError(f"colliders {colliders!r} is not valid, must be one of "
                             + ", ".join(repr(m) for m in COLLIDER_MODES))
    if colliders != "hulls" and kind is not None and kind != "mesh":
        raise ParameterError(f"colliders={colliders!r} fits primitives to a mesh's parts; "
                             f"this input is a {'point set' if kind == 'points' else kind}: "
                             "give a mesh, or leave colliders='hulls'")
