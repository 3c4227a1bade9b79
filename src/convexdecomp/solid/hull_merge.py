"""The final join, measured on the hulls themselves (CoACD's merge, kept to epsilon).

The cell engine joins parts while the lattice says their union is within epsilon less a
cell (the lattice's own error, ``SLACK_CELLS``), which leaves a third of epsilon unused
and many parts whose union is in fact fine (a sliver beside a block, two halves of a
straight bar cut by slanted staircases). Here, after the mesh hulls are built, the pair of
touching parts whose joined hull strays least from them is joined, again and again, while
that stays within epsilon less half a cell (room for what the sampling can miss):

- the joined hull ``H`` of parts P and Q is the hull of their two hulls' vertices;
- its surface is sampled (about one point per (epsilon / 3)^2 of area, and its
  vertices); points inside P's or Q's own hull are already within those hulls' bound;
- each other point's distance to P and Q is taken to the nearest of the points that built
  their hulls (mesh vertices and surface samples, spaced half a cell, cut sections) and
  the centres of their inner cells that touch another part: points of the parts, so the
  distance is never less than the true distance to them.

The joined part's concavity is then the largest of the two parts' and this distance. It is
what the guarantee promises (the largest distance from a part's hull to the part), so
every part stays within epsilon.

With the collision-aware fit (``fit="solid"``, the default for meshes) every distance is
taken to the whole solid instead (:class:`SolidDistance`): a joined hull may cover the
neighbours' volume, and only how far its surface sticks out of the solid counts.
"""

from __future__ import annotations

import heapq

import numpy as np
from scipy.spatial import cKDTree

from ..threads import thread_map
from .hulls import hull_mesh
from .measure import points_in_hulls

__all__ = ["SolidDistance", "check_hulls", "clip_strays", "merge_hulls", "touching_sets",
           "joined_hull_distance", "surface_stray"]

#: Most surface samples of one joined hull.
MAX_SAMPLES = 4000
#: Samples measured at a time when a stray past a bound ends the measure (a join).
STRAY_BLOCK = 256


class SolidDistance:
    """An upper bound of the distance from any point to a mesh's solid, queried like a
    cKDTree (``query(points)[0]``).

    0 in a cell that is `inside` (solid, every face on a solid cell and no surface
    sample in it: the surface does not pass through it, so all of it is in the solid);
    elsewhere the distance to the nearest of `samples` (the mesh's vertices and surface
    samples), which is at least the distance to the surface and so to the solid for a
    point outside it, and more than 0 for one inside.

    An open mesh's solid ends, across each hole, at the surface where the winding
    number is 1/2, far from any sample, and a cell may hold both sides of it. There
    `winding` ((k, 2, 2, 2) float: the winding number at the corners of the `corner_cells`
    ((k, 3) int), which are then left out of `inside`) decides point by point: a point
    where its trilinear interpolation exceeds 1/2 by `WINDING_MARGIN` is inside (0), any
    other keeps its distance to the samples, as the benchmark's measure counts it.

    Examples
    --------
    >>> inside = np.zeros((3, 3, 3), bool); inside[1, 1, 1] = True
    >>> solid = SolidDistance(np.array([[0.0, 0, 0]]), inside, np.zeros(3), 1.0)
    >>> solid.query(np.array([[1.5, 1.5, 1.5], [3.0, 4.0, 0.0]]))[0].tolist()
    [0.0, 5.0]
    >>> w = np.zeros((1, 2, 2, 2)); w[0, 0] = 1.0  # inside below x = 0.5 in cell (0, 0, 0)
    >>> solid = SolidDistance(np.array([[0.75, 0.5, 3.0]]), inside, np.zeros(3), 1.0,
    ...                       np.zeros((1, 3), int), w)
    >>> solid.query(np.array([[0.25, 0.5, 0.5], [0.75, 0.5, 0.5]]))[0].tolist()
    [0.0, 2.5]
    """

    #: A point counts as inside where the interpolated winding number exceeds 1/2 by
    #: this much: room for the fast winding number's error and the interpolation's.
    WINDING_MARGIN = 0.02

    def __init__(self, samples: np.ndarray, inside: np.ndarray, origin: np.ndarray,
                 cell_size: float, corner_cells: np.ndarray | None = None,
                 winding: np.ndarray | None = None):
        self.tree = cKDTree(samples)
        self.inside, self.origin, self.cell_size = inside, np.asarray(origin), cell_size
        self.corner_of = None  # grid of each cell's row in `winding`, -1 for none
        self.winding = winding
        if corner_cells is not None and len(corner_cells):
            self.corner_of = np.full(inside.shape, -1, dtype=np.int64)
            self.corner_of[tuple(np.asarray(corner_cells).T)] = np.arange(len(corner_cells))

    @property
    def open(self) -> bool:
        """Whether some cells are decided by the winding number (an open mesh's holes)."""
        return self.corner_of is not None

    def query(self, points: np.ndarray, distance_upper_bound: float = np.inf
              ) -> tuple[np.ndarray, None]:
        """The distance bound at each point (as cKDTree's ``query``: beyond
        `distance_upper_bound` it is inf, which spares the tree a far search)."""
        cell = (points - self.origin) / self.cell_size
        index = np.floor(cell).astype(np.int64)
        known = ((index >= 0) & (index < self.inside.shape)).all(axis=1)
        grid = known.copy()
        known[grid] = self.inside[tuple(index[grid].T)]
        if self.corner_of is not None:
            row = np.full(len(points), -1, dtype=np.int64)
            row[grid] = self.corner_of[tuple(index[grid].T)]
            near = np.nonzero(row >= 0)[0]
            if len(near):
                # Trilinear interpolation of the winding number at the cell's corners.
                f = cell[near] - index[near]
                w = self.winding[row[near]]
                for axis in range(3):
                    t = f[:, axis].reshape((-1,) + (1,) * (2 - axis))
                    w = w[:, 0] * (1 - t) + w[:, 1] * t
                known[near] = w > 0.5 + self.WINDING_MARGIN
        distance = np.zeros(len(points))
        if (~known).any():
            distance[~known] = self.tree.query(
                points[~known], distance_upper_bound=distance_upper_bound)[0]
        return distance, None


