"""decompose(): the one entry point. The input picks the engine: images, masks and
polygons go to the planar engine (:mod:`convexdecomp.planar`), meshes, grids of 3 or more
dimensions and point sets to the cell engine (:mod:`convexdecomp.solid`)."""

from __future__ import annotations

import inspect
from typing import TYPE_CHECKING

from .cover import NODE_LIMIT
from .errors import ParameterError
from .io.readers import DEFAULT_MAX_PIXELS, is_solid_input
from .options import check_options

if TYPE_CHECKING:
    from .planar.api import ShapeLike, load_shape
    from .planar.decomposition import Decomposition
    from .solid.decomposition import SolidDecomposition

__all__ = ["decompose", "load_shape", "check_options"]


def __getattr__(name: str):
    # load_shape lives with the planar engine, imported on first use (start-up budget).
    if name == "load_shape":
        from .planar.api import load_shape

        return load_shape
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def decompose(
    source: ShapeLike,
    *,
    epsilon: float | None = None,
    epsilon_abs: float | None = None,
    directions: int | None = None,
    method: str = "ilp",
    node_limit: int = NODE_LIMIT,
    invert: bool = False,
    simplify: float | None = None,
    timeout: float | None = None,
    cost: str = "length",
    refine: bool = True,
    parts: str = "epsilon",
    max_pixels: int | None = DEFAULT_MAX_PIXELS,
    max_memory: int | str | None = None,
    **solid_options,
) -> Decomposition | SolidDecomposition:
    """Cut a shape into parts of concavity at most epsilon with minimal total cut length
    (2D) or area (3D and beyond).

    The engine follows the input, as on the command line: images, masks, polygons,
    GeoJSON and WKT go to the planar engine and give a :class:`Decomposition`; meshes,
    boolean grids of 3 or more dimensions and point sets go to
    :func:`~convexdecomp.decompose_solid` and give a
    :class:`~convexdecomp.solid.SolidDecomposition`. Both have ``parts``, ``hulls``,
    ``cuts``, ``graph``, ``solver``, ``to_dict()`` and ``save(path)``.

    Parameters
    ----------
    source : shapely Polygon/MultiPolygon, bool mask, (N, 2) ring or file path; or a mesh
        (file or trimesh), a bool array of 3+ dimensions, an (N, n >= 3) point array
        See :func:`load_shape` for 2D. Image coordinates are x = column, y = row.
    epsilon : float, optional
        Concavity bound as a fraction of R (default 0.06).
    epsilon_abs : float, optional
        Concavity bound in input units; give this or `epsilon`, not both.
    directions : int, optional
        Number of height-function directions on the half circle or sphere (at least 2;
        default 16 in 2D, 33 in 3D).
    method : {"ilp", "lp-greedy"}
        Exact set-cover MILP (default) or the paper's LP relaxation then greedy.
    node_limit : int
        Most branch-and-bound nodes of one set cover (default 1,000): a work limit, so
        the same input gives the same parts on any machine under any load.
    invert, max_pixels
        See :func:`load_shape`.
    simplify : float, optional
        Boundary simplification tolerance. By default boundary detail below 1 % of
        epsilon is removed (images: at least 0.5 pixel), so that the work follows
        epsilon, not the input's resolution; ``metadata`` reports the tolerance used,
        the vertex counts and the largest deviation from the input's boundary. The parts
        partition the simplified shape (``result.shape``). 0 keeps every vertex.
    cost : {"length", "minima"}
        What a cut costs: its length (the paper), or its length discounted where its ends
        sit in concave boundary (minima rule with the short-cut rule; see
        :mod:`convexdecomp.costs`). The epsilon guarantee is the same for both.
    refine : bool
        2D: after the cover, slide and turn each cut towards the concave extremes near
        its ends (the minima rule) while both parts it bounds stay within epsilon
        (:mod:`convexdecomp.planar.refine`; default). False gives the paper's cuts.
        ``solver["cuts_refined"]`` counts the cuts moved.
    parts : {"epsilon", "perceptual"}
        2D: ``"epsilon"`` (default) keeps every part within epsilon. ``"perceptual"``
        then joins neighbours across cuts that people would not make (see
        :mod:`convexdecomp.planar.perceptual`); the joined parts may exceed epsilon and
        ``part_depth`` says by how much.
    timeout : float, optional
        Seconds allowed to the whole decomposition. It is checked at the end of every
        stage of the solve-verify loop and between blocks of the long ones (mutex pairs,
        cover rows), so the run may overrun by about a block (a MILP block is capped by
        one cover's solve); then :class:`~convexdecomp.errors.DecompositionTimeout` is raised.
    max_memory : int or str, optional
        Memory budget (bytes, or ``"4G"``); arrays larger than it are refused before
        they are built, with :class:`~convexdecomp.memory.MemoryBudgetError`. Default:
        half of the machine's memory. ``solver["peak_memory_mb"]`` reports the process's
        peak.
    **solid_options
        3D only: ``epsilon_coacd``, ``resolution``, ``cell_size``, ``max_hulls``,
        ``fit`` (``"solid"``, the collision-aware default for meshes, or ``"part"``) and
        ``progress`` (a callable receiving each update; see
        :func:`~convexdecomp.decompose_solid`).

    Returns
    -------
    Decomposition

    Examples
    --------
    >>> from shapely.geometry import Polygon
    >>> u = Polygon([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)])
    >>> result = decompose(u, epsilon=0.06)
    >>> len(result.parts), round(result.total_cut_length, 4)  # directions are turned 1e-3 rad
    (3, 2.0)
    """
    if is_solid_input(source):
        return _decompose_solid(source, epsilon=epsilon, epsilon_abs=epsilon_abs,
                                directions=directions, method=method, node_limit=node_limit,
                                timeout=timeout, max_memory=max_memory, planar={
                                    "invert": invert, "simplify": simplify, "cost": cost,
                                    "refine": refine, "parts": parts,
                                    "max_pixels": max_pixels}, **solid_options)
    # Start-up budget: the planar engine (and its scipy) is loaded for 2D inputs only.
    from .planar.api import decompose_planar

    if solid_options:
        names = sorted(solid_options)
        raise ParameterError(f"{', '.join(names)} {'is' if len(names) == 1 else 'are'} for "
                             "3D inputs (meshes, grids, point sets), not for this 2D one")
    return decompose_planar(source, epsilon=epsilon, epsilon_abs=epsilon_abs,
                            directions=directions, method=method, node_limit=node_limit,
                            invert=invert, simplify=simplify, timeout=timeout, cost=cost,
                            refine=refine, parts=parts, max_pixels=max_pixels,
                            max_memory=max_memory)


def _decompose_solid(source, *, planar: dict, directions, **options):
    """decompose() of a 3D / n-D input: refuse the options only 2D has."""
    from .solid import decompose_solid

    # The 2D-only options at anything but their defaults (decompose's, which are
    # decompose_planar's: reading these does not load the planar engine).
    defaults = inspect.signature(decompose).parameters
    given = sorted(k for k, v in planar.items() if v != defaults[k].default)
    if given:
        raise ParameterError(f"{', '.join(given)} {'is' if len(given) == 1 else 'are'} for "
                             "2D inputs (images, polygons), not for this 3D one")
    return decompose_solid(source, directions=directions, **options)


