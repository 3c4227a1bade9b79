"""The colliders of a mesh's parts: ``colliders="hulls" | "auto" | "primitives"``.

``auto`` puts a primitive (:mod:`.primitives`) wherever one meets the hulls' bound and
keeps to the faces of the mesh's convex hull the body can rest on (:mod:`.envelope`: it
rests on a floor as the mesh does), the hull elsewhere; of those, the one that rests on
those faces on the fewest points (an engine's contacts), then the best fitting.
``primitives`` then also joins touching parts that one primitive covers within the
bound, least stray first, as the hulls are joined
(:func:`~convexdecomp.solid.hull_merge.merge_hulls`).
"""

from __future__ import annotations

import heapq

import numpy as np
from scipy.spatial import ConvexHull, QhullError, cKDTree

from ..options import check_colliders
from ..threads import thread_map
from .envelope import ENVELOPE_TOLERANCE, Envelope, mass_centre
from .hull_merge import surface_stray, touching_sets
from .hull_simplify import simplify_hull
from .primitives import Collider, fit_primitive

__all__ = ["fit_colliders", "simplify_hull_colliders"]



def fit_colliders(mode: str, hulls: list, own_points: list[np.ndarray], concavity,
                  touching: np.ndarray, eps_abs: float, limit: float, solid=None,
                  part_points: list[np.ndarray] | None = None) -> tuple[Collider, ...]:
    """One collider per part (``auto``), or per group of parts one primitive covers
    (``primitives``).

    Parameters
    ----------
    mode : {"auto", "primitives"}
    hulls : list of trimesh.Trimesh
        The parts' hulls.
    own_points : list of (k, 3) float
        Each part's own points (mesh vertices and surface samples in it, its cuts'
        sections): a primitive must cover them within `limit`.
    concavity : (P,) float
        The hulls' strays (a hull collider's fit).
    touching : (E, 2) int
        Pairs of parts that share a face.
    eps_abs, limit : float
        Epsilon and the bound (epsilon less the joins' margin).
    solid : SolidDistance, optional
        The collision-aware fit; without it, each primitive is measured to its parts'
        points (`part_points`), as the per-part fit measures hulls.

    Examples
    --------
    >>> import trimesh
    >>> box = trimesh.creation.box((2.0, 1.0, 1.0))
    >>> halves = [box.slice_plane((0, 0, 0), (s, 0, 0), cap=True) for s in (1, -1)]
    >>> own = [trimesh.sample.sample_surface(h, 20000, seed=0)[0] for h in halves]
    >>> tree = cKDTree(np.concatenate(own))
    >>> auto = fit_colliders("auto", halves, own, [0, 0], np.array([[0, 1]]), 0.1, 0.09,
    ...                      tree)
    >>> [(c.kind, c.parts) for c in auto]
    [('box', (0,)), ('box', (1,))]
    >>> one = fit_colliders("primitives", halves, own, [0, 0], np.array([[0, 1]]), 0.1,
    ...                     0.09, tree)
    >>> [(c.kind, c.parts) for c in one]
    [('box', (0, 1))]
    """
    n = len(hulls)
    check_colliders(mode)
    if mode == "hulls":
        return tuple(Collider("hull", (i,), stray=float(concavity[i])) for i in range(n))

    def distance_of(members: tuple):
        if solid is not None:
            return solid
        return cKDTree(np.concatenate([part_points[i] for i in members]))

    envelope = Envelope(hulls, ENVELOPE_TOLERANCE * eps_abs, mass_centre(hulls, solid),
                        own_points)

    def fit(members: tuple) -> Collider | None:
        usable = [i for i in members if len(hulls[i].faces)]
        if len(usable) < len(members):
            return None
        vertices = np.concatenate([hulls[i].vertices for i in members])
        own = np.concatenate([own_points[i] for i in members])
        # The candidates enclose the part's own points, not its hull: the hull also
        # takes in a cell of each neighbour's rim, which an enclosing box would spread
        # along a whole side.
        try:
            enclose = own[ConvexHull(own).vertices]
        except (QhullError, ValueError):
            enclose = vertices
        if len(members) > 1:
            # A quick no first: the primitive holds the parts' joined hull less at most
            # 0.9 of the bound, so one whose joined hull strays twice the bound from the
            # solid is not worth the candidates (this only saves time: what is kept is
            # measured in full).
            import trimesh

            joined = trimesh.convex.convex_hull(vertices)
            if surface_stray(joined, [distance_of(members)], eps_abs,
                             stop_above=2 * limit) > 2 * limit:
                return None
        return fit_primitive(enclose, distance_of(members), own, eps_abs, limit, members,
                             adjust=envelope.fit, contacts=envelope.contacts)

    single = thread_map(lambda i: fit((i,)), range(n))
    groups: dict[int, tuple] = {i: (i,) for i in range(n)}
    chosen: dict[int, Collider | None] = dict(enumerate(single))
    if mode == "primitives" and n > 1 and len(touching):
        _join(groups, chosen, touching, fit)
    out = []
    for key in sorted(groups, key=lambda k: min(groups[k])):
        members = tuple(sorted(groups[key]))
        collider = chosen[key]
        if collider is None:
            out.append(Collider("hull", members, stray=float(concavity[members[0]])))
        else:
            from dataclasses import replace

            out.append(replace(collider, parts=members))
    return tuple(out)