def surface_stray(hull, trees, eps_abs: float, skip=(), seed: int = 0,
                  stop_above: float | None = None, on_skip: np.ndarray | None = None
                  ) -> float:
    """The largest distance from `hull`'s surface (sampled about one point per
    (eps_abs / 3)^2, and its vertices) to the nearest point of `trees` (cKDTrees of
    points of the parts), leaving out samples inside any hull of `skip`.

    With `stop_above`, the samples are measured in blocks, the hull's vertices (where a
    hull sticks out most) first, and the first block that strays further returns its
    stray: a value above `stop_above`, not the largest (a join that fails needs no more).
    `on_skip` marks the hull's faces known to lie on a hull of `skip` (their samples and
    the hull's vertices, all of them in those hulls, are left out without a test).

    Examples
    --------
    >>> import trimesh
    >>> box = trimesh.creation.box((2.0, 2.0, 2.0))
    >>> centre = cKDTree(np.zeros((1, 3)))
    >>> round(surface_stray(box, [centre], 0.5), 6)  # its corners, sqrt(3) away
    1.732051
    >>> bool(surface_stray(box, [centre], 0.5, stop_above=1.0) > 1.0)
    True
    """
    samples, faces = _surface_samples(hull, eps_abs, seed)
    if on_skip is None:
        samples = np.concatenate([hull.vertices, samples])
    else:
        samples = samples[~on_skip[faces]]
    if skip and len(samples):
        scale = float(np.ptp(hull.vertices, axis=0).max())
        samples = samples[~points_in_hulls(samples, list(skip), tolerance=1e-9 * scale)]
    if not len(samples):
        return 0.0
    step = len(samples) if stop_above is None else STRAY_BLOCK
    stray = 0.0
    for start in range(0, len(samples), step):
        block = samples[start:start + step]
        stray = max(stray, float(np.min([tree.query(block)[0] for tree in trees],
                                        axis=0).max()))
        if stop_above is not None and stray > stop_above:
            break
    return stray


