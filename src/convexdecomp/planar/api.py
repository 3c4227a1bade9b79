"""decompose_planar(): images, masks, polygons (with holes), GeoJSON and WKT through the
planar engine, per connected component, into the immutable :class:`Decomposition`."""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from ..arrays import readonly
from ..cover import NODE_LIMIT
from ..directions import half_circle_directions
from ..errors import DecompositionTimeout, InputError
from ..io.readers import (
    DEFAULT_MAX_PIXELS,
    IMAGE_SUFFIXES,
    SOLID_SUFFIXES,
    VECTOR_SUFFIXES,
    as_polygonal,
    mask_to_polygons,
    read_image_mask,
    read_vector,
)
from ..memory import memory_budget, parse_memory, peak_memory_mb
from ..metrics import shape_radius
from ..options import check_options
from .cutting import snap_points
from .decomposition import Decomposition
from .engine import PolygonDecomposition, carry_back, decompose_polygon
from .result import Cut
from .run import PINCH_SNAP
from .shape import sweepable_pieces
from .simplify import EPSILON_FRACTION, simplify_within

__all__ = ["decompose_planar", "load_shape", "ShapeLike"]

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
    if isinstance(source, str):  # example:NAME or SET:FILE, as on the command line
        from ..data import resolve

        source = resolve(source)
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


def _working_tolerance(eps_abs: float, meta: dict) -> float:
    """How much boundary detail the engine may drop (a fraction of epsilon); images were
    already simplified by half a pixel when read, so below that nothing more is done."""
    tolerance = EPSILON_FRACTION * eps_abs
    return tolerance if tolerance > _traced_tolerance(meta) else 0.0


def _traced_tolerance(meta: dict) -> float:
    """The simplification an input had when read: half a pixel for images."""
    return 0.5 if meta.get("kind") == "image" else 0.0


def _simplified(shape, tolerance: float):
    if tolerance > 0:
        shape = as_polygonal(shape.simplify(tolerance, preserve_topology=True))
    return shape


def decompose_planar(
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
) -> Decomposition:
    """Cut a 2D shape into parts of concavity at most epsilon with minimal total cut
    length: :func:`convexdecomp.decompose` for 2D inputs (see it for the parameters).

    Examples
    --------
    >>> from shapely.geometry import Polygon
    >>> u = Polygon([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)])
    >>> result = decompose_planar(u, epsilon=0.06)
    >>> len(result.parts), round(result.total_cut_length, 4)  # directions are turned 1e-3 rad
    (3, 2.0)
    """
    directions = 16 if directions is None else directions
    check_options(epsilon=epsilon, epsilon_abs=epsilon_abs, directions=directions,
                  method=method, node_limit=node_limit, timeout=timeout, cost=cost,
                  parts=parts, max_memory=max_memory)
    budget = None if max_memory is None else parse_memory(max_memory)
    if epsilon_abs is None and epsilon is None:
        epsilon = 0.06
    with memory_budget(budget):
        shape, meta = load_shape(source, invert=invert, simplify=simplify,
                                 max_pixels=max_pixels)
        return _decompose_shape(shape, meta, epsilon, epsilon_abs, directions, method,
                                node_limit, simplify, timeout, cost, refine, parts)


def _decompose_shape(shape, meta, epsilon, epsilon_abs, directions, method, node_limit,
                     simplify, timeout, cost, refine, parts_mode) -> Decomposition:
    start = time.perf_counter()
    deadline = None if timeout is None else start + float(timeout)
    # The engine works in the shape's own frame (UnitFrame), where R is measured too.
    frame = UnitFrame.of(shape)
    unit = frame.to_unit(shape)
    radius = shape_radius(unit) * frame.scale
    eps_abs = float(epsilon_abs) if epsilon_abs is not None else float(epsilon) * radius
    eps_rel = eps_abs / radius
    dirs = half_circle_directions(int(directions))
    tolerance = _working_tolerance(eps_abs, meta) if simplify is None else 0.0
    options = {"method": method, "node_limit": node_limit, "deadline": deadline,
               "cost": cost, "refine": refine, "parts_mode": parts_mode}
    deviations, vertices = [0.0], 0

    parts, depth, segments, lengths, cut_dirs, sides, stats = [], [], [], [], [], [], []
    components, unit_components = shapely.get_parts(shape), shapely.get_parts(unit)
    for k in sorted(range(len(components)), key=lambda k: -unit_components[k].area):
        # The engine works on a copy without detail far below epsilon and with pinches
        # opened; its cuts are then carried back onto the component itself, where each
        # part is measured again (and bisected if the copy's slack was not enough).
        work, deviation = simplify_within(unit_components[k], tolerance / frame.scale)
        deviations.append(deviation * frame.scale)
        vertices += int(shapely.get_num_coordinates(work))
        try:
            piece, work_stats = _decompose_component(components[k], unit_components[k],
                                                     work, deviations[-1], frame, eps_abs,
                                                     dirs, radius, options)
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
        stats += [*work_stats, piece.stats]
    meta.update(simplify_tolerance=max(tolerance, _traced_tolerance(meta)),
                simplify_deviation=max(deviations),
                input_vertices=int(shapely.get_num_coordinates(shape)), vertices=vertices)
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
    solver["components"] = int(shapely.get_num_geometries(shape))
    solver["peak_memory_mb"] = peak_memory_mb()
    return Decomposition(
        shape=shape, parts=tuple(parts), cuts=cuts, epsilon=eps_rel, epsilon_abs=eps_abs,
        R=radius, seconds=seconds, solver=MappingProxyType(solver),
        part_depth=readonly(depth), graph_edges=edges, metadata=MappingProxyType(meta),
    )


