"""The convex fast path: a closed mesh within epsilon of its own convex hull is that hull.

Before any lattice work, :func:`~convexdecomp.solid.api.decompose_solid` asks whether
the mesh's own hull already meets the bound every hull is held to (no point of the
hull's surface further than epsilon from the solid; the hull of the whole mesh covers
it). If so, the result is that one hull, found in milliseconds rather than the second
or more the lattice takes.

The answer must be a proof, not a sample: no later step looks again. The hull's surface
is covered by triangles, each shown to be within epsilon of the mesh's surface by one of
two bounds:

- the distance to one mesh triangle is a convex function, so on a triangle T it is
  largest at a corner: T is within the largest of its corners' distances to any single
  mesh triangle (a hull facet on a mesh face is within 0 of it);
- the distance to the mesh is 1-Lipschitz, so no point of T is further than the largest
  of its corners' distances plus the largest distance from a point of T to its nearest
  corner (the circumradius of an acute T, half its longest side otherwise).

The hull's triangles are cut into smaller ones like them until every piece is within
epsilon (the mesh is one hull), or a corner is found further than epsilon from the mesh,
or the pieces grow too many (then the lattice decides, as before). A corner's distance
is exact (to the :data:`NEAREST` mesh triangles whose centres are nearest it, then to
every triangle whose centre is near enough to be nearer); the one-triangle bound tries
the :data:`NEAREST` triangles whose centres are nearest the piece's.

The distance to the mesh's surface bounds the distance to its solid only where every
point of the surface lies on the solid: a watertight mesh (each surface point lies
between two regions whose ray parities differ, one of them inside), and, for a mesh of
several closed pieces (whose solid is what the winding number says), each piece wound
outward (positive volume: then the solid is the union of the pieces' insides). The
fast path is for such meshes alone.

Refused at once, to leave the lattice's time as it was: a mesh of over
:data:`MAX_TRIANGLES` triangles (its hull alone costs a second), and a consistently
wound mesh with more air under its hull than an epsilon-thick skin of the hull's area
holds (most concave shapes; a refusal never weakens a bound, the lattice decides).

A mesh of several pieces, not within epsilon of its hull as a whole, is tried piece by
piece (:func:`own_hulls_within`): when every piece is within epsilon of its own hull,
those hulls are the result (each covers its piece, so together they cover the solid),
after joining, first pair first, any two pieces whose joined hull is shown within
epsilon in the same way.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ..arrays import cross3, referenced
from .hulls import hull_mesh

__all__ = ["own_hulls_within", "own_hull_within", "point_triangle_distance"]

#: Mesh triangles (nearest by their centres) a point's distance is taken to.
NEAREST = 8
#: Most hull pieces alive in the proof: past it, the lattice decides.
MAX_PIECES = 1 << 15
#: Piece centres whose exact distance is found first at each round (the furthest by a
#: quick bound), so that a mesh far from its hull is told at once.
FIRST_TESTED = 16
#: Point-triangle pairs screened at a time for the exact distances.
EXACT_BLOCK = 1 << 20
#: Most pieces a side of a piece is split into in one round.
MAX_SPLIT = 8
#: Most triangles a mesh may have for the fast path.
MAX_TRIANGLES = 200_000
#: Most closed pieces a mesh may have for the fast path (piece pairs are tried).
MAX_BODIES = 16
#: A mesh triangle lies on a hull facet when its centre is this close to the facet's
#: plane (a fraction of the mesh's size: far below any epsilon, above rounding).
PLANE_TOLERANCE = 1e-9


def own_hulls_within(mesh, eps_abs: float, wound: bool = False,
                     max_pieces: int = MAX_PIECES):
    """The hulls of a watertight mesh's pieces, as few as the pair joins make, and each
    one's stray, when each is shown within `eps_abs` of the mesh's surface (see the
    module notes); None when that is not shown (the lattice decides). `wound`: the
    mesh's faces are consistently wound (a mesh of several pieces must be);
    `max_pieces`: the most hull pieces a proof may hold at once.

    Examples
    --------
    >>> import trimesh
    >>> a = trimesh.creation.box((1.0, 1.0, 1.0))
    >>> b = trimesh.creation.box((1.0, 1.0, 1.0)).apply_translation((3.0, 0.0, 0.0))
    >>> found = own_hulls_within(trimesh.util.concatenate([a, b]), 0.05, True)
    >>> [round(float(hull.volume), 6) for hull, _ in found]  # two boxes 2 apart
    [1.0, 1.0]
    >>> c = trimesh.creation.box((1.0, 1.0, 1.0)).apply_translation((0.5, 0.0, 0.0))
    >>> [round(float(hull.volume), 6) for hull, _ in own_hulls_within(
    ...     trimesh.util.concatenate([a, c]), 0.05, True)]  # overlapping: one box
    [1.5]
    """
    vertices = np.asarray(mesh.vertices, dtype=float)
    faces = np.asarray(mesh.faces)
    if len(faces) > MAX_TRIANGLES:
        return None  # the hull alone costs a second there, against the lattice's ten
    body = _bodies(vertices, faces)
    count = int(body.max()) + 1
    if count > 1:
        if not wound or count > MAX_BODIES:
            return None
        pieces = [faces[body == k] for k in range(count)]
        if min(_volume(vertices[f]) for f in pieces) <= 0:
            return None  # a piece wound inward: the solid is not the pieces' union
    whole = _within(vertices, faces, eps_abs, wound, max_pieces)
    if whole is not None or count == 1:
        return None if whole is None else [whole]
    found = [_within(vertices, f, eps_abs, wound, max_pieces) for f in pieces]
    if any(f is None for f in found):
        return None
    joined = True
    while joined:  # the first pair (in piece order) whose joined hull is within
        joined = False
        for i in range(len(pieces)):
            for j in range(i + 1, len(pieces)):
                both = np.concatenate([pieces[i], pieces[j]])
                union = _within(vertices, both, eps_abs, wound, max_pieces)
                if union is not None:
                    pieces[i], found[i] = both, union
                    del pieces[j], found[j]
                    joined = True
                    break
            if joined:
                break
    return found


def _bodies(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The connected piece (of the vertex graph) of each face."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n = len(vertices)
    rows, cols = faces.ravel(), np.roll(faces, -1, axis=1).ravel()
    graph = coo_matrix((np.ones(len(rows), dtype=np.int8), (rows, cols)), shape=(n, n))
    return connected_components(graph, directed=False)[1][faces[:, 0]]


def _volume(triangles: np.ndarray) -> float:
    """Signed volume enclosed by (k, 3, 3) triangles (positive: wound outward)."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    return float(np.einsum("ij,ij->i", a, cross3(b, c)).sum()) / 6.0


