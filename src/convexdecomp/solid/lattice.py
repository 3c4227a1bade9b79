"""The cell lattice an input is decomposed on: one rule for meshes, grids and point sets.

The cells follow epsilon, not the input's resolution: a concavity under about three
cells can be neither seen nor cut, and one finer than that only costs time and memory.
So the cell size is epsilon / 3, with at most 120 cells along the longest side in 3D
(:data:`MAX_LATTICE_CELLS` in a cube of that side, in any dimension), and never finer
than the input itself:

- a mesh is voxelised at that size (:func:`convexdecomp.solid.voxels.voxelize`);
- a boolean grid whose cells are finer is pooled: each block of k x k x k cells becomes
  one cell, solid where any of its cells is (the pooled solid contains the input's);
- a point set becomes the grid of cells holding a point, at least three times the
  points' spacing so that random samples fill the cells (about 1 % are left empty),
  with the one-cell gaps that sampling leaves closed (a gap under a cell is below what
  epsilon can see).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError, cKDTree

from ..memory import check_memory

__all__ = ["CELLS_PER_EPSILON", "MAX_LATTICE_CELLS", "cell_size_rule", "dyadic", "pool_grid",
           "PointLattice", "point_lattice", "grid_extent", "sample_spacing", "ShapeFrame",
           "shape_axes"]

#: Cells per epsilon: a concavity under about 3 cells can be neither seen nor cut.
CELLS_PER_EPSILON = 3.0
#: Most cells in a cube whose side is the longest of the bounding box (120 a side in 3D).
MAX_LATTICE_CELLS = 120**3
#: Significant bits of a cell size (at most 1.6 % finer than epsilon / 3).
CELL_BITS = 7
#: A point set's cells are at least this many times its sample spacing.
POINT_SPACINGS_PER_CELL = 3.0
#: Points whose nearest neighbour distances estimate the spacing.
SPACING_SAMPLE = 20_000


def cell_size_rule(extents, eps_abs: float, finest: float = 0.0,
                   finest_reason: str = "", *, shape_lattice: bool = False
                   ) -> tuple[float, str]:
    """The cell size for a bounding box of sides `extents`, and the rule that set it.

    `shape_lattice` (meshes): the cap's lattice whatever epsilon, so that a larger epsilon
    cuts the same pieces by the same planes and only stops sooner (the hull counts of the
    shared meshes then fall as epsilon grows, where epsilon / 3 cells saw thin walls and
    holes with fewer cells: the wallhole got 5, 5, 7 hulls at ``--epsilon-coacd`` 0.05,
    0.08, 0.12, now 5, 5, 5). It costs time at a large epsilon, not at CoACD's 0.05 or
    below, where the cap holds anyway.

    The size is rounded down to :data:`CELL_BITS` significant bits, so that a size found
    from a shape's slightly rounded extent or epsilon is still the same number, and the
    cell centres are exact binary fractions. Down, also from the cap (up to 1.6 % more
    cells along a side): a coarser lattice costs hulls (rounded up at the cap, where
    ``--epsilon-coacd 0.05`` lands, teddy, ob_chair_gothic and torus1 had 21, 15 and 16
    hulls; rounded down 18, 11 and 14; before the rounding 16, 13 and 14).

    Examples
    --------
    >>> cell_size_rule([1.0, 1.0, 1.0], 0.03)  # 0.01, to 7 bits
    (0.0098876953125, 'epsilon / 3')
    >>> h, rule = cell_size_rule([12.0, 1.0, 1.0], 0.03)
    >>> h, rule
    (0.099609375, 'capped at 120 cells along the longest side (epsilon / 3 is finer)')
    >>> cell_size_rule([1.0, 1.0, 1.0], 0.3, shape_lattice=True)[0]  # 1 / 120, not 0.1
    0.00830078125
    """
    extents = np.asarray(extents, dtype=float)
    side = round(MAX_LATTICE_CELLS ** (1.0 / len(extents)))  # 120 in 3D, 36 in 4D
    h, rule = dyadic(eps_abs / CELLS_PER_EPSILON, up=False), "epsilon / 3"
    if extents.max() / h > side:
        h, rule = dyadic(extents.max() / side), (
            f"capped at {side} cells along the longest side (epsilon / 3 is finer)")
    elif shape_lattice and extents.max() / h < side:
        h, rule = dyadic(extents.max() / side), (
            f"{side} cells along the longest side (a mesh's lattice, whatever epsilon)")
    if finest > h:
        h, rule = finest, finest_reason
    return float(h), rule


def dyadic(x: float, up: bool = False) -> float:
    """`x` rounded down (`up`: up) to :data:`CELL_BITS` significant bits.

    Examples
    --------
    >>> dyadic(0.1), dyadic(0.1, up=True), dyadic(0.75)
    (0.099609375, 0.1005859375, 0.75)
    """
    mantissa, exponent = np.frexp(float(x))  # x = mantissa * 2**exponent, 0.5 <= m < 1
    scaled = mantissa * 2.0**CELL_BITS
    return float(np.ldexp(np.ceil(scaled) if up else np.floor(scaled),
                          int(exponent) - CELL_BITS))


def pool_grid(mask: np.ndarray, factor: int) -> np.ndarray:
    """Blocks of ``factor`` cells along every axis as one cell, True where any is.

    Examples
    --------
    >>> pool_grid(np.eye(4, dtype=bool), 2).tolist()
    [[True, False], [False, True]]
    """
    if factor <= 1:
        return mask
    shape = [-(-n // factor) * factor for n in mask.shape]
    padded = np.zeros(shape, dtype=bool)
    padded[tuple(slice(0, n) for n in mask.shape)] = mask
    blocks = []
    for n in shape:
        blocks += [n // factor, factor]
    return padded.reshape(blocks).any(axis=tuple(range(1, 2 * mask.ndim, 2)))


@dataclass(frozen=True)
class PointLattice:
    """A point set's cells: the solid `mask`, its `origin`, the cell size, the cell of
    every point (grid index, (N, n)) and the rule that set the size."""

    mask: np.ndarray
    origin: np.ndarray
    cell_size: float
    point_cell: np.ndarray
    rule: str
    spacing: float


def point_lattice(points: np.ndarray, eps_abs: float) -> PointLattice:
    """The cells of a point set (see the module's notes), one pass over the points.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> cube = rng.uniform(0, 1, (20000, 3))
    >>> lattice = point_lattice(cube, 0.375)
    >>> lattice.cell_size, bool(lattice.mask.all())  # a full cube: no gap left
    (0.125, True)
    """
    points = np.asarray(points, dtype=float)
    spacing = sample_spacing(points)
    low, high = points.min(axis=0), points.max(axis=0)
    h, rule = cell_size_rule(high - low, eps_abs, POINT_SPACINGS_PER_CELL * spacing,
                             f"{POINT_SPACINGS_PER_CELL:g} x the points' spacing (sparser "
                             "than epsilon / 3)")
    shape = np.floor((high - low) / h).astype(np.int64) + 1
    check_memory(2.0 * float(np.prod(shape.astype(float))),
                 f"the cell grid of the point set ({' x '.join(map(str, shape))} cells)",
                 "raise epsilon")
    index = np.minimum(np.floor((points - low) / h).astype(np.int64), shape - 1)
    mask = np.zeros(tuple(shape.tolist()), dtype=bool)
    mask[tuple(index.T)] = True
    # Close the gaps of one cell that sampling leaves inside: a cell is filled if it
    # lies between two filled cells along some axis (never outside the points' hull).
    mask |= _between_filled(mask)
    return PointLattice(mask, low, h, index, rule, spacing)


def _between_filled(mask: np.ndarray) -> np.ndarray:
    """Empty cells with filled face neighbours on both sides along some axis."""
    filled = np.zeros_like(mask)
    for axis in range(mask.ndim):
        before = np.roll(mask, 1, axis=axis)  # the wrapped-round layer is cleared below
        after = np.roll(mask, -1, axis=axis)
        edge = [slice(None)] * mask.ndim
        edge[axis] = 0
        before[tuple(edge)] = False
        edge[axis] = -1
        after[tuple(edge)] = False
        filled |= before & after
    return filled & ~mask


def sample_spacing(points: np.ndarray) -> float:
    """Median distance from a point to its nearest neighbour, from a seeded sample."""
    if len(points) < 2:
        return 0.0
    tree = cKDTree(points, balanced_tree=False, compact_nodes=False)  # faster to build
    rng = np.random.default_rng(0)
    sample = points if len(points) <= SPACING_SAMPLE else points[
        rng.choice(len(points), SPACING_SAMPLE, replace=False)]
    distance = tree.query(sample, k=2)[0][:, 1]
    return float(np.median(distance))


def grid_extent(mask: np.ndarray, cell_size: float) -> tuple[float, np.ndarray, np.ndarray]:
    """R (largest distance from the cells' centroid to a cell corner), the centroid and
    the bounding box sides of a boolean grid, without listing its cells.

    Along a column of the last axis the distance to the centroid is largest at one of
    the column's ends, so only the first and last True cell of every column count.

    Examples
    --------
    >>> radius, centre, sides = grid_extent(np.ones((2, 2, 2), bool), 1.0)
    >>> round(radius, 4), centre.tolist(), sides.tolist()
    (1.7321, [1.0, 1.0, 1.0], [2.0, 2.0, 2.0])
    """
    dim = mask.ndim
    total = float(np.count_nonzero(mask))
    centre = np.empty(dim)
    sides = np.empty(dim)
    for axis in range(dim):
        counts = np.count_nonzero(mask, axis=tuple(a for a in range(dim) if a != axis))
        present = np.nonzero(counts)[0]
        centre[axis] = (np.arange(len(counts)) + 0.5) @ counts / total
        sides[axis] = present[-1] - present[0] + 1
    filled = mask.any(axis=-1)
    columns = np.argwhere(filled)
    first = np.argmax(mask, axis=-1)[filled]
    last = mask.shape[-1] - 1 - np.argmax(mask[..., ::-1], axis=-1)[filled]
    ends = np.concatenate([np.column_stack([columns, first]), np.column_stack([columns, last])])
    corners = np.array(np.meshgrid(*[[0.0, 1.0]] * dim, indexing="ij")).reshape(dim, -1).T
    radius = 0.0
    for corner in corners:  # 2^n passes over the column ends, no (ends x corners) array
        radius = max(radius, float(np.linalg.norm(ends + corner - centre, axis=1).max()))
    return radius * cell_size, centre * cell_size, sides * cell_size


@dataclass(frozen=True)
class ShapeFrame:
    """The frame a mesh is decomposed in: its axes (`rotation`, rows: the frame's axes in
    the user's coordinates), the lower corner of its box along them, and a power of two
    at least its longest side as the unit.

    The lattice, the plane tries and every tie between them follow the world's grid
    unless the numbers the engine sees are the shape's own: a mesh a million sizes from
    the origin has its cell centres rounded at 1e-10 of its size, and a plane through a
    cell centre then parts its neighbours as the rounding decides. In this frame the
    shift by the corner is exact where the coordinates lie close together (Sterbenz), the
    division by a power of two is exact, and a mesh moved anywhere gives the engine the
    same numbers up to the rounding of its own input; the same rotated gives the same
    numbers if `rotation` turns with it (:func:`convexdecomp.solid.api.shape_axes`).

    Examples
    --------
    >>> frame = ShapeFrame.of(np.array([[1e6, 1e6, 1e6], [1e6 + 3, 1e6 + 1, 1e6 + 2]]))
    >>> frame.scale, frame.to_unit(np.array([[1e6 + 3, 1e6 + 1, 1e6 + 2]])).tolist()
    (4.0, [[0.75, 0.25, 0.5]])
    >>> frame.to_user(np.array([[0.75, 0.25, 0.5]])).tolist()
    [[1000003.0, 1000001.0, 1000002.0]]
    """

    rotation: np.ndarray
    corner: np.ndarray
    scale: float

    @classmethod
    def of(cls, points: np.ndarray, rotation: np.ndarray | None = None) -> ShapeFrame:
        """The frame of `points` along the axes `rotation` (a proper rotation; None: the
        user's axes)."""
        rotation = np.eye(points.shape[1]) if rotation is None else np.asarray(rotation, float)
        turned = _turn(points, rotation)
        low = turned.min(axis=0)
        extent = float(np.max(turned.max(axis=0) - low))
        scale = 2.0 ** int(np.ceil(np.log2(extent))) if extent > 0 else 1.0
        return cls(rotation, low, scale)

    @property
    def turned(self) -> bool:
        """Whether the frame's axes are not the user's."""
        return not np.array_equal(self.rotation, np.eye(len(self.rotation)))

    def to_unit(self, points: np.ndarray) -> np.ndarray:
        return (_turn(np.asarray(points, dtype=float), self.rotation) - self.corner) / self.scale

    def to_user(self, points: np.ndarray) -> np.ndarray:
        unit = np.asarray(points, dtype=float) * self.scale + self.corner
        return unit @ self.rotation if self.turned else unit

    def direction_to_user(self, vectors: np.ndarray) -> np.ndarray:
        """Directions (normals, axes as rows) from the frame to the user's axes."""
        vectors = np.asarray(vectors, dtype=float)
        return vectors @ self.rotation if self.turned else vectors.copy()


def _turn(points: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """`points` in the axes `rotation` (none turned when they are the user's: exact)."""
    if np.array_equal(rotation, np.eye(len(rotation))):
        return np.asarray(points, dtype=float)
    return np.asarray(points, dtype=float) @ rotation.T


#: Hull facet normals tried as an axis of the smallest box (the largest facets first).
BOX_NORMALS = 64
#: A face lies along an axis when its normal is within this many degrees of it.
FLAT_DEGREES = 1.0
#: Largest faces whose normals are tried as the first axis of the faces' frame.
FLAT_CANDIDATES = 32
#: Largest faces the flat areas are counted over (enough for CAD parts' flat faces).
FLAT_FACES = 1 << 18
#: Shapes with less of their surface along their own axes than this take their principal
#: axes instead: on organic shapes neither candidate is a frame of the shape's (the
#: smallest box of a bunny turns with its ears; measured, at --epsilon-coacd 0.08 the
#: bunny got 17 hulls in it, one over epsilon, against 11 in the user's axes), while the
#: principal axes turn with the shape and cost nothing on the whole (nine organic meshes
#: of the shared set over four poses at 0.05: the same total as the user's axes, the
#: most / fewest hulls over the poses 1.0 to 1.16 against 1.14 to 1.38). The box along
#: them can be longer than the user's (the bunny's longest side 23 % longer: its principal
#: axis runs along a diagonal); epsilon_coacd then reads the user's (api._coacd_side).
FLAT_MIN = 0.1
#: Principal axes are rounded to this step (far below any angle the hulls feel).
AXIS_GRID = 2.0**-20
#: Principal moments closer than this (over the largest) are one moment twice.
MOMENT_TIE = 0.01
#: A third moment (over area times the longest extent cubed) below this is a symmetry's.
SKEW_TIE = 1e-6
#: The faces' frame is taken over the smallest box's when it has this much more of the
#: surface along its axes (as a fraction of the area).
FLAT_MARGIN = 0.02


def shape_axes(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Axes (rows, a proper rotation) found from a triangle mesh's shape alone, so that
    the mesh turned by any rotation gets its axes turned with it.

    Two candidates: the axes of the faces (the normal of the most surface area lying in
    one direction, then the same among the directions normal to it: a machined part's
    own axes) and those of the smallest box (each of the largest hull facets' normals as
    one axis, the smallest rectangle of the hull's shadow along it as the other two). The
    one with more of the surface lying along its axes wins, the box on a tie. A shape
    with under :data:`FLAT_MIN` of its surface along either (an organic shape: a bunny, a
    teddy) takes the principal axes of its surface instead (the eigenvectors of the
    area-weighted second moments of its faces' centres). The axes are ordered by the
    shape's extent along them, longest first, and each points where the surface's third
    moment is positive.

    Examples
    --------
    >>> import trimesh
    >>> turn = trimesh.transformations.rotation_matrix(0.3, [1.0, 2.0, 3.0])
    >>> box = trimesh.creation.box((3.0, 2.0, 1.0), turn)
    >>> axes = shape_axes(box.vertices, box.faces)
    >>> np.abs(axes @ turn[:3, :3]).round(6).tolist()  # the box's own axes, longest first
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    vertices = np.asarray(vertices, dtype=float)
    corners = vertices[np.asarray(faces)]
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    area = np.linalg.norm(normal, axis=1)
    normal = normal / np.maximum(area, np.finfo(float).tiny)[:, None]
    box = _box_axes(vertices)
    flat = _face_axes(normal, area)
    scores = [-1.0 if a is None else _flat_area(a, normal, area) / area.sum()
              for a in (box, flat)]
    centres = corners.mean(axis=1)
    if max(scores) < FLAT_MIN:  # no flat axes to speak of: the surface's principal ones
        axes = _principal_axes(vertices, centres, area)
    else:
        axes = flat if scores[1] > scores[0] + FLAT_MARGIN else box
    return _ordered(axes, vertices, centres, area)


def _principal_axes(vertices: np.ndarray, centres: np.ndarray, area: np.ndarray
                    ) -> np.ndarray:
    """Eigenvectors (rows) of the area-weighted second moments of the faces' centres,
    taken about the mesh's lowest corner first (a mesh far from the origin keeps its
    digits), rounded to :data:`AXIS_GRID` and made orthonormal again (the nearest
    rotation): a mesh moved by 1e6 of its size has its moments rounded 1e-12 apart, and
    axes that far apart part near-tied planes otherwise (measured: hulls 0.017 apart).

    Two moments within :data:`MOMENT_TIE` of each other leave their axes to rounding (a
    torus, a bottle: any pair in that plane is as principal), so there the smallest
    rectangle around the shape's shadow on that plane sets them, and three the smallest
    box: a choice the shape makes, the same in every pose up to the shape's own symmetry.
    """
    low = vertices.min(axis=0)
    offset = centres - low
    offset -= (area @ offset) / area.sum()
    moments, vectors = np.linalg.eigh((offset * area[:, None]).T @ offset)
    axes = vectors.T
    tied = np.diff(moments) <= MOMENT_TIE * max(moments[-1], np.finfo(float).tiny)
    if tied.all():
        box = _box_axes(vertices - low)
        axes = axes if box is None else box
    elif tied.any():
        k = int(np.argmax(tied))  # axes k and k + 1 share a moment
        plane = axes[[k, k + 1]]
        first = _smallest_rectangle_axis((vertices - low) @ plane.T)
        if first is not None:
            axes = axes.copy()
            axes[k] = first @ plane
            axes[k + 1] = np.cross(axes[(k + 2) % 3], axes[k])  # right-handed in plane
    rounded = np.round(axes / AXIS_GRID) * AXIS_GRID
    u, _, vt = np.linalg.svd(rounded)
    return u @ vt


def _smallest_rectangle_axis(points: np.ndarray) -> np.ndarray | None:
    """The edge direction (2-vector) of the smallest rectangle around 2D `points` (among
    their hull's edges, the first on a near tie); None if they are collinear."""
    try:
        ring = points[ConvexHull(points).vertices]
    except (QhullError, ValueError):
        return None
    edge = np.roll(ring, -1, axis=0) - ring
    edge /= np.linalg.norm(edge, axis=1, keepdims=True)
    across = edge @ np.array([[0.0, 1.0], [-1.0, 0.0]])
    area = np.ptp(edge @ ring.T, axis=1) * np.ptp(across @ ring.T, axis=1)
    best = np.nonzero(area <= area.min() * (1 + 1e-9))[0][0]
    return edge[best]


def _flat_area(axes: np.ndarray, normal: np.ndarray, area: np.ndarray) -> float:
    """Area of the faces whose normal lies along one of `axes`."""
    along = (np.abs(normal @ axes.T) > np.cos(np.radians(FLAT_DEGREES))).any(axis=1)
    return float(area[along].sum())


def _face_axes(normal: np.ndarray, area: np.ndarray) -> np.ndarray | None:
    """The direction with most face area along it (among the largest faces' normals),
    then the one normal to it that puts most face area along it and the third axis;
    None if no second one."""
    cos = np.cos(np.radians(FLAT_DEGREES))
    largest = np.argsort(-area, kind="stable")[:FLAT_FACES]
    largest = largest[area[largest] > 0]  # a face of no area has no normal (zeros)
    n, a = normal[largest], area[largest]
    top = n[:FLAT_CANDIDATES]
    first = top[np.argmax((np.abs(top @ n.T) > cos) @ a)]
    # The second axis among the largest faces normal to the first (in area order).
    across = n[np.abs(n @ first) < np.sin(np.radians(FLAT_DEGREES))][:FLAT_CANDIDATES]
    if not len(across):
        return None
    # The second axis that puts most surface along the second and the third axes.
    third = np.cross(first, across)
    third /= np.linalg.norm(third, axis=1, keepdims=True)
    second = across[np.argmax(((np.abs(across @ n.T) > cos) | (np.abs(third @ n.T) > cos)) @ a)]
    second = second - (second @ first) * first
    second /= np.linalg.norm(second)
    return np.array([first, second, np.cross(first, second)])


def _box_axes(vertices: np.ndarray) -> np.ndarray | None:
    """Axes of the smallest box over the largest hull facets' normals (None: flat)."""
    try:
        hull = ConvexHull(vertices)
    except (QhullError, ValueError):
        return None
    points = hull.points[hull.vertices]
    tri = hull.points[hull.simplices]
    facet = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    normals = hull.equations[np.argsort(-facet, kind="stable"), :3]
    _, first = np.unique(np.round(normals, 9), axis=0, return_index=True)
    best, found = np.inf, None
    for n in normals[np.sort(first)[:BOX_NORMALS]]:
        u = np.cross(n, np.eye(3)[np.argmin(np.abs(n))])
        u /= np.linalg.norm(u)
        plane = np.column_stack([u, np.cross(n, u)])  # (3, 2)
        shadow = points @ plane
        try:
            ring = shadow[ConvexHull(shadow).vertices]
        except (QhullError, ValueError):
            continue
        edge = np.roll(ring, -1, axis=0) - ring
        edge /= np.linalg.norm(edge, axis=1, keepdims=True)
        across = edge @ np.array([[0.0, 1.0], [-1.0, 0.0]])
        x, y = edge @ ring.T, across @ ring.T
        rectangle = np.ptp(x, axis=1) * np.ptp(y, axis=1)
        k = int(np.argmin(rectangle))
        volume = rectangle[k] * float(np.ptp(points @ n))
        if volume < best * (1 - 1e-9):  # a near tie keeps the larger facet's
            first_axis = plane @ edge[k]
            best, found = volume, np.array([first_axis, np.cross(n, first_axis), n])
    return found


def _ordered(axes: np.ndarray, vertices: np.ndarray, centres: np.ndarray,
             area: np.ndarray) -> np.ndarray:
    """`axes` longest extent first (then largest spread of the surface), each pointing
    where the surface's third moment is positive (where it is nil to rounding, a
    symmetric shape, toward the user's axis it is nearest: the same wherever the mesh
    lies), made a proper rotation."""
    low = vertices.min(axis=0)  # moments of a mesh far from the origin, without its offset
    heights = (centres - low - (area @ (centres - low)) / area.sum()) @ axes.T
    extent = np.ptp((vertices - low) @ axes.T, axis=0)
    spread = area @ heights**2
    tiny = np.finfo(float).tiny  # a single face has no spread along any axis
    key = (np.round(extent / max(extent.max(), tiny), 6),
           np.round(spread / max(spread.max(), tiny), 6))
    order = np.lexsort((-key[1], -key[0]))
    axes, heights = axes[order], heights[:, order]
    skew = (area @ heights**3) / (area.sum() * extent.max() ** 3)
    nearest = axes[np.arange(3), np.argmax(np.abs(axes), axis=1)]
    axes = axes * np.where(np.abs(skew) > SKEW_TIE, np.sign(skew), np.sign(nearest))[:, None]
    if np.linalg.det(axes) < 0:
        axes[2] = -axes[2]
    return axes
