"""Triangle meshes in, solid voxel grids out (DESIGN.md section 2, cell-graph backend).

Inside is what the generalised winding number says (|w| > 1/2 at the cell centre), the
test the hulls are judged by (:mod:`convexdecomp.solid.measure`), so that parts, hulls
and the measure agree on open scans and non-manifold models too. For a closed surface it
equals ray parity, which is cheaper and needs no orientation: one ray per cell column
along each of the three axes, voted (two of three); that is used for one closed piece
(closed pieces that overlap would leave their overlap empty). Other meshes get their faces turned
to agree (trimesh's fix_winding, on a copy) and the winding number at the cell centres
(libigl's fast winding number: a tree of dipole expansions), coarse to fine: cells far from
the surface take the side of their block's corners (:func:`_winding_fill`). Cells that the surface
passes through are solid too, so thin shells and open sheets keep their cells and the
union of part hulls can cover the whole surface.

Rays are written by hand: each triangle is rasterised onto the column grid of an axis
(barycentric test of the column centres in its bounding box), and a running sum along the
column turns crossing heights into parity, all vectorised; trimesh's ray casters need one
query per ray and an optional spatial index.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import ndimage

from ..arrays import cross3, ranges, referenced
from ..errors import InputError
from ..io.readers import check_finite
from ..memory import check_memory

__all__ = ["SolidGrid", "load_mesh", "voxelize", "surface_samples", "closed_surface",
           "solid_centroid"]

#: Most surface samples drawn (they decide which cells the surface passes through).
MAX_SAMPLES = 400_000


@dataclass(frozen=True)
class SolidGrid:
    """A boolean grid of the solid: cell (i, j, k) has centre origin + (i, j, k, +0.5) * h.

    `samples` are the surface points (vertices first) that marked the surface's cells.
    """

    mask: np.ndarray
    origin: np.ndarray
    cell_size: float
    inside_test: str
    samples: np.ndarray


def load_mesh(source):
    """A trimesh.Trimesh from a path, a mesh or a scene (joined in world frame).

    Vertices are merged by position (texture and normal seams do not open the surface).

    Examples
    --------
    >>> import trimesh
    >>> load_mesh(trimesh.creation.box()).is_watertight
    True
    """
    import trimesh

    if isinstance(source, trimesh.Trimesh | trimesh.Scene):
        loaded, name = source, f"the given {type(source).__name__}"
    else:
        path = Path(source)
        name = f"mesh {str(path)!r}"
        if not path.exists():
            raise InputError(f"{name} does not exist")
        try:
            loaded = trimesh.load(path, process=False)
        except Exception as exc:  # trimesh raises many kinds for a broken file
            raise InputError(f"cannot read {name} ({type(exc).__name__}: {exc})") from None
    if isinstance(loaded, trimesh.Scene):
        parts = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh)]
        if not parts:
            raise InputError(f"{name} holds no triangle mesh")
        mesh = trimesh.util.concatenate(parts)
    elif isinstance(loaded, trimesh.Trimesh):
        mesh = loaded
    else:
        raise InputError(f"{name} holds no triangle mesh (got "
                         f"{type(loaded).__name__}); for a point set use .xyz or .npy")
    check_finite(np.asarray(mesh.vertices), name)
    try:
        # A new Trimesh: the caller's mesh is never changed. One merge by position (no
        # texture or normal seams) and the degenerate faces dropped, vectorised: trimesh's
        # process=True and nondegenerate_faces() do the same in several passes each.
        vertices, faces = _merged(np.asarray(mesh.vertices, dtype=np.float64),
                                  np.asarray(mesh.faces, dtype=np.int64))
        faces = faces[_nondegenerate(vertices, faces)]
        vertices, faces = referenced(vertices, faces)
        mesh = trimesh.Trimesh(vertices, faces, process=False)
    except Exception as exc:  # faces naming missing vertices, and the like
        raise InputError(f"{name} is malformed ({type(exc).__name__}: {exc})") from None
    if len(mesh.faces) == 0:
        raise InputError(f"{name} has no usable triangles (empty or all degenerate)")
    if not np.ptp(mesh.vertices, axis=0).min() > 0:
        raise InputError("the mesh is flat (zero extent along one axis): no solid to cut")
    return mesh


#: Faces per block of the per-face tests (their temporaries stay some tens of MB).
FACE_BLOCK = 1 << 18


def _merged(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """trimesh's merge_vertices by position alone, with the same result (the referenced
    vertices rounded to its merge digits, one kept per position in order of first use)
    from one lexicographic sort of the integer rows: trimesh hashes rows of large
    integers as bytes, several times slower on millions of vertices."""
    import trimesh

    referenced = np.zeros(len(vertices), dtype=bool)
    referenced[faces] = True
    used = np.flatnonzero(referenced)
    digits = trimesh.util.decimal_to_digits(trimesh.tol.merge)
    rows = (vertices[used] * 10.0**digits).round().astype(np.int64)
    order = np.lexsort(rows.T[::-1])  # stable: a position's first use leads its run
    ordered = rows[order]
    start = np.ones(len(order), dtype=bool)
    start[1:] = (ordered[1:] != ordered[:-1]).any(axis=1)
    group = np.cumsum(start) - 1  # position rank of each sorted row
    first = order[start]  # first use of each position, in position order
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(len(first))  # order of first use
    inverse = np.zeros(len(vertices), dtype=np.int64)
    inverse[used[order]] = rank[group]
    return vertices[used[np.sort(first)]], inverse[faces]


def _nondegenerate(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Faces whose smallest height (twice the area over the longest side) exceeds
    trimesh's merge tolerance, as trimesh's own test (in blocks of faces: on millions of
    faces whole-mesh temporaries would cost more memory than the mesh)."""
    import trimesh

    keep = np.empty(len(faces), dtype=bool)
    for start in range(0, len(faces), FACE_BLOCK):
        block = faces[start:start + FACE_BLOCK]
        a, b, c = (vertices[block[:, k]] for k in range(3))
        normal = cross3(b - a, c - a)
        area2_sq = np.einsum("ij,ij->i", normal, normal)  # (twice the area)^2
        longest_sq = np.maximum.reduce([np.einsum("ij,ij->i", u, u)
                                        for u in (b - a, c - b, a - c)])
        keep[start:start + FACE_BLOCK] = area2_sq > trimesh.tol.merge**2 * longest_sq
    return keep