def _within(vertices: np.ndarray, faces: np.ndarray, eps_abs: float, wound: bool,
            max_pieces: int):
    """:func:`own_hull_within` of the mesh of `faces` (their vertices alone)."""
    import trimesh

    used, renumbered = referenced(vertices, faces)
    return own_hull_within(trimesh.Trimesh(used, renumbered, process=False), eps_abs, wound,
                           max_pieces)


def own_hull_within(mesh, eps_abs: float, wound: bool = False,
                    max_pieces: int = MAX_PIECES):
    """`mesh`'s convex hull and its stray (the largest distance to the mesh's surface
    measured at the pieces' corners and centres), when no point of the hull's surface is
    shown further than `eps_abs` from the mesh's surface; None when that is not shown
    (see the module notes). `mesh` must be watertight for this
    to bound the distance to its solid; `wound`: its faces are consistently wound too
    (then a convex mesh is recognised at once, :func:`_covers_hull`); `max_pieces`: the
    most pieces the proof may hold at once.

    Examples
    --------
    >>> import trimesh
    >>> box = trimesh.creation.box((2.0, 1.0, 1.0))
    >>> hull, stray = own_hull_within(box, 0.05, wound=True)
    >>> round(float(hull.volume), 6), stray
    (2.0, 0.0)
    >>> ring = trimesh.creation.annulus(r_min=0.5, r_max=1.0, height=0.5)
    >>> own_hull_within(ring, 0.05) is None  # its hole is 0.5 from the ring
    True
    """
    vertices = np.asarray(mesh.vertices, dtype=float)
    hull = hull_mesh(vertices)
    if hull is None:
        return None
    triangles = vertices[np.asarray(mesh.faces)]
    if wound:
        gap = float(hull.volume) - _volume(triangles)
        if gap > float(hull.area) * eps_abs:
            # More air under the hull than an epsilon-thick skin holds: refused at
            # once (a quick refusal: the lattice decides, so no bound depends on it).
            return None
        if _covers_hull(triangles, hull):
            return hull, 0.0
    surface = _Surface(triangles)
    pieces = np.asarray(hull.vertices, dtype=float)[hull.faces]
    corner = np.zeros(pieces.shape[:2])  # the hull's corners are the mesh's vertices
    stray = 0.0
    while len(pieces):
        if len(pieces) > max_pieces:
            return None
        radius = _corner_radius(pieces)
        bound = np.minimum(corner.max(axis=1) + radius, surface.single_bound(pieces))
        open_ = bound > eps_abs
        if (~open_).any():  # the stray reported: as measured at the corners and centres
            done = ~open_
            centre = surface.distance(pieces[done].mean(axis=1))  # exact
            stray = max(stray, float(corner[done].max()), float(centre.max()))
        if not open_.any():
            break
        pieces, corner, radius = pieces[open_], corner[open_], radius[open_]
        # A mesh far from its hull is told at once: the furthest few centres first.
        centres = pieces.mean(axis=1)
        worst = np.argsort(-surface.bound(centres), kind="stable")[:FIRST_TESTED]
        if surface.distance(centres[worst]).max() > eps_abs:
            return None
        # Split each piece into n^2 like it, n to bring the Lipschitz bound within.
        room = np.maximum(eps_abs - corner.max(axis=1), eps_abs / 4)
        splits = np.clip(np.ceil(radius / room), 2, MAX_SPLIT).astype(int)
        pieces, points, where = _split(pieces, splits)
        found = surface.distance(points)
        if found.max() > eps_abs:
            return None
        corner = found[where]
    return hull, stray


