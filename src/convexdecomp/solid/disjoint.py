"""Hulls that do not overlap (``disjoint=True``): clip touching hulls by a plane between
their parts.

The parts are a partition of the solid, but each hull also takes in a cell of its
neighbours' rim (so that no slit is left between them) and, with the collision-aware
fit, may cover a neighbour's volume: hulls overlap, and a simulator that sums their
volumes counts the overlap twice. For each pair of hulls that overlap (exactly: both
are convex, so their intersection is the polytope of both sets of half-spaces), a plane
with the first part's own points on one side and the second's on the other is looked
for, in this order: the plane of a cut between them, then the plane that parts the two
point sets with the widest margin (a small LP in HiGHS). Both hulls are clipped by it,
each keeping its own part's side, and the pair is clipped only if

- every own point of either part (its mesh vertices, surface samples and cut sections)
  is still covered: in its own clipped hull, or past the plane (the cells' staircase
  along a slanted cut) in the other's, or no further than the bound from the two,
- and the clipped hulls' surfaces, where the other does not cover them (the union's
  surface), are still within the bound of the solid by the measure the hulls and
  colliders are checked with (:func:`~convexdecomp.solid.hull_merge.surface_stray` on
  :class:`~convexdecomp.solid.hull_merge.SolidDistance`).

Otherwise the pair's overlap is kept, and reported. At the end every clipped hull is
measured again against the final hulls (a later clip of a neighbour can bare a face or
a point that neighbour covered): one that strays or leaves its part uncovered past the
bound goes back to its unclipped self. Hulls only ever shrink, so no hull is added and
no other pair's overlap grows; the bound is epsilon less half a cell, as for the joins.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError, cKDTree

from ..errors import ParameterError
from ..threads import thread_map
from .hull_merge import surface_stray
from .measure import points_in_hulls

__all__ = ["check_disjoint", "intersection_volume", "pairwise_overlap", "clip_hull",
           "make_disjoint", "disjoint_hulls", "DisjointReport"]

def check_disjoint(disjoint, kind: str | None = None) -> None:
    """Refuse a `disjoint` that is not a bool, or one asked of an input that is not a mesh.

    Examples
    --------
    >>> check_disjoint(True, "mesh")
    >>> check_disjoint(True, "points")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    convexdecomp.errors.ParameterError: disjoint=True clips a mesh's hulls apart; ...
    """
    if not isinstance(disjoint, bool | np.bool_):
        raise ParameterError(f"disjoint must be True or False, got {disjoint!r}")
    if disjoint and kind is not None and kind != "mesh":
        what = "a point set" if kind == "points" else f"a {kind}"
        raise ParameterError(f"disjoint=True clips a mesh's hulls apart; this input is {what}:"
                             " give a mesh, or leave disjoint=False")


@dataclass(frozen=True)
class DisjointReport:
    """What ``disjoint=True`` did: the total pairwise overlap volume of the hulls before
    and after, the pairs clipped, and the pairs whose overlap was kept (with its
    volume), in the mesh's units."""

    overlap_before: float
    overlap_volume: float
    clipped: int
    kept: tuple[tuple[int, int, float], ...]
    restored: tuple[int, ...]

    def to_dict(self) -> dict:
        return {"overlap_before": self.overlap_before, "overlap_volume": self.overlap_volume,
                "clipped_pairs": self.clipped,
                "kept_pairs": [[a, b, v] for a, b, v in self.kept],
                "restored_hulls": list(self.restored)}


def _equations(hull) -> np.ndarray:
    """(f, 4) half-spaces ``n . x + d <= 0`` of a convex trimesh (unit normals)."""
    normals = np.asarray(hull.face_normals, dtype=float)
    offsets = -np.einsum("ij,ij->i", normals, np.asarray(hull.triangles[:, 0]))
    return np.column_stack([normals, offsets])