def closed_surface(mesh) -> tuple[bool, bool]:
    """(watertight, consistently wound): every edge is in exactly two faces, which run
    along it in opposite directions. One sort of the edges: each undirected edge's key
    carries its direction in the lowest bit, so the two uses of an edge sort side by
    side and must carry bits 0 and 1.

    Examples
    --------
    >>> import trimesh
    >>> box = trimesh.creation.box()
    >>> closed_surface(box), closed_surface(box.slice_plane([0, 0, 0], [0, 0, 1]))
    ((True, True), (False, False))
    """
    faces = np.asarray(mesh.faces, dtype=np.int64)
    a = faces.ravel()
    b = np.roll(faces, -1, axis=1).ravel()
    n = int(faces.max()) + 1 if len(faces) else 1
    keys = np.sort((np.minimum(a, b) * n + np.maximum(a, b)) * 2 + (a > b))
    if len(keys) % 2:
        return False, False
    first, second = keys[0::2], keys[1::2]
    paired = (first >> 1) == (second >> 1)
    alone = np.ones(len(first), dtype=bool)  # no edge used by three or more faces
    alone[:-1] = (second[:-1] >> 1) != (first[1:] >> 1)
    watertight = bool(paired.all() and alone.all())
    return watertight, watertight and bool(((first & 1) == 0).all() and (second & 1).all())


def solid_centroid(mesh) -> np.ndarray | None:
    """Centre of mass of a closed, outward-wound mesh (the signed tetrahedra from the
    origin), None if its volume is not positive. Vectorised over the faces: trimesh's
    mass_properties computes the whole inertia tensor for it."""
    a, b, c = (mesh.vertices[mesh.faces[:, k]] for k in range(3))
    six_volume = np.einsum("ij,ij->i", a, cross3(b, c))
    total = six_volume.sum()
    if not total > 0:
        return None
    return (six_volume @ (a + b + c)) / (4.0 * total)