def _covers_hull(triangles: np.ndarray, hull) -> bool:
    """Whether a closed, consistently wound mesh's (k, 3, 3) `triangles` are its hull's
    surface: every triangle lies on the hull's boundary (its centre, inside the
    triangle, on a facet's plane: a linear function at most 0 on the triangle and 0
    inside it is 0 all over it) and the mesh's volume is the hull's. A closed surface
    on the boundary of a convex body wraps it a whole number of times (its volume that
    many hull volumes): once, so every point of the hull's surface is on the mesh.
    Within :data:`PLANE_TOLERANCE` of the mesh's size."""
    scale = float(np.ptp(triangles.reshape(-1, 3), axis=0).max())
    normals = np.asarray(hull.face_normals, dtype=float)
    offsets = np.einsum("ij,ij->i", normals, np.asarray(hull.vertices)[hull.faces[:, 0]])
    centres = triangles.mean(axis=1)
    # The facet a triangle lies on has its normal: try the few nearest normals first.
    own = cross3(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    own /= np.maximum(np.linalg.norm(own, axis=1), np.finfo(float).tiny)[:, None]
    k = min(4, len(normals))
    facet = cKDTree(normals).query(own, k=k)[1].reshape(len(own), k)
    height = np.einsum("ijk,ik->ij", normals[facet], centres) - offsets[facet]
    rest = np.nonzero(np.abs(height).min(axis=1) > PLANE_TOLERANCE * scale)[0]
    for start in range(0, len(rest), 64):  # a sliver's normal is rounding: every facet
        block = rest[start:start + 64]
        if (centres[block] @ normals.T - offsets).max(axis=1).min() \
                < -PLANE_TOLERANCE * scale:
            return False
    volume = float(hull.volume)
    return abs(_volume(triangles) - volume) < 0.5 * volume


class _Surface:
    """A mesh's triangles, for bounds of distances to them: a tree of their centres
    (the nearest few), and each one's reach (the largest distance from its centre to a
    corner), so that a triangle can be nearer than u to a point only if its centre is
    within u plus its reach."""

    def __init__(self, triangles: np.ndarray):
        self.triangles = triangles
        self.centre = triangles.mean(axis=1)
        self.reach = np.linalg.norm(triangles - self.centre[:, None], axis=2).max(axis=1)
        self.centres = cKDTree(self.centre)
        self.k = min(NEAREST, len(triangles))

    def _to(self, points: np.ndarray, ids: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """Distance from points[rows] to triangles[ids], pair by pair."""
        return point_triangle_distance(points[rows], self.triangles[ids])

    def _near(self, points: np.ndarray) -> np.ndarray:
        """(n, k) the triangles whose centres are nearest each point."""
        return self.centres.query(points, k=self.k)[1].reshape(len(points), self.k)

    def bound(self, points: np.ndarray) -> np.ndarray:
        """Each point's distance to the nearest of the triangles whose centres are
        nearest it (at least its distance to the surface)."""
        n = len(points)
        near = self._near(points)
        d = self._to(points, near.ravel(), np.repeat(np.arange(n), self.k))
        return d.reshape(n, -1).min(axis=1)

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Each point's exact distance to the mesh's surface: :meth:`bound`, then the
        distance to every triangle whose centre is near enough to be nearer."""
        from scipy.spatial.distance import cdist

        best = self.bound(points)
        far = np.nonzero(best > 0)[0]  # on the surface already: nothing is nearer
        step = max(1, EXACT_BLOCK // len(self.triangles))
        for start in range(0, len(far), step):
            block = far[start:start + step]
            reach = cdist(points[block], self.centre) - self.reach
            rows, ids = np.nonzero(reach < best[block, None])
            if len(rows):
                np.minimum.at(best, block[rows], self._to(points, ids, block[rows]))
        return best

    def single_bound(self, pieces: np.ndarray) -> np.ndarray:
        """For each (3, 3) piece, the least, over the mesh triangles whose centres are
        nearest its centre, of the largest distance from its corners to that one
        triangle: a bound of its distance to the mesh everywhere on it (a convex
        function's largest is at a corner)."""
        near = self._near(pieces.mean(axis=1))
        k = near.shape[1]
        d = point_triangle_distance(np.repeat(pieces, k, axis=0).reshape(-1, 3),
                                    np.repeat(self.triangles[near.ravel()], 3, axis=0))
        return d.reshape(len(pieces), k, 3).max(axis=2).min(axis=1)


def point_triangle_distance(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Distance from each of (n, 3) `points` to the matching one of (n, 3, 3)
    `triangles` (in its plane when the point projects inside it, else to its nearest
    side; a degenerate triangle is its sides).

    Examples
    --------
    >>> triangle = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> points = np.array([[0.2, 0.2, 0.5], [2.0, 0.0, 0.0], [-1.0, -1.0, 0.0]])
    >>> point_triangle_distance(points, np.stack([triangle] * 3)).round(6).tolist()
    [0.5, 1.0, 1.414214]
    """
    # Coordinates as rows (3, n): each operation then runs over contiguous numbers,
    # several times faster than over the columns of (n, 3) arrays.
    p = np.ascontiguousarray(points.T, dtype=float)
    a, b, c = (np.ascontiguousarray(triangles[:, k].T, dtype=float) for k in range(3))
    ab, ac, ap = b - a, c - a, p - a
    normal = _cross(ab, ac)
    square = _dot(normal, normal)
    # Barycentric signs of the point's projection: cross products of sides and point.
    inside = (_dot(_cross(ab, ap), normal) >= 0) & (_dot(_cross(c - b, p - b), normal) >= 0) \
        & (_dot(_cross(a - c, p - c), normal) >= 0) & (square > 0)
    distance = np.empty(p.shape[1])
    distance[inside] = np.abs(_dot(ap[:, inside], normal[:, inside])) / np.sqrt(square[inside])
    out = ~inside
    p, a, b, c = p[:, out], a[:, out], b[:, out], c[:, out]
    distance[out] = np.minimum(np.minimum(_segment_distance(p, a, b),
                                          _segment_distance(p, b, c)),
                               _segment_distance(p, c, a))
    return distance


def _cross(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Cross products of (3, n) rows of coordinates."""
    return np.stack([u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                     u[0] * w[1] - u[1] * w[0]])


def _dot(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Dot products of (3, n) rows of coordinates."""
    return u[0] * w[0] + u[1] * w[1] + u[2] * w[2]


def _segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from (3, n) points to the segments a-b."""
    ab = b - a
    length = _dot(ab, ab)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.clip(_dot(points - a, ab) / length, 0.0, 1.0)
    t = np.where(length > 0, t, 0.0)
    gap = points - a - t * ab
    return np.sqrt(_dot(gap, gap))


def _sides(triangles: np.ndarray) -> np.ndarray:
    """(k, 3) lengths of the sides a-b, b-c and c-a."""
    return np.linalg.norm(triangles - np.roll(triangles, -1, axis=1), axis=2)


def _corner_radius(triangles: np.ndarray) -> np.ndarray:
    """The largest distance from a point of each triangle to its nearest corner: the
    circumradius of an acute triangle (its centre inside), half the longest side
    otherwise."""
    sides = _sides(triangles)
    square = sides**2
    acute = 2 * square.max(axis=1) < square.sum(axis=1)
    twice_area = np.linalg.norm(cross3(triangles[:, 1] - triangles[:, 0],
                                       triangles[:, 2] - triangles[:, 0]), axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        circum = np.prod(sides, axis=1) / (2 * twice_area)
    return np.where(acute & (twice_area > 0), circum, sides.max(axis=1) / 2)


def _split(pieces: np.ndarray, splits: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each (3, 3) piece cut into splits^2 triangles like it (its sides in `splits`
    equal parts): the new pieces, their corner points (each once per piece it came
    from) and, for each new piece, the rows of its three corners among them.

    Examples
    --------
    >>> piece = np.array([[[0.0, 0, 0], [2, 0, 0], [0, 2, 0]]])
    >>> pieces, points, where = _split(piece, np.array([2]))
    >>> len(pieces), len(points), np.allclose(points[where], pieces)
    (4, 6, True)
    """
    out, corners, rows = [], [], []
    count = 0
    for n in np.unique(splits).tolist():
        group = pieces[splits == n]
        weights, triples = _split_template(n)
        points = np.einsum("pk,gkd->gpd", weights, group)  # (g, P, 3)
        out.append(points[:, triples].reshape(-1, 3, 3))
        rows.append((count + len(weights) * np.arange(len(group))[:, None, None]
                     + triples[None]).reshape(-1, 3))
        corners.append(points.reshape(-1, 3))
        count += len(group) * len(weights)
    return np.concatenate(out), np.concatenate(corners), np.concatenate(rows)


def _split_template(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Barycentric weights (P, 3) of the points (i, j) / n of a triangle, i + j <= n,
    and the corner rows (n^2, 3) of its n^2 triangles like it."""
    i, j = (a.ravel() for a in np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij"))
    keep = i + j <= n
    i, j = i[keep], j[keep]
    index = np.full((n + 2, n + 2), -1)
    index[i, j] = np.arange(len(i))
    weights = np.column_stack([n - i - j, i, j]) / n
    up = (i + j) <= n - 1
    down = (i + j) <= n - 2
    triples = np.concatenate([
        np.column_stack([index[i[up], j[up]], index[i[up] + 1, j[up]], index[i[up], j[up] + 1]]),
        np.column_stack([index[i[down] + 1, j[down]], index[i[down] + 1, j[down] + 1],
                         index[i[down], j[down] + 1]])])
    return weights, triples