def _chebyshev(halfspaces: np.ndarray) -> tuple[np.ndarray, float]:
    """The centre and radius of the largest ball in ``A x + d <= 0`` (unit rows), by LP;
    radius 0 when the set is empty or flat."""
    a, d = halfspaces[:, :3], halfspaces[:, 3]
    norms = np.linalg.norm(a, axis=1)
    # maximise r: A x + r |a| <= -d, r >= 0
    res = linprog(np.array([0, 0, 0, -1.0]), A_ub=np.column_stack([a, norms]), b_ub=-d,
                  bounds=[(None, None)] * 3 + [(0, None)], method="highs")
    if res.status != 0:
        return np.zeros(3), 0.0
    return res.x[:3], float(res.x[3])


def _polytope(halfspaces: np.ndarray, scale: float) -> np.ndarray | None:
    """The corners of the bounded polytope of `halfspaces`, None when it is thinner than
    1e-9 of `scale` (empty, flat or touching)."""
    centre, radius = _chebyshev(halfspaces)
    if radius <= 1e-9 * scale:
        return None
    try:
        points = HalfspaceIntersection(halfspaces, centre).intersections
        return points[ConvexHull(points).vertices]
    except (QhullError, ValueError):
        return None


def intersection_volume(hull_a, hull_b) -> float:
    """The volume of the intersection of two convex trimeshes (exact to rounding: the
    polytope of both hulls' half-spaces).

    Examples
    --------
    >>> import trimesh
    >>> a = trimesh.creation.box((2.0, 2.0, 2.0))
    >>> b = trimesh.creation.box((2.0, 2.0, 2.0)).apply_translation((1.5, 0, 0))
    >>> round(intersection_volume(a, b), 9)  # a 0.5 x 2 x 2 slab
    2.0
    >>> intersection_volume(a, b.copy().apply_translation((1.0, 0, 0)))  # touching
    0.0
    """
    scale = float(max(np.ptp(hull_a.vertices, axis=0).max(),
                      np.ptp(hull_b.vertices, axis=0).max()))
    corners = _polytope(np.vstack([_equations(hull_a), _equations(hull_b)]), scale)
    if corners is None:
        return 0.0
    try:
        return float(ConvexHull(corners).volume)
    except (QhullError, ValueError):
        return 0.0


def _box_pairs(hulls: list) -> np.ndarray:
    """(k, 2) pairs i < j of hulls whose bounding boxes overlap (vectorised)."""
    usable = np.array([len(h.faces) > 0 for h in hulls], dtype=bool)
    low = np.array([h.bounds[0] if u else np.full(3, np.inf) for h, u in zip(hulls, usable,
                                                                              strict=True)])
    high = np.array([h.bounds[1] if u else np.full(3, -np.inf) for h, u in zip(hulls, usable,
                                                                                strict=True)])
    meet = ((low[:, None, :] < high[None, :, :]) & (low[None, :, :] < high[:, None, :])).all(-1)
    i, j = np.nonzero(np.triu(meet, 1))
    return np.column_stack([i, j])


def pairwise_overlap(hulls: list) -> dict[tuple[int, int], float]:
    """The volume each pair of overlapping convex hulls share (pairs with none left out).

    Examples
    --------
    >>> import trimesh
    >>> boxes = [trimesh.creation.box((2.0, 2.0, 2.0)).apply_translation((x, 0, 0))
    ...          for x in (0.0, 1.5, 5.0)]
    >>> {k: round(v, 9) for k, v in pairwise_overlap(boxes).items()}
    {(0, 1): 2.0}
    """
    hulls = list(hulls)
    pairs = [tuple(p) for p in _box_pairs(hulls).tolist()]
    volumes = thread_map(lambda p: intersection_volume(hulls[p[0]], hulls[p[1]]), pairs)
    return {p: v for p, v in zip(pairs, volumes, strict=True) if v > 0}


def clip_hull(hull, normal: np.ndarray, offset: float):
    """The part of a convex trimesh where ``x . normal <= offset``; None when nothing of
    it (thicker than 1e-9 of its size) is left.

    Examples
    --------
    >>> import trimesh
    >>> cube = trimesh.creation.box((2.0, 2.0, 2.0))
    >>> half = clip_hull(cube, np.array([1.0, 0, 0]), 0.0)
    >>> round(float(half.volume), 9), np.round(half.bounds[1], 9).tolist()
    (4.0, [0.0, 1.0, 1.0])
    """
    import trimesh

    normal = np.asarray(normal, dtype=float)
    length = float(np.linalg.norm(normal))
    plane = np.append(normal / length, -float(offset) / length)
    scale = float(np.ptp(hull.vertices, axis=0).max())
    corners = _polytope(np.vstack([_equations(hull), plane]), scale)
    if corners is None:
        return None
    return trimesh.convex.convex_hull(corners)


