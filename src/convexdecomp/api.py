"""decompose(): the one entry point. Reads the input, runs the planar engine per
connected component, and assembles the immutable :class:`Decomposition`."""

from __future__ import annotations

import time
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from .costs import check_cost
from .cover import METHODS
from .directions import half_circle_directions
from .errors import DecompositionTimeout, InputError, ParameterError
from .io.readers import (
    DEFAULT_MAX_PIXELS,
    IMAGE_SUFFIXES,
    SOLID_SUFFIXES,
    VECTOR_SUFFIXES,
    as_polygonal,
    is_solid_input,
    mask_to_polygons,
    read_image_mask,
    read_vector,
)
from .memory import memory_budget, parse_memory, peak_memory_mb
from .metrics import shape_radius
from .planar.engine import decompose_polygon
from .planar.shape import sweepable_pieces
from .planar.simplify import EPSILON_FRACTION, simplify_within
from .result import Cut, Decomposition, readonly

if TYPE_CHECKING:
    from .solid.result import SolidDecomposition

__all__ = ["decompose", "load_shape", "check_options"]

ShapeLike = Polygon | MultiPolygon | np.ndarray | str | Path


def load_shape(
    source: ShapeLike, *, invert: bool = False, simplify: float | None = None,
    max_pixels: int | None = DEFAULT_MAX_PIXELS,
) -> tuple[Polygon | MultiPolygon, dict]:
    """Turn any supported input into a valid (Multi)Polygon, with a note of where it came from.

    Parameters
    ----------
    source : shapely Polygon/MultiPolygon, (H, W) bool mask, (N, 2) ring, or path
        Paths ending in an image suffix are read as binary images, ``.geojson``/``.json``
        as GeoJSON and ``.wkt`` as WKT.
    invert : bool
        For images and masks: the shape is the zero pixels.
    simplify : float, optional
        Simplification tolerance; for images and masks in pixels (default 0.5), for
        vector input in its units (default 0: exact).
    max_pixels : int or None
        Images with more pixels are refused (default Pillow's limit, about 89 million).

    Returns
    -------
    shape, metadata

    Examples
    --------
    >>> shape, meta = load_shape(np.array([[0, 0], [2, 0], [2, 1], [0, 1]]))
    >>> shape.area, meta["kind"]
    (2.0, 'polygon')
    """
    meta: dict = {}
    if isinstance(source, str | Path):
        path = Path(source)
        suffix = path.suffix.lower()
        meta["source"] = path.name
        if suffix in VECTOR_SUFFIXES:
            meta["kind"] = "polygon"
            return _simplified(read_vector(path), simplify or 0.0), meta
        if suffix in SOLID_SUFFIXES:
            raise InputError(f"{str(path)!r} is a 3D mesh, grid or point set: use "
                             "convexdecomp.decompose_solid (the command line picks it "
                             "by itself)")
        if suffix not in IMAGE_SUFFIXES:
            raise InputError(
                f"cannot tell the format of {str(path)!r} from its suffix {suffix!r}; use one "
                f"of {', '.join(IMAGE_SUFFIXES + VECTOR_SUFFIXES)}"
            )
        source = read_image_mask(path, invert=invert, max_pixels=max_pixels)
        invert = False
    if isinstance(source, Polygon | MultiPolygon):
        meta["kind"] = "polygon"
        return _simplified(as_polygonal(source), simplify or 0.0), meta
    array = np.asarray(source)
    is_ring = array.ndim == 2 and array.shape[1] == 2 and array.dtype != bool
    if is_ring and array.dtype.kind in "fiu":
        meta["kind"] = "polygon"
        return _simplified(as_polygonal(Polygon(array)), simplify or 0.0), meta
    if array.ndim == 2 and array.dtype.kind in "biu":
        mask = array.astype(bool)
        meta["kind"] = "image"
        meta["image_shape"] = list(mask.shape)
        tolerance = 0.5 if simplify is None else simplify
        return mask_to_polygons(~mask if invert else mask, simplify=tolerance), meta
    raise InputError(
        f"cannot use an input of type {type(source).__name__} with shape "
        f"{getattr(array, 'shape', None)}; give a shapely Polygon, a 2D boolean mask, an "
        "(N, 2) coordinate array or a file path"
    )


