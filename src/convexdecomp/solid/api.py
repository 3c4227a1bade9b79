"""decompose_solid(): meshes, n-D boolean grids and point sets through the cell engine."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from types import MappingProxyType
from typing import NamedTuple

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from ..arrays import groups
from ..cells.concavity import SolidField
from ..cells.engine import decompose_cells, live_cuts, recut_parts
from ..cells.graph import CellGraph
from ..cover import NODE_LIMIT
from ..directions import half_sphere_directions
from ..errors import DecompositionTimeout, InputError, ParameterError
from ..io.readers import SOLID_SUFFIXES, check_finite, is_solid_input
from ..memory import memory_budget, parse_memory, peak_memory_mb
from ..options import check_colliders, check_options
from .colliders import fit_colliders, simplify_hull_colliders
from .decomposition import SolidDecomposition
from .disjoint import check_disjoint, disjoint_hulls
from .hull_merge import SolidDistance, check_hulls, merge_hulls
from .hulls import TrianglesByCell, cell_lookup, cell_part_hulls, mesh_part_hulls, point_part_hulls
from .lattice import (
    AXIS_GRID,
    ShapeFrame,
    cell_size_rule,
    grid_extent,
    point_lattice,
    pool_grid,
    shape_axes,
)
from .mass import mesh_mass_properties
from .own_hull import MAX_PIECES, MAX_TRIANGLES, own_hulls_within
from .result import SolidCut
from .voxels import closed_surface, load_mesh, solid_centroid, voxelize

__all__ = ["decompose_solid", "is_solid_input", "SOLID_SUFFIXES", "SolidProgress"]


class SolidProgress(NamedTuple):
    """Where a :func:`decompose_solid` run is, for its `progress` callback."""

    #: ``"cutting"`` while parts are measured and cut, ``"hulls"`` while the hulls are
    #: built, checked on the mesh and joined.
    stage: str
    #: Parts finished, and pieces still to measure (cutting).
    parts: int
    pending: int
    #: The worst concavity left, as a fraction of R (while cutting: the largest of the
    #: pieces to go, by their parent's, or of the parts done when none is left).
    worst: float

#: Below this many cells of concavity left to a part on the lattice, the result says
#: that epsilon is too fine for it (the lattice measures concavity to about half a cell).
LATTICE_WARNING_CELLS = 1.5
#: Meshes: the most hull pieces the fast path's first proof may hold at once when its
#: bound is below the asked one (epsilon_coacd in the user's frame); the one at the
#: whole bound gets own_hull.MAX_PIECES.
FIRST_PIECES = 1 << 8
#: Meshes: a part must be within epsilon with this many cells to spare. The solid's cells
#: include those the surface passes through, whose centres lie up to about a cell
#: outside it, so the lattice sees each hull up to about a cell closer to the part than
#: the mesh is.
SLACK_CELLS = 1.0
#: Meshes: rounds of cutting again the parts whose hulls, measured on the mesh, stray
#: further than epsilon although the lattice measured them within it.
RECUT_ROUNDS = 2


def decompose_solid(
    source,
    *,
    epsilon: float | None = None,
    epsilon_abs: float | None = None,
    epsilon_coacd: float | None = None,
    resolution: int | None = None,
    cell_size: float = 1.0,
    directions: int | None = 33,
    method: str = "ilp",
    node_limit: int = NODE_LIMIT,
    timeout: float | None = None,
    max_hulls: int | None = None,
    max_memory: int | str | None = None,
    strategy: str = "planes",
    progress: Callable[[SolidProgress], None] | None = None,
    fit: str | None = None,
    colliders: str = "hulls",
    disjoint: bool = False,
) -> SolidDecomposition:
    """Cut a 3D solid, a point set or an n-D grid into parts of concavity at most epsilon.

    Parameters
    ----------
    source : mesh path, trimesh.Trimesh, bool array (n >= 3 dims), (N, n) points, or a
        ``.npy`` / ``.xyz`` path
        Meshes (OBJ, STL, PLY, OFF, GLB, GLTF; scenes are joined) are voxelised
        (:mod:`convexdecomp.solid.voxels`). A boolean array is a grid of cells of side
        `cell_size`; a float array is a point set, the solid its samples fill. Grids finer
        than the cell size rule and point sets are put on that lattice
        (:mod:`convexdecomp.solid.lattice`; ``metadata`` has the cell size and its rule).
    epsilon : float, optional
        Concavity bound as a fraction of R (largest distance from the centroid to the
        shape); default 0.06.
    epsilon_abs : float, optional
        The bound in input units.
    epsilon_coacd : float, optional
        The bound in CoACD's convention: units in which the mesh's longest bounding-box
        side is 2 (CoACD's default threshold is 0.05). Meshes: the box along the mesh's
        own axes (:func:`~convexdecomp.solid.lattice.shape_axes`), the same however the
        mesh is turned, or the bounding box where that is shorter (so no hull strays
        further than CoACD's threshold allows in the user's frame).
    resolution : int, optional
        Meshes: cells along the longest bounding-box side; by default 120, whatever
        epsilon (a larger epsilon then cuts the same pieces and stops sooner). Grids and
        point sets: the cell size is epsilon / 3, with at most 120 cells along the longest
        side (the result's metadata says which applied); a finer grid is pooled to that
        size, blocks of k^n cells becoming one (``metadata["pool"]``), and the result's
        cells are the pooled ones.
    cell_size : float
        Side of a grid cell (boolean arrays).
    directions : int, optional
        Height-function directions on the half sphere (33 in 3D, as in the paper; None:
        the same).
    method, node_limit, timeout, max_memory
        As in :func:`convexdecomp.decompose`.
    max_hulls : int, optional
        Join the touching parts whose union is least concave until at most this many
        remain (the concavity this costs is in ``part_concavity``).
    strategy : {"planes", "reeb"}
        How a part over epsilon is cut: ``"planes"`` (default) by the plane through its
        deepest pocket that leaves the least concave pieces, the paper's cover where no
        plane splits it; ``"reeb"`` the paper's way first (the cover of the mutex pairs
        of 33 directions), a plane where it finds no pair.
    progress : callable, optional
        Called with a :class:`SolidProgress` after every piece is measured and at each
        stage after the cutting (the command line draws it as one line on a terminal).
    fit : {"solid", "part"}, optional
        What epsilon bounds. ``"solid"`` (the default for meshes; collision-aware): no
        hull's surface lies more than epsilon from the solid, and the hulls cover the
        solid; a hull may cover a neighbour's volume. ``"part"`` (the default for grids
        and point sets; the paper's): every hull is within epsilon of its own part.
        The joins and the splits are judged by the same measure.
    colliders : {"hulls", "auto", "primitives"}
        Meshes: ``"auto"`` puts the best fitting box, sphere, capsule or cylinder on each
        part where one meets the hulls' bound (within epsilon of the solid, covering the
        part within epsilon), the hull elsewhere; ``"primitives"`` also joins touching
        parts one primitive covers. The result's ``colliders`` say which kind each is,
        with its parameters (:mod:`convexdecomp.solid.primitives`). Default ``"hulls"``:
        no primitives, ``colliders`` empty.
    disjoint : bool
        Meshes: clip overlapping hulls apart by a plane between their parts wherever
        that keeps the fit (:mod:`convexdecomp.solid.disjoint`); the overlap left is
        ``result.overlap_volume`` and ``metadata["disjoint"]``. Default False.

    Returns
    -------
    SolidDecomposition
        A watertight mesh shown within epsilon of its own hull (or its closed pieces of
        theirs) with ``fit="solid"`` and ``colliders="hulls"`` is those hulls at once,
        without a lattice (:mod:`convexdecomp.solid.own_hull`): ``metadata["own_hull"]``,
        no cells or cuts.

    Examples
    --------
    >>> block = np.zeros((16, 4, 12), bool)
    >>> block[:, :, :4] = True; block[:4, :, 4:] = True; block[12:, :, 4:] = True  # a U
    >>> result = decompose_solid(block, epsilon_abs=2.0)
    >>> result.n_parts, bool(result.max_concavity * result.R <= 2.0)
    (3, True)
    """
    directions = 33 if directions is None else directions
    given = [v for v in (epsilon, epsilon_abs, epsilon_coacd) if v is not None]
    if len(given) > 1:
        raise ParameterError("give one of epsilon, epsilon_abs and epsilon_coacd")
    if epsilon_coacd is not None and not (np.isfinite(epsilon_coacd) and epsilon_coacd > 0):
        raise ParameterError(f"epsilon_coacd must be a positive number, got {epsilon_coacd!r}")
    check_options(epsilon=epsilon, epsilon_abs=epsilon_abs, directions=directions,
                  method=method, node_limit=node_limit, timeout=timeout,
                  max_memory=max_memory, strategy=strategy, fit=fit)
    check_colliders(colliders)
    check_disjoint(disjoint)
    if resolution is not None and not (isinstance(resolution, int | np.integer)
                                       and 8 <= resolution <= 1024):
        raise ParameterError(f"resolution must be an integer from 8 to 1024 cells, got "
                             f"{resolution!r}")
    if max_hulls is not None and not (isinstance(max_hulls, int | np.integer)
                                      and max_hulls >= 1):
        raise ParameterError(f"max_hulls must be a positive integer, got {max_hulls!r}")
    with memory_budget(None if max_memory is None else parse_memory(max_memory)):
        return _decompose_solid(source, epsilon, epsilon_abs, epsilon_coacd, resolution,
                                cell_size, directions, method, node_limit, timeout,
                                max_hulls, strategy, progress, fit, colliders, disjoint)


def _decompose_solid(source, epsilon, epsilon_abs, epsilon_coacd, resolution, cell_size,
                     directions, method, node_limit, timeout, max_hulls, strategy,
                     progress, fit, colliders="hulls", disjoint=False) -> SolidDecomposition:
    start = time.perf_counter()
    deadline = None if timeout is None else start + float(timeout)
    kind, data = _read(source)
    check_colliders(colliders, kind)
    check_disjoint(disjoint, kind)
    fit = fit or ("solid" if kind == "mesh" else "part")
    meta: dict = {"kind": kind, "fit": fit, "colliders": colliders}
    fitted: tuple = ()
    frame = None
    if kind == "mesh":
        # Everything is done in the shape's own frame (ShapeFrame): the same numbers
        # wherever the mesh lies and however it is turned; the result comes back to the
        # user's at the end. epsilon_coacd is then a fraction of the shape's own box too,
        # or of the user's where that is shorter (_coacd_side).
        user_mesh = data
        fast = (fit == "solid" and colliders == "hulls" and not disjoint
                and len(user_mesh.faces) <= MAX_TRIANGLES)
        if fast:
            watertight, wound = closed_surface(user_mesh)  # the frame keeps the faces
            fast = watertight
        if fast:
            # The convex fast path, first in the user's frame at a bound at most the
            # asked one (the shape's frame costs more than the whole test): a mesh
            # shown within epsilon of its own hull is that hull, without a lattice
            # (own_hull.py: a proof over the whole hull surface, not a sample; the
            # collision-aware fit alone, which bounds the hull's surface, not its inside).
            low, user_radius = _fast_bound(user_mesh, wound, epsilon, epsilon_abs,
                                           epsilon_coacd)
            # Little room to spare at a lower bound (epsilon_coacd: the frame's box may
            # be longer) makes a long proof: it is given few pieces, the whole bound in
            # the frame gets them all.
            found = own_hulls_within(user_mesh, low, wound, MAX_PIECES
                                     if epsilon_coacd is None else FIRST_PIECES)
            if found is not None:
                return _own_hull_result(found, low, user_radius, meta, user_mesh,
                                        directions, strategy, progress, start)
        frame = ShapeFrame.of(np.asarray(user_mesh.vertices),
                              shape_axes(user_mesh.vertices, user_mesh.faces))
        mesh = _mesh_in(user_mesh, frame)
        sides = np.ptp(mesh.vertices, axis=0)
        watertight, wound = closed_surface(mesh)
        centre = solid_centroid(mesh) if wound else None
        radius = _radius(mesh.vertices, mesh.vertices.mean(axis=0) if centre is None
                         else centre)
    elif kind == "grid":
        if data.ndim < 3 or not data.any():  # CellGraph.from_mask says why
            CellGraph.from_mask(data)
        radius, _, sides = grid_extent(data, float(cell_size))
    else:
        sides = np.ptp(data, axis=0)
        radius = _radius(data, data.mean(axis=0))
    extent = float(np.max(sides))
    if not (extent > 0 and radius > 0):
        raise InputError("the shape has no extent (all its points coincide): nothing to cut")
    unit = 1.0 if frame is None else frame.scale
    # `cut_eps` is the bound the lattice and the cuts take, `eps_abs` the one the hulls
    # are held to. They differ for epsilon_coacd on a mesh alone: the cuts read the
    # shape's own box (the same in every pose), the hulls the user's where that is
    # shorter (_coacd_side), by the recuts and joins that hold them to the bound anyway.
    if epsilon_abs is not None:
        cut_eps = eps_abs = float(epsilon_abs) / unit
    elif epsilon_coacd is not None:
        cut_eps = eps_abs = float(epsilon_coacd) * extent / 2
        if frame is not None:
            eps_abs = float(epsilon_coacd) * _coacd_side(extent, user_mesh, unit) / 2
    else:
        cut_eps = eps_abs = (0.06 if epsilon is None else float(epsilon)) * radius

    if kind == "mesh" and fast and eps_abs * unit > low * (1 + 1e-9):
        # The fast path again at the whole bound (epsilon_coacd on the shape's box).
        found = own_hulls_within(mesh, eps_abs, wound)
        if found is not None:
            result = _own_hull_result(found, eps_abs, radius, meta, user_mesh,
                                      directions, strategy, progress, start)
            return replace(_to_user(result, frame), seconds=time.perf_counter() - start)
    slack = 0.0
    if kind == "mesh":
        if resolution is not None:
            h, rule = extent / resolution, f"resolution {resolution} (given)"
        else:
            h, rule = cell_size_rule(sides, cut_eps, shape_lattice=True)
        grid = voxelize(mesh, h, (watertight, wound))
        graph = CellGraph.from_mask(grid.mask, h, grid.origin)
        origin, shape = grid.origin, grid.mask.shape
        slack = SLACK_CELLS * h
        meta.update(inside_test=grid.inside_test, watertight=watertight)
    elif kind == "grid":
        h, rule = cell_size_rule(sides, eps_abs, float(cell_size), "the grid's own cells "
                                 "(coarser than epsilon / 3)")
        pool = max(1, int(np.floor(h / float(cell_size) + 1e-9)))
        h = pool * float(cell_size)
        mask = pool_grid(data, pool)
        graph = CellGraph.from_mask(mask, h)
        origin, shape = np.zeros(data.ndim), mask.shape
        if pool > 1:  # the pooled solid holds the grid's and is up to a cell larger
            slack = SLACK_CELLS * h
            meta.update(pool=pool, input_shape=list(data.shape))
    else:
        lattice = point_lattice(data, eps_abs)
        h, rule = lattice.cell_size, lattice.rule
        graph = CellGraph.from_mask(lattice.mask, h, lattice.origin)
        origin, shape = lattice.origin, lattice.mask.shape
        meta.update(spacing=lattice.spacing, points=len(data))
    meta.update(cell_size=h, cell_size_rule=rule, cells=int(len(graph.points)))
    free = (eps_abs - slack) / h  # cells of concavity a part may have on the lattice
    if free < LATTICE_WARNING_CELLS:
        meta["warning"] = (
            f"epsilon leaves {free:.1f} cells of concavity on this lattice (cell size "
            f"{h * unit:.4g}: {rule}); finer concavity cannot be seen, so expect many small parts; "
            "raise epsilon or the resolution")
    dirs = half_sphere_directions(graph.dim, int(directions))
    field = SolidField.of(graph) if fit == "solid" else None

    def report(stage: str, parts: int, pending: int, worst: float) -> None:
        if progress is not None:
            progress(SolidProgress(stage, parts, pending, worst / radius))

    try:
        cells = decompose_cells(graph, cut_eps, dirs, method=method, node_limit=node_limit,
                                deadline=deadline, max_parts=max_hulls, slack=slack,
                                strategy=strategy, field=field,
                                progress=lambda *done: report("cutting", *done))
    except DecompositionTimeout as exc:
        raise DecompositionTimeout(f"not finished within timeout={timeout:g} s ({exc}); "
                                   "raise the timeout, epsilon or the cell size") from None
    part_of, concavity, cell_cuts = cells.part_of, cells.concavity, cells.cuts
    cell_ids, points = graph.grid_index, graph.points
    if kind == "mesh":
        samples = grid.samples
        sample_cell = cell_lookup(graph.grid_index, shape, origin, h, samples)
        solid = (_solid_distance(graph, samples, sample_cell, None if watertight else mesh)
                 if fit == "solid" else None)
        recut = 0
        near_cut = TrianglesByCell(mesh, graph)  # once for every round: a pass over the mesh
        for round_ in range(RECUT_ROUNDS + 1):
            report("hulls", int(part_of.max()) + 1, 0, float(np.max(concavity)))
            hulls, part_points, part_own = mesh_part_hulls(
                mesh, samples, sample_cell, part_of, cell_cuts, graph, with_points=True,
                near_cut=near_cut)
            lattice = concavity
            hulls, concavity, rebuilt = check_hulls(hulls, part_points, part_own, concavity,
                                                    eps_abs, margin=h / 2, solid=solid)
            over = np.nonzero(concavity > eps_abs)[0]
            if max_hulls is not None or not len(over) or round_ == RECUT_ROUNDS:
                break
            # The lattice under-measured these parts: cut them again, held tighter by
            # the difference it missed (to half of epsilon at most), and at least below
            # what the lattice measured of them, so that each is cut.
            recut += len(over)
            missed = np.minimum(slack + (concavity - lattice)[over], eps_abs / 2)
            missed = np.maximum(missed, eps_abs - 0.99 * lattice[over])
            part_of, concavity, cell_cuts = recut_parts(
                graph, part_of, lattice, cell_cuts, over, missed, eps_abs, dirs, method=method,
                node_limit=node_limit, deadline=deadline, strategy=strategy, field=field)
        cells.stats.update(hulls_rebuilt=rebuilt, recut_parts=recut)
        if max_hulls is None and len(hulls) > 1:
            report("hulls", len(hulls), 0, float(np.max(concavity)))
            a, b = part_of[graph.edges[:, 0]], part_of[graph.edges[:, 1]]
            hulls, concavity, group = merge_hulls(
                hulls, part_points, concavity, np.column_stack([a, b])[a != b], eps_abs,
                margin=h / 2, solid=solid)
            cells.stats["hull_joins"] = int(len(group) - group.max() - 1)
            part_of = group[part_of]
            cell_cuts = live_cuts(cell_cuts, part_of)
        else:
            group = np.arange(len(hulls))
        mass = mesh_mass_properties(user_mesh) if watertight else None
        if mass is not None:
            meta["mass_properties"] = mass
        if disjoint:  # before the colliders: a part left a hull gets the clipped one
            hulls, concavity, meta["disjoint"] = disjoint_hulls(
                hulls, part_points, part_own, group, concavity, cell_cuts, part_of,
                eps_abs, h, solid)
        if colliders != "hulls":
            report("colliders", len(hulls), 0, float(np.max(concavity)))
            members = groups(group, len(hulls))
            own = [np.concatenate([part_points[i][part_own[i]] for i in m]) for m in members]
            every = [np.concatenate([part_points[i] for i in m]) for m in members]
            a, b = part_of[graph.edges[:, 0]], part_of[graph.edges[:, 1]]
            fitted = fit_colliders(colliders, hulls, own, concavity,
                                   np.column_stack([a, b])[a != b], eps_abs, eps_abs - h / 2,
                                   solid=solid, part_points=every)
            if not disjoint:  # the fewest corners within the bound (they grow: not disjoint)
                fitted, hulls, concavity = simplify_hull_colliders(
                    fitted, hulls, concavity, eps_abs, eps_abs - h / 2, solid, every)
            cells.stats["primitives"] = sum(c.is_primitive for c in fitted)
    elif kind == "grid":
        hulls = cell_part_hulls(graph.points, part_of, h)
    else:  # a point set: the parts and hulls of its own points
        cuts_part_of = part_of
        part_of = part_of[cell_lookup(graph.grid_index, shape, origin, h, data,
                                      lattice.point_cell)]
        cell_ids, points = np.empty((0, graph.dim), dtype=np.int64), data
        hulls = point_part_hulls(data, part_of)
    labels = cuts_part_of if kind == "points" else part_of
    sides = [_cut_sides(c, labels) for c in cell_cuts]
    cuts = tuple(_solid_cut(c, pairs, counts, graph)
                 for c, (pairs, counts) in zip(cell_cuts, sides, strict=True))
    # Every pair of parts a cut lies between (one plane can part a base from two arms).
    edges = tuple((a, b, k) for k, (pairs, _) in enumerate(sides)
                  for a, b in pairs.tolist() if a != b)
    solver = {**cells.stats, "directions": int(directions), "strategy": strategy, "fit": fit,
              "peak_memory_mb": peak_memory_mb()}
    result = SolidDecomposition(
        epsilon=eps_abs / radius, epsilon_abs=eps_abs, R=radius,
        seconds=time.perf_counter() - start, cells=cell_ids, points=points, part_of=part_of,
        cell_size=graph.cell_size, origin=np.asarray(origin, dtype=float),
        grid_shape=tuple(shape) if kind != "points" else (), cuts=cuts,
        part_concavity=concavity / radius, hulls=tuple(hulls), graph_edges=edges,
        solver=MappingProxyType(solver), metadata=MappingProxyType(meta),
        colliders=fitted)
    if frame is None:
        return result
    return replace(_to_user(result, frame), seconds=time.perf_counter() - start)


def _fast_bound(user_mesh, wound: bool, epsilon, epsilon_abs, epsilon_coacd
                ) -> tuple[float, float]:
    """A bound at most the one the hulls are held to, in the user's units, from the
    mesh as given (no frame), and R. epsilon_coacd reads the shape's box there, whose
    longest side is at least the bounding box's over sqrt(3) (its diagonal is at least
    the shape's diameter), or the user's where shorter (:func:`_coacd_side`)."""
    vertices = np.asarray(user_mesh.vertices, dtype=float)
    centre = solid_centroid(user_mesh) if wound else None
    radius = _radius(vertices, vertices.mean(axis=0) if centre is None else centre)
    if epsilon_abs is not None:
        return float(epsilon_abs), radius
    if epsilon_coacd is not None:
        side = float(np.ptp(vertices, axis=0).max()) / np.sqrt(3.0)
        return float(epsilon_coacd) * side / 2 * (1 - 1e-6), radius  # below any rounding
    return (0.06 if epsilon is None else float(epsilon)) * radius, radius


def _own_hull_result(found: list, eps_abs: float, radius: float, meta: dict, user_mesh,
                     directions: int, strategy: str, progress, start: float
                     ) -> SolidDecomposition:
    """The result of a mesh whose pieces are within `eps_abs` of their own hulls
    (`found`: (hull, stray) per part): those hulls, no lattice (no cells, cuts or cell
    size: ``metadata["own_hull"]``)."""
    if progress is not None:
        progress(SolidProgress("hulls", len(found), 0, max(s for _, s in found) / radius))
    meta.update(own_hull=True, watertight=True, cell_size=0.0, cells=0,
                cell_size_rule="none: the mesh is within epsilon of its own hull")
    mass = mesh_mass_properties(user_mesh)
    if mass is not None:
        meta["mass_properties"] = mass
    solver = {"rounds": 0, "own_hull": True, "directions": int(directions),
              "strategy": strategy, "fit": meta["fit"], "peak_memory_mb": peak_memory_mb()}
    return SolidDecomposition(
        epsilon=eps_abs / radius, epsilon_abs=eps_abs, R=radius,
        seconds=time.perf_counter() - start, cells=np.empty((0, 3), dtype=np.int64),
        points=np.empty((0, 3)), part_of=np.empty(0, dtype=np.int64), cell_size=0.0,
        origin=np.zeros(3), grid_shape=(), cuts=(),
        part_concavity=np.array([s for _, s in found]) / radius,
        hulls=tuple(h for h, _ in found), graph_edges=(), solver=MappingProxyType(solver),
        metadata=MappingProxyType(meta))


#: A mesh's vertices in its frame are rounded to this fraction of the unit (about 1e-12
#: of its size, far below any tolerance), so that a machined part turned and turned back
#: by its own axes has its faces on the very numbers it had as given (a face on a cell
#: centre stays on it, not 1e-16 to one side or the other).
FRAME_GRID = 2.0**-40


def _coacd_side(extent: float, user_mesh, unit: float) -> float:
    """The side epsilon_coacd is a fraction of (over 2): the longest side of the shape's
    own box (`extent`, the same in every pose), or of the user's bounding box where that
    is shorter (CoACD's convention: a hull may then stray no further than CoACD's
    threshold allows in the user's frame; an elbow's principal box runs along its chord,
    36 % longer than the box it came in). The user's side is rounded to
    :data:`~convexdecomp.solid.lattice.AXIS_GRID` of the frame's unit, so that the mesh
    moved anywhere reads the same number."""
    user = float(np.ptp(np.asarray(user_mesh.vertices), axis=0).max()) / unit
    user = round(user / AXIS_GRID) * AXIS_GRID
    return user if user < extent - AXIS_GRID else extent


def _mesh_in(mesh, frame: ShapeFrame):
    """`mesh` in `frame`, rounded to :data:`FRAME_GRID` (a new Trimesh: the caller's is
    not changed)."""
    import trimesh

    unit = np.round(frame.to_unit(mesh.vertices) / FRAME_GRID) * FRAME_GRID  # exact steps
    return trimesh.Trimesh(unit, np.asarray(mesh.faces), process=False)


def _to_user(result: SolidDecomposition, frame: ShapeFrame) -> SolidDecomposition:
    """A result found in `frame`, in the user's coordinates: points, hulls, cuts,
    colliders and lengths; the lattice's axes are ``metadata["lattice_axes"]`` (rows, in
    the user's coordinates) when they are not the user's."""
    import trimesh

    k = frame.scale
    hulls = tuple(None if h is None else trimesh.Trimesh(
        frame.to_user(h.vertices), np.asarray(h.faces), process=False) for h in result.hulls)
    cuts = []
    for c in result.cuts:
        normal = frame.direction_to_user(c.normal)
        cuts.append(replace(c, normal=normal, offset=float(c.offset * k + c.normal @ frame.corner),
                            area=c.area * k * k, polygon=frame.to_user(c.polygon)
                            if len(c.polygon) else c.polygon.copy()))
    colliders = tuple(replace(c, centre=frame.to_user(c.centre[None])[0],
                              rotation=frame.direction_to_user(c.rotation.T).T,
                              half_extents=c.half_extents * k, radius=c.radius * k,
                              half_height=c.half_height * k, stray=c.stray * k)
                      for c in result.colliders)
    meta = dict(result.metadata)
    meta["cell_size"] = meta["cell_size"] * k
    report = meta.get("disjoint")
    if hasattr(report, "overlap_before"):  # volumes: the cube of the unit
        meta["disjoint"] = replace(report, overlap_before=report.overlap_before * k**3,
                                   overlap_volume=report.overlap_volume * k**3,
                                   kept=tuple((a, b, v * k**3) for a, b, v in report.kept))
    if frame.turned:
        meta["lattice_axes"] = frame.rotation.tolist()
    return replace(result, epsilon_abs=result.epsilon_abs * k, R=result.R * k,
                   points=frame.to_user(result.points), cell_size=result.cell_size * k,
                   origin=frame.to_user(result.origin[None])[0], cuts=tuple(cuts),
                   hulls=hulls, colliders=colliders, metadata=MappingProxyType(meta))


def _solid_distance(graph: CellGraph, samples: np.ndarray, sample_cell: np.ndarray,
                    mesh=None) -> SolidDistance:
    """The mesh's solid for the collision-aware checks: its surface samples, and the
    cells the surface does not pass through (every face on a solid cell, no sample).

    With `mesh` (an open one: its solid is what the winding number says), the solid
    cells without a sample next to a cell outside (any of 26) are decided point by point
    by the winding number at their corners: across a hole the solid ends at the
    surface where it is 1/2, which passes through such cells far from any sample, and
    a hull that crosses it sticks out by about the hole's radius by the benchmark's
    measure. Cells with every neighbour solid stay inside (a harmonic function has no
    pocket below 1/2 among points above it), so only the cells along the holes and
    the solid's other sample-free borders are evaluated.
    """
    from scipy.ndimage import binary_dilation

    faces = np.bincount(graph.edges.ravel(), minlength=len(graph.points))
    inner = faces == 2 * graph.dim
    free = np.ones(len(graph.points), dtype=bool)  # no surface sample in the cell
    free[sample_cell[sample_cell >= 0]] = False
    inner &= free
    origin = graph.corner
    corner_cells = winding = None
    if mesh is not None:
        beside_air = binary_dilation(~graph.mask(), np.ones((3,) * graph.dim, dtype=bool),
                                     border_value=1)[tuple(graph.grid_index.T)]
        border = free & beside_air
        inner &= ~border
        corner_cells = graph.grid_index[border]
        if len(corner_cells):
            winding = _corner_winding(mesh, corner_cells, origin, graph.cell_size)
    return SolidDistance(samples, graph.mask(inner), origin, graph.cell_size, corner_cells,
                         winding)


def _corner_winding(mesh, cells: np.ndarray, origin: np.ndarray, h: float) -> np.ndarray:
    """(k, 2, 2, 2): |winding number| of `mesh` (faces turned to agree) at the corners
    of `cells`, each shared corner evaluated once (libigl's fast winding number)."""
    from .voxels import _consistently_wound, winding_magnitude

    offsets = np.stack(np.meshgrid(*[[0, 1]] * 3, indexing="ij"), axis=-1).reshape(-1, 3)
    corners = (cells[:, None, :] + offsets[None]).reshape(-1, 3)
    unique, where = np.unique(corners, axis=0, return_inverse=True)
    w = winding_magnitude(_consistently_wound(mesh), origin + unique * h)
    return w[where.reshape(-1)].reshape(len(cells), 2, 2, 2)


def _read(source):
    """('mesh', Trimesh) | ('grid', bool array) | ('points', (N, n) float)."""
    if isinstance(source, str):  # example:NAME or SET:FILE, as on the command line
        from ..data import resolve

        source = resolve(source)
    if isinstance(source, str | Path):
        path = Path(str(source))
        suffix = path.suffix.lower()
        if not path.exists():
            raise InputError(f"input file {str(path)!r} does not exist")
        if suffix == ".npy":
            try:
                array = np.load(path, allow_pickle=False)
            except Exception as exc:  # ValueError, EOFError (truncated), OSError, ...
                raise InputError(f"cannot read {str(path)!r} as a numpy array "
                                 f"({type(exc).__name__}: {exc})") from None
            return _read(array)
        if suffix == ".xyz":
            try:
                array = np.loadtxt(path, ndmin=2)
            except Exception as exc:  # ValueError on text that is not numbers
                raise InputError(f"cannot read {str(path)!r} as 'x y z' lines "
                                 f"({type(exc).__name__}: {exc})") from None
            if array.shape[1] < 3:
                raise InputError(f"{str(path)!r} has {array.shape[1]} numbers per line; "
                                 "give 'x y z' lines")
            return _read(array[:, :3])
        if suffix == ".ply":
            import trimesh

            try:
                loaded = trimesh.load(path, process=False)
            except Exception as exc:  # trimesh raises many kinds for a broken file
                raise InputError(f"cannot read {str(path)!r} as PLY "
                                 f"({type(exc).__name__}: {exc})") from None
            if isinstance(loaded, trimesh.PointCloud):
                return _read(np.asarray(loaded.vertices, dtype=float))
            return "mesh", load_mesh(loaded)
        return "mesh", load_mesh(path)
    if isinstance(source, np.ndarray):
        if source.dtype == bool:  # CellGraph.from_mask checks its shape and content
            return "grid", source
        if source.ndim == 2 and np.issubdtype(source.dtype, np.number):
            check_finite(source, "the point set")
            return "points", np.asarray(source, dtype=float)
        raise InputError(f"an array must be a boolean grid or an (N, n) float point set, got "
                         f"{source.dtype} of shape {source.shape}")
    name = type(source).__name__
    if name == "PointCloud":
        return "points", np.asarray(source.vertices, dtype=float)
    if name in ("Trimesh", "Scene"):
        return "mesh", load_mesh(source)
    raise InputError(f"cannot decompose a {name}: give a mesh file or trimesh.Trimesh, a "
                     "boolean grid, or an (N, n) point array")


def _radius(points: np.ndarray, centre: np.ndarray) -> float:
    """R: the largest distance from the centroid to the shape (its hull's vertices)."""
    points = np.asarray(points, dtype=float)
    try:
        points = points[ConvexHull(points).vertices]
    except (QhullError, ValueError):
        pass
    return float(np.linalg.norm(points - centre, axis=1).max())


def _cut_sides(cut, part_of) -> tuple[np.ndarray, np.ndarray]:
    """The (smaller, larger) part pairs on either side of the cut's faces, and how many
    faces each pair has."""
    return np.unique(np.sort(part_of[cut.edges], axis=1), axis=0, return_counts=True)


def _solid_cut(cut, pairs, counts, graph) -> SolidCut:
    """The cut's two main parts (the pair of `pairs` with most faces) and, in 3D, its
    outline in its plane (the convex hull of its cell faces' centres, projected on the
    plane)."""
    a, b = pairs[np.argmax(counts)].tolist()
    polygon = np.empty((0, graph.dim))
    if graph.dim == 3:
        faces = 0.5 * (graph.points[cut.edges[:, 0]] + graph.points[cut.edges[:, 1]])
        n = cut.normal
        u = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
        u /= np.linalg.norm(u)
        v = np.cross(n, u)
        flat = np.column_stack([faces @ u, faces @ v])
        try:
            ring = flat[ConvexHull(flat).vertices]
        except (QhullError, ValueError):
            ring = flat[:0]
        polygon = ring[:, :1] * u + ring[:, 1:] * v + cut.offset * n
    return SolidCut(np.asarray(cut.normal, dtype=float), float(cut.offset), float(cut.area),
                    (int(a), int(b)), polygon, cut.kind)