def _margin_plane(points_a: np.ndarray, points_b: np.ndarray) -> tuple[np.ndarray, float]:
    """The plane ``x . n = c`` (unit n, A below) that parts two point sets with the
    widest margin, or where they cannot be parted, the least worst (an LP in HiGHS on
    their hulls' corners: maximise t with n . a + t <= c <= n . b - t, n scaled so that
    n . (mean B - mean A) = 1)."""
    a, b = _corners(points_a), _corners(points_b)
    towards = b.mean(axis=0) - a.mean(axis=0)
    if not np.any(towards):
        towards = np.array([1.0, 0, 0])
    # variables: n (3), c, t; maximise t
    rows = np.vstack([np.column_stack([a, -np.ones(len(a)), np.ones(len(a))]),
                      np.column_stack([-b, np.ones(len(b)), np.ones(len(b))])])
    res = linprog(np.array([0, 0, 0, 0, -1.0]), A_ub=rows, b_ub=np.zeros(len(rows)),
                  A_eq=np.append(towards, [0.0, 0.0])[None], b_eq=[1.0],
                  bounds=[(None, None)] * 4 + [(None, float(np.dot(towards, towards)) or 1.0)],
                  method="highs")
    if res.status != 0:
        return towards / np.linalg.norm(towards), float(np.dot(towards, a.mean(axis=0)))
    n, c = res.x[:3], res.x[3]
    length = float(np.linalg.norm(n))
    return n / length, float(c) / length


def _corners(points: np.ndarray) -> np.ndarray:
    try:
        return points[ConvexHull(points).vertices]
    except (QhullError, ValueError):
        return points


def _pair_planes(cuts, part_of: np.ndarray) -> dict[tuple[int, int], list]:
    """The planes (normal, offset) of the cuts that lie between each pair of parts."""
    planes: dict[tuple[int, int], list] = {}
    for cut in cuts:
        pairs = np.unique(np.sort(part_of[cut.edges], axis=1), axis=0)
        for a, b in pairs[pairs[:, 0] != pairs[:, 1]].tolist():
            planes.setdefault((a, b), []).append((np.asarray(cut.normal, float),
                                                  float(cut.offset)))
    return planes