def _surface_samples(hull, eps_abs: float, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """About one point per (eps_abs / 3)^2 of `hull`'s surface (64 to MAX_SAMPLES), and
    the face each lies on (trimesh's seeded sampler)."""
    import trimesh

    count = int(min(MAX_SAMPLES, max(64, hull.area / (eps_abs / 3) ** 2)))
    return trimesh.sample.sample_surface(hull, count, seed=seed)


def joined_hull_distance(hull_p, hull_q, trees, eps_abs: float, seed: int = 0,
                         stop_above: float | None = None):
    """The joined hull of two hulls and the largest distance from its surface, outside
    both, to the parts (`trees`: a cKDTree of each part's sample points); with
    `stop_above`, any distance above it once one is found (:func:`surface_stray`).

    Examples
    --------
    >>> import trimesh
    >>> a = trimesh.creation.box((1.0, 1.0, 1.0)).apply_translation((0.5, 0, 0))
    >>> b = trimesh.creation.box((1.0, 1.0, 1.0)).apply_translation((-0.5, 0, 0))
    >>> grid = np.stack(np.meshgrid(*[np.linspace(-0.5, 0.5, 11)] * 3), -1).reshape(-1, 3)
    >>> trees = [cKDTree(grid + (0.5, 0, 0)), cKDTree(grid - (0.5, 0, 0))]
    >>> hull, distance = joined_hull_distance(a, b, trees, 0.1)
    >>> round(float(hull.volume), 6), distance  # two halves of a bar: nothing new
    (2.0, 0.0)
    """
    import trimesh

    joined = trimesh.convex.convex_hull(np.concatenate([hull_p.vertices, hull_q.vertices]))
    # Every vertex of the joined hull is one of P's or Q's, and a face whose three
    # vertices are all P's lies on P's hull (its plane supports P): only the faces that
    # bridge the two hulls need their samples tested against them.
    on_skip = np.zeros(len(joined.faces), dtype=bool)
    for hull in (hull_p, hull_q):
        on_skip |= _rows_in(joined.vertices, hull.vertices)[joined.faces].all(axis=1)
    return joined, surface_stray(joined, trees, eps_abs, skip=(hull_p, hull_q), seed=seed,
                                 stop_above=stop_above, on_skip=on_skip)


def _rows_in(rows: np.ndarray, among: np.ndarray) -> np.ndarray:
    """(len(rows),) bool: the row occurs, exactly, among the rows of `among`."""
    as_bytes = np.dtype((np.void, 3 * 8))
    return np.isin(np.ascontiguousarray(rows, dtype=float).view(as_bytes).ravel(),
                   np.ascontiguousarray(among, dtype=float).view(as_bytes).ravel())


def check_hulls(hulls: list, part_points: list[np.ndarray], part_own: list[np.ndarray],
                concavity: np.ndarray, eps_abs: float, margin: float = 0.0,
                solid: SolidDistance | None = None) -> tuple[list, np.ndarray, int]:
    """Measure every part's hull against the part's own points; rebuild the ones that
    stray past `eps_abs` less `margin` without the points borrowed from neighbours.

    A part's hull takes in the points of the neighbours' cells that touch it (so that
    hulls overlap rather than leave slits); where the part is thin beside a neighbour
    (the bars of a chair) that can add air the lattice never saw. The stray is measured
    as in the join (:func:`surface_stray`, to the part's points), the hull without the
    borrowed points kept when it strays less, and each part's concavity becomes the
    larger of its lattice value and its hull's measured stray. With `solid` (the
    collision-aware fit) the stray is measured to the solid, not to the part's points.

    Returns
    -------
    hulls, concavity, rebuilt
        The hulls, each part's concavity, and how many hulls were rebuilt.

    Examples
    --------
    >>> import trimesh
    >>> cube = np.stack(np.meshgrid(*[np.linspace(0, 1, 6)] * 3), -1).reshape(-1, 3)
    >>> points = np.concatenate([cube, [[0.5, 0.5, 1.5]]])  # one borrowed point above it
    >>> own = np.arange(len(points)) < len(cube)
    >>> hull = trimesh.convex.convex_hull(points)
    >>> hulls, concavity, rebuilt = check_hulls([hull], [points], [own], np.zeros(1), 0.1)
    >>> rebuilt, round(float(hulls[0].volume), 6)  # the cube's own hull
    (1, 1.0)
    """
    def check(i: int) -> tuple:  # (the hull, its stray, how many times it was rebuilt)
        hull, points, own = hulls[i], part_points[i], part_own[i]
        if not len(hull.faces):
            return hull, 0.0, 0
        tree = cKDTree(points) if solid is None else solid
        stray = surface_stray(hull, [tree], eps_abs)
        rebuilt = 0
        if stray > eps_abs - margin and own.sum() > 3:
            trimmed = hull_mesh(points[own])  # None when they span no volume
            if trimmed is not None:
                trimmed_stray = surface_stray(trimmed, [tree], eps_abs)
                if trimmed_stray < stray:
                    hull, stray = trimmed, trimmed_stray
                    rebuilt += 1
        if stray > eps_abs - margin and solid is not None and solid.open:
            clipped, clipped_stray = clip_strays(hull, solid, eps_abs, margin)
            if clipped_stray < stray:
                hull, stray = clipped, clipped_stray
                rebuilt += 1
        return hull, stray, rebuilt

    checked = thread_map(check, range(len(hulls)))  # each hull on its own
    concavity = np.maximum(np.asarray(concavity, dtype=float), [c[1] for c in checked])
    return [c[0] for c in checked], concavity, sum(c[2] for c in checked)


#: Depths, in cells, by which :func:`clip_strays` tries moving a hull's straying faces in.
CLIP_CELLS = (0.25, 0.5, 1.0)


def clip_strays(hull, solid: SolidDistance, eps_abs: float, margin: float = 0.0):
    """`hull` with the planes of its faces that stray past `eps_abs` less `margin` from
    `solid` moved in, by the least of :data:`CLIP_CELLS` that brings it within, or by
    the one that strays least; and its stray.

    An open mesh's hull spans each hole it meets from rim to rim, on or just outside the
    surface where the winding number is 1/2 that ends the solid there, and a point just
    outside it is as far from the solid as the hole's radius; a fraction of a cell in
    puts the face inside. The mesh beside the moved faces is left uncovered by that
    depth at most (a cell: a third of epsilon).

    Examples
    --------
    >>> import trimesh
    >>> w = np.zeros((1, 2, 2, 2)); w[0, :, :, 0] = 1.0  # inside below z = 0.5
    >>> solid = SolidDistance(np.array([[0.5, 0.5, 4.0]]), np.zeros((1, 1, 1), bool),
    ...                       np.zeros(3), 1.0, np.zeros((1, 3), int), w)
    >>> box = trimesh.creation.box((0.8, 0.8, 0.5)).apply_translation((0.5, 0.5, 0.25))
    >>> clipped, stray = clip_strays(box, solid, 1.0)
    >>> round(float(clipped.bounds[1, 2]), 6), stray  # the top moved in a quarter cell
    (0.25, 0.0)
    """
    samples, face = _surface_samples(hull, eps_abs)
    far = solid.query(samples)[0] > eps_abs - margin
    # One plane per straying face, coplanar faces once (a hull's facets are triangles).
    planes = np.unique(np.round(np.column_stack([
        hull.face_normals[face[far]],
        np.einsum("ij,ij->i", hull.face_normals[face[far]], samples[far])]), 9), axis=0)
    best, best_stray = hull, surface_stray(hull, [solid], eps_abs)
    for depth in CLIP_CELLS:
        clipped = hull
        for normal, offset in zip(planes[:, :3], planes[:, 3], strict=True):
            inward = offset - depth * solid.cell_size
            clipped = clipped.slice_plane(normal * inward, -normal, cap=True)
            if not len(clipped.faces):
                break
        clipped = hull_mesh(clipped.vertices) if len(clipped.faces) else None
        if clipped is None:
            continue
        stray = surface_stray(clipped, [solid], eps_abs)
        if stray < best_stray:
            best, best_stray = clipped, stray
        if stray <= eps_abs - margin:
            break
    return best, best_stray


def touching_sets(touching: np.ndarray, n: int) -> dict[int, set[int]]:
    """The parts each of parts 0..n-1 touches, from (E, 2) touching pairs.

    Examples
    --------
    >>> touching_sets(np.array([[0, 1], [1, 0], [2, 2]]), 3)
    {0: {1}, 1: {0}, 2: set()}
    """
    neighbours: dict[int, set[int]] = {i: set() for i in range(n)}
    for p, q in np.unique(np.sort(np.asarray(touching), axis=1), axis=0).tolist():
        if p != q:
            neighbours[p].add(q)
            neighbours[q].add(p)
    return neighbours


def merge_hulls(hulls: list, part_points: list[np.ndarray], concavity: np.ndarray,
                touching: np.ndarray, eps_abs: float, margin: float = 0.0,
                solid: SolidDistance | None = None) -> tuple[list, np.ndarray, np.ndarray]:
    """Join touching parts, least stray first, while the joined hull stays within
    `eps_abs` less `margin` of them (see the module notes).

    Parameters
    ----------
    hulls : list of trimesh.Trimesh
        One convex hull per part.
    part_points : list of (k, 3) float
        Sample points of each part (its hull's building points, the centres of its inner
        cells that touch another part).
    concavity : (P,) float
        Each part's concavity (input units).
    touching : (E, 2) int
        Pairs of parts that share a face.
    eps_abs : float
    margin : float
        Room kept for what the joined hull's surface sampling can miss (half a cell).
    solid : SolidDistance, optional
        The collision-aware fit: the joined hull's stray is measured to the solid (it
        may cover other parts' volume), not to the two parts' points.

    Returns
    -------
    hulls, concavity, group
        The hulls and concavities after joining, and for each input part the index of
        the part it ended in.
    """
    n = len(hulls)
    group = np.arange(n)
    if n < 2 or not len(touching):
        return list(hulls), np.asarray(concavity, dtype=float), group
    hulls = dict(enumerate(hulls))
    conc = dict(enumerate(np.asarray(concavity, dtype=float).tolist()))
    trees = {i: cKDTree(p) if solid is None else solid for i, p in enumerate(part_points)}
    members = {i: [i] for i in range(n)}
    neighbours = touching_sets(touching, n)
    heap: list[tuple[float, int, int]] = []
    found: dict[tuple[int, int], tuple] = {}

    def join(pair: tuple[int, int]):  # (joined hull, its cost), None if over
        p, q = pair
        if conc[p] > eps_abs or conc[q] > eps_abs:
            return None
        joined, stray = joined_hull_distance(
            hulls[p], hulls[q], [trees[p]] if solid is not None else [trees[p], trees[q]],
            eps_abs, stop_above=eps_abs - margin)
        cost = max(conc[p], conc[q], stray)
        return (joined, cost) if cost <= eps_abs - margin else None

    def consider(pairs: list[tuple[int, int]]) -> None:  # measured on the worker threads
        for pair, joined in zip(pairs, thread_map(join, pairs), strict=True):
            if joined is not None:
                found[pair] = joined
                heapq.heappush(heap, (joined[1], *pair))

    consider([(p, q) for p in range(n) for q in sorted(neighbours[p]) if p < q])
    next_id = n
    while heap:
        cost, p, q = heapq.heappop(heap)
        if p not in hulls or q not in hulls:
            continue  # one of them was joined already
        joined, _ = found.pop((p, q))
        r = next_id
        next_id += 1
        hulls[r], conc[r] = joined, cost
        members[r] = members.pop(p) + members.pop(q)
        both = trees.pop(p), trees.pop(q)
        trees[r] = solid if solid is not None else cKDTree(np.concatenate(
            [tree.data for tree in both]))
        neighbours[r] = (neighbours.pop(p) | neighbours.pop(q)) - {p, q}
        for other in neighbours[r]:
            neighbours[other] -= {p, q}
            neighbours[other].add(r)
        del hulls[p], hulls[q], conc[p], conc[q]
        consider([(min(r, other), max(r, other)) for other in sorted(neighbours[r])])
    order = sorted(hulls, key=lambda k: min(members[k]))
    for index, k in enumerate(order):
        group[members[k]] = index
    return [hulls[k] for k in order], np.array([conc[k] for k in order]), group