def surface_samples(mesh, spacing: float) -> np.ndarray:
    """The mesh's vertices and points on its surface about `spacing` apart (seeded).

    The points are trimesh's sample_surface(mesh, count, seed=0), drawn the same way
    from the same numbers, but with the edge vectors of the picked faces only (trimesh
    makes them, and caches every face's triangle and cross product, for all faces).
    """
    vertices, faces = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    area = np.empty(len(faces))
    for start in range(0, len(faces), FACE_BLOCK):  # trimesh's area_faces, in blocks
        block = faces[start:start + FACE_BLOCK]
        a, b, c = (vertices[block[:, k]] for k in range(3))
        area[start:start + FACE_BLOCK] = np.sqrt((cross3(b - a, c - b) ** 2).sum(axis=1)) / 2.0
    count = int(min(MAX_SAMPLES, max(1000, area.sum() / spacing**2)))
    weight_cum = np.cumsum(area)
    random = np.random.default_rng(0).random
    face_index = np.searchsorted(weight_cum, random(count) * weight_cum[-1])
    picked = faces[face_index]
    origins = vertices[picked[:, 0]]
    vectors = vertices[picked[:, 1:]] - origins[:, None, :]
    lengths = random((count, 2, 1))
    lengths[lengths.sum(axis=1).reshape(-1) > 1.0] -= 1.0
    lengths = np.abs(lengths)
    points = (vectors * lengths).sum(axis=1) + origins
    return np.concatenate([vertices, points])