def make_disjoint(hulls: list, own_points: list[np.ndarray], concavity: np.ndarray,
                  cuts, part_of: np.ndarray, eps_abs: float, limit: float, cell_size: float,
                  distance_of) -> tuple[list, np.ndarray, DisjointReport]:
    """Clip overlapping hulls apart where a plane between their parts keeps the fit.

    Parameters
    ----------
    hulls : list of trimesh.Trimesh
        The parts' convex hulls.
    own_points : list of (k, 3) float
        Each part's own points (mesh vertices, surface samples and cut sections in its
        cells): its clipped hull must still hold them.
    concavity : (P,) float
        The hulls' strays; a clipped hull's is the larger of its old one and its new
        measure.
    cuts : list of CellCut
        The cuts between the parts (their planes are tried first).
    part_of : (N,) int
        The part of each cell (to tell which parts a cut lies between).
    eps_abs, limit : float
        Epsilon and the bound a clipped hull's surface must meet (epsilon less the
        joins' half cell).
    cell_size : float
    distance_of : callable
        ``distance_of(i)`` gives what part i's hull is measured to (the solid's
        :class:`~convexdecomp.solid.hull_merge.SolidDistance`, or a cKDTree of its
        points for the per-part fit).

    Returns
    -------
    hulls, concavity, DisjointReport

    Examples
    --------
    >>> import trimesh
    >>> from types import SimpleNamespace
    >>> bar = trimesh.creation.box((2.0, 1.0, 1.0))
    >>> own = [p[(p[:, 0] < 0) == (s < 0)] for s in (-1, 1)
    ...        for p in [trimesh.sample.sample_surface(bar, 4000, seed=0)[0]]]
    >>> hulls = [trimesh.convex.convex_hull(np.vstack([o, [[0.1 * s, 0.5, 0.5]]]))
    ...          for o, s in zip(own, (1, -1))]   # each reaches 0.1 past the middle
    >>> cut = SimpleNamespace(normal=np.array([1.0, 0, 0]), offset=0.0,
    ...                       edges=np.array([[0, 1]]))
    >>> from scipy.spatial import cKDTree
    >>> grid = np.stack(np.meshgrid(*[np.linspace(-0.5, 0.5, 11)] * 3), -1).reshape(-1, 3)
    >>> solid = cKDTree(grid * (2, 1, 1))  # the bar's volume
    >>> out, _, report = make_disjoint(hulls, own, np.zeros(2), [cut], np.array([0, 1]),
    ...                                0.2, 0.15, 0.05, lambda i: solid)
    >>> report.overlap_before > 0, report.overlap_volume, report.clipped
    (True, 0.0, 1)
    """
    hulls, concavity = list(hulls), np.asarray(concavity, dtype=float).copy()
    original = list(hulls)
    before = pairwise_overlap(hulls)
    planes = _pair_planes(cuts, part_of)
    clipped = 0
    for i, j in sorted(before):
        if intersection_volume(hulls[i], hulls[j]) <= 0:
            continue  # an earlier clip parted them already
        tries = [*planes.get((i, j), []), _margin_plane(own_points[i], own_points[j])]
        for normal, offset in tries:
            done = _try_plane(hulls, concavity, own_points, i, j, normal, offset, eps_abs,
                              limit, distance_of)
            if done:
                clipped += 1
                break
    restored = _restore(hulls, original, own_points, concavity, eps_abs, limit, distance_of)
    after = pairwise_overlap(hulls)
    report = DisjointReport(
        overlap_before=float(sum(before.values())), overlap_volume=float(sum(after.values())),
        clipped=clipped, kept=tuple((a, b, float(v)) for (a, b), v in sorted(after.items())),
        restored=tuple(restored))
    return hulls, concavity, report


def _try_plane(hulls, concavity, own_points, i, j, normal, offset, eps_abs, limit,
               distance_of) -> bool:
    """Clip hulls i and j by the plane if it keeps both parts covered and the fit (in
    place); whether it did."""
    normal = np.asarray(normal, dtype=float)
    side_i = own_points[i] @ normal - offset
    side_j = own_points[j] @ normal - offset
    if np.median(side_i) > np.median(side_j):  # i keeps the side below the plane
        normal, offset, side_i, side_j = -normal, -offset, -side_i, -side_j
    new_i = clip_hull(hulls[i], normal, offset)
    new_j = clip_hull(hulls[j], -normal, -offset)
    if new_i is None or new_j is None:
        return False
    # Covered: a part's points past the plane (its cells' staircase along a slanted
    # cut) must lie in the other's clipped hull, or within the bound of the two.
    pair = [new_i, new_j]
    for points in (own_points[i][side_i > 0], own_points[j][side_j < 0]):
        if len(points) and _uncovered(points, pair) > limit:
            return False
    # The fit: each clipped hull's surface outside the other (the union's surface: the
    # shared plane's face is inside both) within the bound of the solid.
    strays = []
    for k, new, other in ((i, new_i, new_j), (j, new_j, new_i)):
        bound = max(limit, float(concavity[k]))
        stray = surface_stray(new, [distance_of(k)], eps_abs, skip=(other,),
                              stop_above=bound)
        if stray > bound:
            return False
        strays.append(stray)
    for k, new, stray in ((i, new_i, strays[0]), (j, new_j, strays[1])):
        hulls[k] = new
        concavity[k] = max(float(concavity[k]), stray)
    return True


def _uncovered(points: np.ndarray, hulls: list) -> float:
    """How far the points furthest outside `hulls` are from them (0: all inside)."""
    scale = float(max(np.ptp(h.vertices, axis=0).max() for h in hulls))
    out = points[~points_in_hulls(points, hulls, tolerance=1e-9 * scale)]
    return _distance_to_hulls(out, hulls) if len(out) else 0.0