def _join(groups: dict, chosen: dict, touching: np.ndarray, fit) -> None:
    """Join touching groups one primitive covers, least stray first (in place)."""
    neighbours = touching_sets(touching, len(groups))
    heap: list[tuple[float, int, int]] = []
    found: dict[tuple[int, int], Collider] = {}

    def consider(pairs: list[tuple[int, int]]) -> None:
        fits = thread_map(lambda pair: fit(groups[pair[0]] + groups[pair[1]]), pairs)
        for pair, collider in zip(pairs, fits, strict=True):
            if collider is not None:
                found[pair] = collider
                heapq.heappush(heap, (collider.stray, *pair))

    consider([(p, q) for p in sorted(neighbours) for q in sorted(neighbours[p]) if p < q])
    next_id = max(groups) + 1
    while heap:
        _, p, q = heapq.heappop(heap)
        if p not in groups or q not in groups:
            continue
        r = next_id
        next_id += 1
        groups[r] = groups.pop(p) + groups.pop(q)
        chosen[r] = found.pop((p, q))
        del chosen[p], chosen[q]
        neighbours[r] = (neighbours.pop(p) | neighbours.pop(q)) - {p, q}
        for other in neighbours[r]:
            neighbours[other] -= {p, q}
            neighbours[other].add(r)
        consider([(min(r, o), max(r, o)) for o in sorted(neighbours[r])])


#: Corner counts a hull collider is simplified to, fewest first (simplify_hull needs 8).
SIMPLIFY_VERTICES = (8, 12, 16, 24, 32, 48, 64, 96, 128)


def simplify_hull_colliders(colliders: tuple, hulls: list, concavity, eps_abs: float,
                            limit: float, solid=None, part_points=None
                            ) -> tuple[tuple, list, np.ndarray]:
    """Each hull collider's hull, simplified to the fewest corners (of
    ``SIMPLIFY_VERTICES``) whose hull still meets the bound: the hull holds the old one
    (:func:`~convexdecomp.solid.hull_simplify.simplify_hull`, support planes of its largest
    faces), so the part stays covered, and its surface is measured to the solid as the
    hulls are (:func:`~convexdecomp.solid.hull_merge.surface_stray`), within the larger
    of `limit` and the hull's own stray. Growing, it must not pass a face of the
    mesh's convex hull that the body can rest on
    (:class:`~convexdecomp.solid.envelope.Envelope`), and a hull that stands on one
    keeps its corners and is marked `exact` (a flat base of simplified hulls rocked in
    MuJoCo, and one of rounded corners jittered). Primitives and the other hulls are
    unchanged.

    Returns the colliders (their strays updated), the hulls and the concavity.

    Examples
    --------
    >>> import trimesh
    >>> ball = trimesh.creation.icosphere(subdivisions=3)  # 642 corners
    >>> shell = trimesh.creation.icosphere(subdivisions=3, radius=1.3)
    >>> solid = cKDTree(np.vstack([ball.vertices * s for s in np.linspace(0, 1.3, 14)]))
    >>> out, hulls, _ = simplify_hull_colliders((Collider("hull", (0,)),), [ball], [0.0],
    ...                                         0.3, 0.25, solid)
    >>> len(hulls[0].vertices) < 100, bool(out[0].stray <= 0.25)
    (True, True)
    """
    hulls, concavity = list(hulls), np.asarray(concavity, dtype=float).copy()
    envelope = Envelope(hulls, ENVELOPE_TOLERANCE * eps_abs, mass_centre(hulls, solid))

    def distance_of(k: int):
        return solid if solid is not None else cKDTree(part_points[k])

    def simplest(k: int):
        hull = hulls[k]
        bound = max(limit, float(concavity[k]))
        if k in standing:
            # MuJoCo rests a hull on a plane on four of its corners there (the deepest
            # and the three of most area with it), picked anew each step: a coarser
            # face changes which, and a flat base of simplified hulls rocked.
            return hull, float(concavity[k])
        for count in SIMPLIFY_VERTICES:
            if count >= len(hull.vertices):
                break
            trial = simplify_hull(hull, count)
            if envelope.sticks_out(trial.vertices):
                continue  # more planes of its own bring it back inside
            stray = surface_stray(trial, [distance_of(k)], eps_abs, stop_above=bound)
            if stray <= bound:
                return trial, max(float(concavity[k]), stray)
        return hull, float(concavity[k])

    chosen = [c.parts[0] for c in colliders if not c.is_primitive and len(hulls[c.parts[0]].faces)]
    standing = {k for k in chosen if envelope.stands_on(hulls[k].vertices)}
    for k, (hull, stray) in zip(chosen, thread_map(simplest, chosen), strict=True):
        hulls[k], concavity[k] = hull, stray
    from dataclasses import replace

    out = tuple(c if c.is_primitive else replace(c, stray=float(concavity[c.parts[0]]),
                                                 exact=c.parts[0] in standing)
                for c in colliders)
    return out, hulls, concavity