def _follow_epsilon(shape, tolerance: float, meta: dict):
    """Drop boundary detail below `tolerance` (a fraction of epsilon), noting in `meta`
    what was done; images were already simplified by half a pixel when read."""
    already = 0.5 if meta.get("kind") == "image" else 0.0
    vertices = int(shapely.get_num_coordinates(shape))
    if tolerance > already:
        shape, deviation = simplify_within(shape, tolerance)
        meta.update(simplify_tolerance=tolerance, simplify_deviation=deviation)
    else:
        meta.update(simplify_tolerance=already)
    meta.update(input_vertices=vertices, vertices=int(shapely.get_num_coordinates(shape)))
    return shape


def _simplified(shape, tolerance: float):
    if tolerance > 0:
        shape = as_polygonal(shape.simplify(tolerance, preserve_topology=True))
    return shape


def check_options(*, epsilon: float | None = None, epsilon_abs: float | None = None,
                  directions: int | None = 16, method: str = "ilp", time_limit: float = 2.0,
                  timeout: float | None = None, cost: str = "length",
                  max_memory: int | str | None = None) -> None:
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
    if not time_limit > 0:
        raise ParameterError(f"time_limit must be positive, got {time_limit!r}")
    if timeout is not None and not timeout > 0:
        raise ParameterError(f"timeout must be a positive number of seconds, got {timeout!r}")
    check_cost(cost)
    if max_memory is not None:
        parse_memory(max_memory)