def _restore(hulls: list, original: list, own_points: list[np.ndarray], concavity,
             eps_abs: float, limit: float, distance_of) -> list[int]:
    """Put back the unclipped hull of any part whose clipped one, among the final hulls,
    leaves its own points uncovered or its surface straying past the bound (in place);
    the parts restored."""
    restored = []
    for k, points in enumerate(own_points):
        if hulls[k] is original[k]:
            continue
        scale = float(np.ptp(hulls[k].vertices, axis=0).max())
        out = points[~points_in_hulls(points, [hulls[k]], tolerance=1e-9 * scale)]
        others = [hulls[m] for m in _box_pairs_of(hulls, k)]
        bound = max(limit, float(concavity[k]))
        if ((len(out) and _uncovered(out, hulls) > limit)
                or surface_stray(hulls[k], [distance_of(k)], eps_abs, skip=tuple(others),
                                 stop_above=bound) > bound):
            hulls[k] = original[k]
            restored.append(k)
    return restored


def _box_pairs_of(hulls: list, k: int) -> list[int]:
    """The hulls other than k whose bounding boxes overlap k's."""
    low, high = hulls[k].bounds
    return [m for m, h in enumerate(hulls) if m != k and len(h.faces)
            and (h.bounds[0] < high).all() and (low < h.bounds[1]).all()]


def _distance_to_hulls(points: np.ndarray, hulls: list) -> float:
    """The largest distance from `points` (outside every hull) to the nearest hull:
    exact, each hull's closest surface point (trimesh), the hulls whose box is within
    reach only."""
    import trimesh

    best = np.full(len(points), np.inf)
    for hull in hulls:
        if not len(hull.faces):
            continue
        gap = np.maximum(hull.bounds[0] - points, points - hull.bounds[1]).clip(0)
        near = np.linalg.norm(gap, axis=1) < best
        if near.any():
            _, d, _ = trimesh.proximity.closest_point(hull, points[near])
            best[near] = np.minimum(best[near], d)
    return float(best.max())


def disjoint_hulls(hulls: list, part_points: list[np.ndarray], part_own: list[np.ndarray],
                   group: np.ndarray, concavity: np.ndarray, cuts, part_of: np.ndarray,
                   eps_abs: float, cell_size: float, solid=None
                   ) -> tuple[list, np.ndarray, dict]:
    """:func:`make_disjoint` on the parts as the 3D engine leaves them: `part_points`
    and `part_own` per part before the hull joins, `group` the joined part of each,
    `solid` the collision-aware distance (None: each hull measured to its own part's
    points). Returns the hulls, their strays and ``metadata["disjoint"]``, whose
    overlaps are fractions of the hulls' summed volume (scale-free).

    Examples
    --------
    >>> import trimesh
    >>> from shapely.geometry import Polygon
    >>> from convexdecomp.solid import decompose_solid
    >>> ell = Polygon([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)])
    >>> block = trimesh.creation.extrude_polygon(ell, 1.0)  # an L-block
    >>> result = decompose_solid(block, epsilon_coacd=0.05, disjoint=True)
    >>> result.n_parts, bool(result.metadata["disjoint"]["overlap_fraction"] < 1e-9)
    (2, True)
    """
    from ..arrays import groups

    members = groups(group, len(hulls))
    own = [np.concatenate([part_points[i][part_own[i]] for i in m]) for m in members]
    trees: dict[int, cKDTree] = {}

    def distance_of(k: int):
        if solid is not None:
            return solid
        if k not in trees:
            trees[k] = cKDTree(np.concatenate([part_points[i] for i in members[k]]))
        return trees[k]

    hulls, concavity, report = make_disjoint(hulls, own, concavity, cuts, part_of, eps_abs,
                                             eps_abs - cell_size / 2, cell_size, distance_of)
    total = float(sum(abs(h.volume) for h in hulls if len(h.faces))) or 1.0
    meta = {"overlap_fraction_before": report.overlap_before / total,
            "overlap_fraction": report.overlap_volume / total,
            "clipped_pairs": report.clipped,
            "kept_pairs": [[a, b, v / total] for a, b, v in report.kept],
            "restored_hulls": list(report.restored)}
    return hulls, concavity, meta