def _body_count(mesh) -> int:
    """Connected pieces of the vertex graph (trimesh's body_count, without building and
    caching its sparse edge matrix and labels)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    faces = np.asarray(mesh.faces)
    n = len(mesh.vertices)
    rows = faces.ravel()
    cols = np.roll(faces, -1, axis=1).ravel()  # the edges a-b, b-c, c-a
    graph = coo_matrix((np.ones(len(rows), dtype=np.int8), (rows, cols)), shape=(n, n))
    return int(connected_components(graph, directed=False)[0])


def voxelize(mesh, cell_size: float, closed: tuple[bool, bool] | None = None) -> SolidGrid:
    """The solid of `mesh` on a grid of cells of side `cell_size` (one empty cell around);
    `closed` is :func:`closed_surface` of the mesh (found if not given), which picks the
    inside test.

    Examples
    --------
    >>> import trimesh
    >>> grid = voxelize(trimesh.creation.box((4.0, 2.0, 2.0)), 0.5)
    >>> grid.mask.shape, bool(grid.mask[1:-1, 1:-1, 1:-1].all()), grid.inside_test
    ((10, 6, 6), True, 'watertight: ray parity fill')
    """
    h = float(cell_size)
    origin = mesh.bounds[0] - h
    shape = tuple((np.ceil((mesh.bounds[1] - origin) / h) + 1).astype(int).tolist())
    # Votes, crossings and their running sum, or the winding fill's values, distances and
    # corner bounds: about 32 bytes per cell of the box.
    check_memory(32.0 * float(np.prod(np.asarray(shape, dtype=float))),
                 f"the voxel grid ({' x '.join(map(str, shape))} cells)",
                 "raise epsilon or lower --resolution")
    watertight, wound = closed_surface(mesh) if closed is None else closed
    # Every cell the surface passes through is solid, whatever the inside test says.
    samples = surface_samples(mesh, h / 2)
    cells = np.clip(np.floor((samples - origin) / h).astype(np.int64), 0, np.array(shape) - 1)
    surface = np.zeros(shape, dtype=bool)
    surface[tuple(cells.T)] = True
    if watertight and _body_count(mesh) == 1:
        # One closed surface: parity needs no orientation (right even for inconsistent
        # winding). Closed pieces that overlap would leave their overlap empty.
        solid, test = _parity_fill(mesh, origin, h, shape), "watertight: ray parity fill"
    else:
        solid = _winding_fill(mesh if wound else _consistently_wound(mesh), origin, h, shape,
                              surface)
        test = ("not watertight: generalised winding number" if not watertight else
                "watertight pieces: generalised winding number")
    solid |= surface
    return SolidGrid(solid, origin, h, test, samples)


def _parity_fill(mesh, origin, h: float, shape) -> np.ndarray:
    """Cells whose rays along the three axes cross the surface an odd number of times
    below their centre, two votes of three."""
    votes = np.zeros(shape, dtype=np.uint8)
    # In cell units; by vertex, then gathered (the same numbers as from mesh.triangles,
    # without making and caching a second copy of every triangle).
    triangles = ((np.asarray(mesh.vertices) - origin) / h)[np.asarray(mesh.faces)]
    # Bounding boxes by pairwise minima of the corners: far faster than a reduction
    # along the short axis of a (triangles, 3, 3) array.
    low = np.minimum(np.minimum(triangles[:, 0], triangles[:, 1]), triangles[:, 2])
    high = np.maximum(np.maximum(triangles[:, 0], triangles[:, 1]), triangles[:, 2])
    for axis in range(3):
        votes += _parity(triangles, shape, axis, low, high)
    return votes >= 2


#: Block sides (in cells) of the coarse-to-fine winding fill, coarsest first.
WINDING_LEVELS = (4, 2)
#: A block is filled from its corners only if all of them are this far from 1/2.
WINDING_MARGIN = 0.1


def _consistently_wound(mesh):
    """A copy of `mesh` with each connected piece's faces turned to agree (the winding
    number of a mesh whose faces disagree means little)."""
    import trimesh

    copy = mesh.copy()
    trimesh.repair.fix_winding(copy)
    return copy


def winding_magnitude(mesh, points: np.ndarray) -> np.ndarray:
    """|generalised winding number| of `mesh` at each point (libigl's fast winding
    number: a tree of dipole expansions); an inside-out mesh counts as an outward one.

    Examples
    --------
    >>> import trimesh
    >>> winding_magnitude(trimesh.creation.box(), np.array([[0.0, 0, 0], [2, 0, 0]])).round(2)
    array([1., 0.])
    """
    import igl

    return np.abs(np.asarray(igl.fast_winding_number(
        np.ascontiguousarray(mesh.vertices, dtype=np.float64),
        np.ascontiguousarray(mesh.faces, dtype=np.int64),
        np.ascontiguousarray(points, dtype=np.float64))))


def _winding_fill(mesh, origin, h: float, shape, surface: np.ndarray) -> np.ndarray:
    """Cells whose centre has a generalised winding number above 1/2 in magnitude (an
    inside-out mesh counts as well as an outward one); `surface` marks the cells the
    surface passes through, which are solid anyway and are not evaluated.

    Coarse to fine, because the winding number costs 5 to 30 us a point and most cells lie
    far from the surface. Off the surface the winding number is harmonic, so it changes
    only on the scale of the distance to the surface: a cell more than ``s`` cells from
    every surface cell lies in a block of side ``s`` (lattice points every ``s`` cells)
    whose corners are all off the surface, and if all eight corners are on the same side
    of 1/2, by :data:`WINDING_MARGIN` at least, the cell takes that side. A plane of
    level 1/2 through the block would leave a corner on either side (a half-space meeting
    a box holds one of its corners); the margin keeps curved level sets near a corner out.
    The other cells are evaluated one by one: about a fifth of the box at epsilon / 3
    cells, the same cells as evaluating every centre on the shared meshes, 2 to 3 times
    faster.
    """
    shape = tuple(shape)
    gap = ndimage.distance_transform_cdt(~surface, metric="chessboard")
    axes = [origin[k] + (np.arange(n) + 0.5) * h for k, n in enumerate(shape)]
    winding = np.full(shape, np.nan)

    def evaluate(where: np.ndarray) -> None:
        index = np.nonzero(where & np.isnan(winding))
        if len(index[0]):
            centres = np.column_stack([axes[k][index[k]] for k in range(len(shape))])
            winding[index] = winding_magnitude(mesh, centres)

    inside = np.zeros(shape, dtype=bool)
    open_ = gap > 0  # off the surface, not decided yet
    for side in WINDING_LEVELS:
        ticks = [np.unique(np.r_[np.arange(0, n, side), n - 1]) for n in shape]
        candidate = open_ & (gap > side)
        if not candidate.any():
            break
        corners = np.zeros(shape, dtype=bool)
        corners[np.ix_(*ticks)] = True
        evaluate(corners & ndimage.maximum_filter(candidate, size=2 * side + 1))
        # Each cell's block: the ticks at or below it and the next ones.
        low_tick = [np.minimum(np.searchsorted(t, np.arange(n), side="right") - 1, len(t) - 2)
                    for t, n in zip(ticks, shape, strict=True)]
        at_ticks = winding[np.ix_(*ticks)]
        least = np.full(shape, np.inf)
        most = np.full(shape, -np.inf)
        for offset in np.ndindex(*(2,) * len(shape)):
            value = at_ticks[np.ix_(*(t + o for t, o in zip(low_tick, offset, strict=True)))]
            least, most = np.fmin(least, value), np.fmax(most, value)
        # NaN corners (never evaluated: near the surface) leave fmin/fmax to the others,
        # but such a cell is within `side` of the surface, so not a candidate.
        filled = candidate & (least >= 0.5 + WINDING_MARGIN)
        empty = candidate & (most <= 0.5 - WINDING_MARGIN)
        inside |= filled
        open_ &= ~(filled | empty)
    evaluate(open_)
    inside[open_] = winding[open_] > 0.5
    return inside


# Rays run through column centres moved by this much (in cells), so that no ray meets a
# mesh edge or vertex exactly on ordinary models (axis-aligned CAD grids included).
_JITTER = (0.0137, 0.0071)


def _parity(triangles: np.ndarray, shape: tuple[int, ...], axis: int,
            low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """(shape) uint8: 1 where the ray along `axis` has crossed the surface an odd number
    of times before the cell centre (`low`, `high`: each triangle's bounding box)."""
    u, v = [a for a in range(3) if a != axis]
    pu, pv, pz = triangles[:, :, u], triangles[:, :, v], triangles[:, :, axis]
    # Columns (i, j) with centres (i + 0.5 + jitter) in each triangle's bounding box.
    i0 = np.ceil(low[:, u] - 0.5 - _JITTER[0]).astype(np.int64)
    i1 = np.floor(high[:, u] - 0.5 - _JITTER[0]).astype(np.int64)
    j0 = np.ceil(low[:, v] - 0.5 - _JITTER[1]).astype(np.int64)
    j1 = np.floor(high[:, v] - 0.5 - _JITTER[1]).astype(np.int64)
    ni, nj = np.maximum(i1 - i0 + 1, 0), np.maximum(j1 - j0 + 1, 0)
    tri, local = ranges(np.zeros(len(triangles), dtype=np.int64), ni * nj)
    ci = i0[tri] + local // np.maximum(nj[tri], 1)
    cj = j0[tri] + local % np.maximum(nj[tri], 1)
    x = ci + 0.5 + _JITTER[0]
    y = cj + 0.5 + _JITTER[1]
    ax, ay = pu[tri, 0], pv[tri, 0]
    bx, by = pu[tri, 1] - ax, pv[tri, 1] - ay
    cx, cy = pu[tri, 2] - ax, pv[tri, 2] - ay
    det = bx * cy - by * cx
    ok = np.abs(det) > 1e-12
    det = np.where(ok, det, 1.0)
    s = ((x - ax) * cy - (y - ay) * cx) / det
    t = ((y - ay) * bx - (x - ax) * by) / det
    hit = ok & (s >= 0) & (t >= 0) & (s + t <= 1)
    z = pz[tri, 0] + s * (pz[tri, 1] - pz[tri, 0]) + t * (pz[tri, 2] - pz[tri, 0])
    ci, cj, z = ci[hit], cj[hit], z[hit]
    # A crossing at height z flips every cell centre above it: k + 0.5 > z.
    k = np.clip(np.floor(z + 0.5).astype(np.int64), 0, shape[axis])
    flips = np.zeros((shape[u], shape[v], shape[axis] + 1), dtype=np.int32)
    np.add.at(flips, (ci, cj, k), 1)
    odd = (np.cumsum(flips, axis=2)[:, :, :-1] & 1).astype(np.uint8)
    return np.moveaxis(odd, [0, 1, 2], [u, v, axis])