def decompose(
    source: ShapeLike,
    *,
    epsilon: float | None = None,
    epsilon_abs: float | None = None,
    directions: int | None = None,
    method: str = "ilp",
    time_limit: float = 2.0,
    invert: bool = False,
    simplify: float | None = None,
    timeout: float | None = None,
    cost: str = "length",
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
    time_limit : float
        Seconds allowed to each MILP block.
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
    timeout : float, optional
        Seconds allowed to the whole decomposition. It is checked at the end of every
        stage of the solve-verify loop and between blocks of the long ones (mutex pairs,
        cover rows), so the run may overrun by about a block (a MILP block is capped by
        `time_limit`); then :class:`~convexdecomp.errors.DecompositionTimeout` is raised.
    max_memory : int or str, optional
        Memory budget (bytes, or ``"4G"``); arrays larger than it are refused before
        they are built, with :class:`~convexdecomp.memory.MemoryBudgetError`. Default:
        half of the machine's memory. ``solver["peak_memory_mb"]`` reports the process's
        peak.
    **solid_options
        3D only: ``epsilon_coacd``, ``resolution``, ``cell_size``, ``max_hulls`` (see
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
                                directions=directions, method=method, time_limit=time_limit,
                                timeout=timeout, max_memory=max_memory, planar={
                                    "invert": invert, "simplify": simplify, "cost": cost,
                                    "max_pixels": max_pixels}, **solid_options)
    if solid_options:
        names = sorted(solid_options)
        raise ParameterError(f"{', '.join(names)} {'is' if len(names) == 1 else 'are'} for "
                             "3D inputs (meshes, grids, point sets), not for this 2D one")
    directions = 16 if directions is None else directions
    check_options(epsilon=epsilon, epsilon_abs=epsilon_abs, directions=directions,
                  method=method, time_limit=time_limit, timeout=timeout, cost=cost,
                  max_memory=max_memory)
    budget = None if max_memory is None else parse_memory(max_memory)
    if epsilon_abs is None and epsilon is None:
        epsilon = 0.06
    with memory_budget(budget):
        shape, meta = load_shape(source, invert=invert, simplify=simplify,
                                 max_pixels=max_pixels)
        return _decompose_shape(shape, meta, epsilon, epsilon_abs, directions, method,
                                time_limit, simplify, timeout, cost)


def _decompose_solid(source, *, planar: dict, directions, **options):
    """decompose() of a 3D / n-D input: refuse the options only 2D has."""
    from .solid import decompose_solid

    defaults = {"invert": False, "simplify": None, "cost": "length",
                "max_pixels": DEFAULT_MAX_PIXELS}
    given = sorted(k for k, v in planar.items() if v != defaults[k])
    if given:
        raise ParameterError(f"{', '.join(given)} {'is' if len(given) == 1 else 'are'} for "
                             "2D inputs (images, polygons), not for this 3D one")
    return decompose_solid(source, directions=33 if directions is None else directions,
                           **options)


def _decompose_shape(shape, meta, epsilon, epsilon_abs, directions, method, time_limit,
                     simplify, timeout, cost) -> Decomposition:
    start = time.perf_counter()
    deadline = None if timeout is None else start + float(timeout)
    radius = shape_radius(shape)
    eps_abs = float(epsilon_abs) if epsilon_abs is not None else float(epsilon) * radius
    if simplify is None:
        shape = _follow_epsilon(shape, EPSILON_FRACTION * eps_abs, meta)
        radius = shape_radius(shape)
        if epsilon_abs is None:
            eps_abs = float(epsilon) * radius
    eps_rel = eps_abs / radius
    dirs = half_circle_directions(int(directions))

    parts, depth, segments, lengths, cut_dirs, sides, stats = [], [], [], [], [], [], []
    for component in sweepable_pieces(shape, radius):
        try:
            piece = decompose_polygon(component, eps_abs, dirs, scale=radius, method=method,
                                      time_limit=time_limit, deadline=deadline, cost=cost)
        except DecompositionTimeout as exc:
            raise DecompositionTimeout(
                f"not finished within timeout={timeout:g} s ({exc}); raise the timeout or "
                "epsilon") from None
        sides.append(piece.cut_sides + len(parts))  # part ids across all components
        parts += piece.parts
        depth.append(piece.part_depths)
        segments.append(piece.cut_segments)
        lengths.append(piece.cut_lengths)
        cut_dirs.append(piece.cut_directions)
        stats.append(piece.stats)
    segments = np.concatenate(segments)
    lengths = np.concatenate(lengths)
    cut_dirs = np.concatenate(cut_dirs)
    depth = np.concatenate(depth) / radius
    edges = tuple(
        (int(min(a, b)), int(max(a, b)), k)
        for k, (a, b) in enumerate(np.concatenate(sides).tolist())
    )
    seconds = time.perf_counter() - start
    cuts = tuple(
        Cut(segment=readonly(s), length=float(n), direction=readonly(d))
        for s, n, d in zip(segments, lengths, cut_dirs, strict=True)
    )
    solver = _merge_stats(stats, int(directions))
    solver["peak_memory_mb"] = peak_memory_mb()
    return Decomposition(
        shape=shape, parts=tuple(parts), cuts=cuts, epsilon=eps_rel, epsilon_abs=eps_abs,
        R=radius, seconds=seconds, solver=MappingProxyType(solver),
        part_depth=readonly(depth), graph_edges=edges, metadata=MappingProxyType(meta),
    )


def _merge_stats(stats: list[dict], base_directions: int) -> dict:
    """Add the components' statistics up (times per stage too); gap is the largest."""
    merged: dict = {"components": len(stats), "base_directions": base_directions}
    for s in stats:
        for key, value in s.items():
            if key == "seconds":
                times = merged.setdefault("seconds", {})
                for stage, t in value.items():
                    times[stage] = times.get(stage, 0.0) + t
            elif key == "gap":
                merged["gap"] = max(merged.get("gap", 0.0), value)
            elif key == "optimal":
                merged["optimal"] = merged.get("optimal", True) and value
            else:
                merged[key] = merged.get(key, 0) + value
    return merged