def _decompose_component(component: Polygon, unit: Polygon, work, deviation: float,
                         frame: UnitFrame, eps_abs: float, dirs: np.ndarray, radius: float,
                         options: dict):
    """Parts of one connected polygon, from the engine's run on its working copy `work`
    (in `frame`, within `deviation` of `unit`, the component in `frame`, in user units;
    pinches are opened here), and the statistics of the copy's pieces when the cuts had
    to be carried back (else none).

    Everything is done in `frame`, where a shape's numbers do not depend on where it
    lies (:class:`UnitFrame`); the parts come back to the user's coordinates on the
    component's own vertices."""
    unit_radius, unit_eps = radius / frame.scale, eps_abs / frame.scale
    pieces = sweepable_pieces(work, unit_radius)
    found = [decompose_polygon(p, unit_eps, dirs, scale=unit_radius, **options)
             for p in pieces]
    if len(pieces) == 1 and pieces[0] is work and work.equals_exact(unit, 0.0):
        return frame.from_unit(found[0], component), []
    piece = carry_back(unit, found, unit_eps, dirs, scale=unit_radius,
                       reach=(4 * deviation + PINCH_SNAP * radius) / frame.scale,
                       deadline=options["deadline"],
                       hold=options["parts_mode"] == "epsilon")
    # The pieces' work counts; their deep parts are the carried parts' now.
    return frame.from_unit(piece, component), [
        {k: v for k, v in p.stats.items() if k != "deep_parts_left"} for p in found]


@dataclass(frozen=True)
class UnitFrame:
    """The frame the engine works in: the shape's bounding box's lower corner at the
    origin, and a power of two near its size as the unit.

    Map coordinates in metres sit millions of units from the origin, where a double's
    last bit is a micrometre. In this frame a shape moved by an exact offset, or scaled
    by a power of two, gives the engine the very same numbers, hence the same parts (the
    shift and the division are exact), and any other move or scale changes them by a
    rounding of R's size; every tolerance of the engine is a fraction of R.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> frame = UnitFrame.of(box(1e6, 1e6, 1e6 + 3, 1e6 + 3))
    >>> frame.scale, frame.to_unit(box(1e6, 1e6, 1e6 + 3, 1e6 + 3)).bounds
    (4.0, (0.0, 0.0, 0.75, 0.75))
    """

    origin: np.ndarray
    scale: float

    @classmethod
    def of(cls, shape) -> UnitFrame:
        x0, y0, x1, y1 = shape.bounds
        extent = max(x1 - x0, y1 - y0)
        scale = 2.0 ** math.ceil(math.log2(extent)) if extent > 0 else 1.0
        return cls(np.array([x0, y0], dtype=float), scale)

    def to_unit(self, geometry):
        return shapely.transform(geometry, lambda xy: (xy - self.origin) / self.scale)

    def from_unit(self, piece: PolygonDecomposition, component: Polygon
                  ) -> PolygonDecomposition:
        """`piece` in the user's coordinates, its parts' vertices that stand for a vertex
        of `component` put on that vertex exactly (the parts tile the input)."""
        snap = PINCH_SNAP * 1e-3 * self.scale

        def back(xy: np.ndarray) -> np.ndarray:
            xy = xy * self.scale + self.origin
            snap_points(xy, component, snap)  # in place
            return xy

        # All parts in one transform: one nearest-vertex search for all their vertices.
        parts = shapely.transform(np.array(piece.parts, dtype=object), back)
        return dataclasses.replace(
            piece, parts=list(parts),
            part_depths=piece.part_depths * self.scale,
            cut_segments=piece.cut_segments * self.scale + self.origin,
            cut_lengths=piece.cut_lengths * self.scale)


def _merge_stats(stats: list[dict], base_directions: int) -> dict:
    """Add the components' statistics up (times per stage too); gap is the largest."""
    merged: dict = {"components": len(stats), "base_directions": base_directions}
    for s in stats:
        for key, value in s.items():
            if key == "seconds":
                times = merged.setdefault("seconds", {})
                for stage, t in value.items():
                    times[stage] = times.get(stage, 0.0) + t
            elif key in ("gap", "refine_shift", "cover_rows", "cover_entries"):
                merged[key] = max(merged.get(key, 0.0), value)
            elif key == "optimal":
                merged["optimal"] = merged.get("optimal", True) and value
            else:
                merged[key] = merged.get(key, 0) + value
    return merged
