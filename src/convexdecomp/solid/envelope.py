"""The faces of the mesh's convex hull a body can rest on, which its colliders must
neither pass nor stop short of.

A rigid body on a floor touches it with its convex hull only, and it can come to rest
on a face of that hull only where its centre of mass lies above the face; it rests there
reliably (a *stable* face) where it must be tipped by ``STABLE_TIP`` or more to roll off
it: a chair on its legs, a machined part on its base, not a tessellated cylinder on one
of its narrow side facets (there a round primitive, which rolls, is the truer body).
The parts' hulls give the mesh's convex hull back exactly (their corners are the mesh's
own points), so with them the body stands as the mesh would. A primitive or a
simplified hull that reaches past a stable face, or stops short of one its part
touches, changes that: a chair whose one leg box is inset by a tenth of epsilon stands
tilted on three legs; a capsule around a leg stands on its pole, below the leg's end.
:class:`Envelope` holds the stable faces of the mesh's hull (from the parts' hulls) and
moves a primitive onto them: onto each stable face its parts touch, if then it passes
none, each within the face's slack: what tilts the body on it by at most ``REST_TILT``
(and never less than ``ENVELOPE_TOLERANCE`` of epsilon). Faces the body cannot rest on
are free (a box may stick out past the slanted face from a chair's leg to its seat), and
so is where on a face a primitive touches it (its fit, within epsilon, is the bound's
business).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.spatial import ConvexHull, QhullError

__all__ = ["Envelope", "ENVELOPE_TOLERANCE", "FACE_ANGLE", "REST_TILT", "STABLE_TIP",
           "mass_centre"]

#: The least slack of a face, as a fraction of epsilon: ten times the collider files'
#: rounding step (epsilon / 1000), so that the rounding alone never breaks it.
ENVELOPE_TOLERANCE = 0.01
#: How far (radians) a body may rest tilted from the mesh's pose on a face: a face's
#: slack is this times half its diameter (its corners' farthest pair), so that a collider
#: passing the face by the slack at one end and stopping short of it by as much at the
#: other tilts it by no more. 0.005 rad is 0.3 degrees: a chair's leg 5 mm short (of
#: legs 0.52 m apart across) tilts it 0.6 degrees, more than this allows.
REST_TILT = 0.005
#: A face is stable when the body must be tipped by at least this (radians, 10 degrees)
#: about one of its edges to roll off it: the angle from the plane's normal through the
#: centre of mass to the nearest edge, seen from the centre. A tessellated cylinder of 16
#: sides on one of them: 11.25 degrees; of 24: 7.5.
STABLE_TIP = np.radians(10.0)
#: Facets of the mesh's hull within this angle (radians) of a larger one, and on its
#: plane to this fraction of the body's size, are one face with it: a stool whose legs'
#: ends are a millimetre uneven stands on one face, not on four slivers.
FACE_ANGLE = 0.01


def mass_centre(hulls: list, solid=None) -> np.ndarray:
    """The solid's centre of mass: of its inside cells when `solid` has them (a
    :class:`~convexdecomp.solid.hull_merge.SolidDistance`), else of the hulls by volume.

    Examples
    --------
    >>> import trimesh
    >>> blocks = [trimesh.creation.box((1.0, 1, 1)).apply_translation((x, 0, 0))
    ...           for x in (0, 3)]
    >>> mass_centre(blocks).round(6).tolist()
    [1.5, 0.0, 0.0]
    """
    inside = getattr(solid, "inside", None)
    if inside is not None and inside.any():
        cells = np.argwhere(inside)
        return np.asarray(solid.origin) + (cells.mean(axis=0) + 0.5) * solid.cell_size
    volumes = np.array([abs(float(h.volume)) if len(h.faces) else 0.0 for h in hulls])
    centres = np.array([h.vertices.mean(axis=0) if not len(h.faces) or not volumes[k]
                        else h.center_mass for k, h in enumerate(hulls)])
    weights = volumes if volumes.sum() > 0 else np.ones(len(hulls))
    return (centres * weights[:, None]).sum(axis=0) / weights.sum()


class Envelope:
    """The stable faces of the convex hull of the parts' hulls, each with its slack, and
    the faces each part touches.

    Parameters
    ----------
    hulls : list of trimesh.Trimesh
        The parts' hulls (a part with no hull touches no face).
    tolerance : float
        The least slack, in mesh units.
    centre : (3,) float, optional
        The centre of mass (default: the hulls' by volume, :func:`mass_centre`).
    own : list of (k, 3) float, optional
        Each part's own points, which decide the faces it touches (default: its hull's
        corners; a hull also takes in a cell of each neighbour's rim, which a primitive
        fitted to the part's own points does not reach).

    Examples
    --------
    A bar of two cubes can rest on any of its faces; with a spike on a top corner its hull
    has faces it cannot rest on:

    >>> import trimesh
    >>> from convexdecomp.solid.primitives import Collider
    >>> halves = [trimesh.creation.box((1.0, 1, 1)).apply_translation((x, 0, 0))
    ...           for x in (-0.5, 0.5)]
    >>> envelope = Envelope(halves, 1e-3)
    >>> len(envelope.planes), [len(envelope.touched((i,))) for i in (0, 1)]
    (6, [5, 5])
    >>> spike = trimesh.convex.convex_hull([[0.5, 0.5, 0.5], [0.5, 0.4, 0.5],
    ...                                     [0.4, 0.5, 0.5], [0.5, 0.5, 3.0]])
    >>> len(Envelope([*halves, spike], 1e-3).planes)  # of the hull's 8 faces
    5

    A box inset by 0.1 on every side has its faces moved out onto the five faces its half
    touches (not its sixth, inside the bar); a capsule moves whole, and one that cannot
    reach both sides of the bar is refused:

    >>> inset = Collider("box", (1,), np.array([0.5, 0, 0]), half_extents=np.full(3, 0.4))
    >>> box = envelope.fit(inset)
    >>> box.centre.round(6).tolist(), box.half_extents.round(6).tolist()
    ([0.55, 0.0, 0.0], [0.45, 0.5, 0.5])
    >>> thin = Collider("capsule", (1,), np.array([0.5, 0, 0]), radius=0.3,
    ...                 half_height=0.2)
    >>> envelope.fit(thin) is None
    True
    """

    def __init__(self, hulls: list, tolerance: float, centre: np.ndarray | None = None,
                 own: list | None = None):
        self.planes, self.slack = np.zeros((0, 4)), np.zeros(0)
        self._touched: dict[int, np.ndarray] = {}
        blocks = [np.asarray(h.vertices, dtype=float).reshape(-1, 3) for h in hulls]
        points = np.concatenate(blocks) if blocks else np.zeros((0, 3))
        try:
            hull = ConvexHull(points)
        except (QhullError, ValueError):  # a flat or empty set: nothing to keep to
            return
        centre = mass_centre(hulls) if centre is None else np.asarray(centre, dtype=float)
        scale = float(np.ptp(points, axis=0).max())
        stable, slack, depth = [], [], []
        for rows in _faces(points, hull, scale):
            corners = points[np.unique(hull.simplices[rows])]
            plane = hull.equations[rows[0]]
            if _tip(corners, plane, centre) >= STABLE_TIP:
                stable.append(rows[0])
                slack.append(max(tolerance, REST_TILT / 2 * _diameter(corners)))
                depth.append(float(-(corners @ plane[:3] + plane[3]).min()))
        self.planes = hull.equations[np.array(stable, dtype=int)].reshape(-1, 4)
        self.slack = np.array(slack)
        # A part touches a face where one of its points lies on it: on its plane, or as
        # deep as its own corners go (an uneven face's, whose every foot is put on it).
        reach = np.maximum(self.slack, np.array(depth)) if stable else np.zeros(0)
        for part, block in enumerate(blocks if own is None else own):
            block = np.asarray(block, dtype=float).reshape(-1, 3)
            if len(block):
                gap = block @ self.planes[:, :3].T + self.planes[:, 3]
                self._touched[part] = np.flatnonzero(gap.max(axis=0) >= -reach - 1e-9 * scale)

    def touched(self, parts: tuple) -> np.ndarray:
        """The stable faces (rows of `planes`) these parts touch."""
        found = [self._touched[p] for p in parts if p in self._touched]
        return np.unique(np.concatenate(found)) if found else np.zeros(0, int)

    def sticks_out(self, points: np.ndarray) -> bool:
        """Whether any of `points` lies past a stable face by more than its slack."""
        if not len(self.planes) or not len(points):
            return False
        gap = np.asarray(points) @ self.planes[:, :3].T + self.planes[:, 3]
        return bool((gap > self.slack).any())

    def stands_on(self, points: np.ndarray) -> bool:
        """Whether a hull of these corners stands on a stable face (one of them on its
        plane, within the slack)."""
        if not len(self.planes) or not len(points):
            return False
        gap = np.asarray(points) @ self.planes[:, :3].T + self.planes[:, 3]
        return bool((gap >= -self.slack).any())

    def fit(self, collider):
        """The primitive put onto the stable faces its parts touch, or None where it cannot
        be without passing a stable face or stopping short of a touched one by more than
        the face's slack. A box moves its six faces, the least in all (a linear program:
        its reach along a normal is linear in them); a round primitive moves whole (the
        least translation, least squares). The reach along a face's normal is exact
        (:meth:`~convexdecomp.solid.primitives.Collider.support`)."""
        if not len(self.planes):
            return collider
        touched = self.touched(collider.parts)
        if collider.kind == "box":
            collider = self._fit_box(collider, touched)
            if collider is None:
                return None
        elif len(touched):
            normals, offsets = self.planes[touched, :3], self.planes[touched, 3]
            reach = collider.support(normals) + offsets
            move = np.linalg.lstsq(normals, -reach, rcond=None)[0]
            collider = replace(collider, centre=np.asarray(collider.centre) + move)
        reach = collider.support(self.planes[:, :3]) + self.planes[:, 3]
        # A little over the slack for the solver's and the rounding's last digits.
        slack = self.slack * (1 + 1e-6)
        if (reach > slack).any() or (reach[touched] < -slack[touched]).any():
            return None
        return collider

    def _fit_box(self, box, touched: np.ndarray):
        """The box with its faces moved onto the touched planes, as near as they can come
        (then the least moved, L1) without passing a stable face by more than its slack:
        a linear program in where its low and high face lie along each of its axes."""
        from scipy.optimize import linprog

        normals = self.planes[:, :3] @ box.rotation  # in the box's own axes
        base = self.planes[:, :3] @ np.asarray(box.centre) + self.planes[:, 3]
        # reach along n = base + sum over axes of n_k * (high_k if n_k > 0 else low_k)
        rows = np.hstack([np.minimum(normals, 0), np.maximum(normals, 0)])
        t = len(touched)
        start = np.concatenate([-box.half_extents, box.half_extents])
        # variables: the 6 faces, how far each moved (6), how far each touched plane's
        # reach is from it (t)
        def block(faces, moves, misses):
            return np.hstack([faces, moves, misses])
        a_ub = np.vstack([
            block(rows, np.zeros((len(rows), 6)), np.zeros((len(rows), t))),
            block(rows[touched], np.zeros((t, 6)), -np.eye(t)),
            block(-rows[touched], np.zeros((t, 6)), -np.eye(t)),
            block(np.eye(6), -np.eye(6), np.zeros((6, t))),
            block(-np.eye(6), -np.eye(6), np.zeros((6, t))),
            block(np.hstack([np.eye(3), -np.eye(3)]), np.zeros((3, 6)), np.zeros((3, t)))])
        b_ub = np.concatenate([self.slack - base, -base[touched], base[touched], start,
                               -start, np.zeros(3)])
        cost = np.concatenate([np.zeros(6), np.ones(6), np.full(t, 1e3)])
        done = linprog(cost, A_ub=a_ub, b_ub=b_ub, method="highs",
                       bounds=[(None, None)] * 6 + [(0, None)] * (6 + t))
        if done.status != 0:
            return None
        low, high = done.x[:3], done.x[3:6]
        half = (high - low) / 2
        if (half <= 0).any():
            return None
        centre = np.asarray(box.centre) + box.rotation @ ((low + high) / 2)
        return replace(box, centre=centre, half_extents=half)

    def contacts(self, collider) -> int:
        """The points a primitive rests on, summed over the stable faces its parts touch:
        what an engine's plane contact gives it (MuJoCo's: a box's corners on the face, a
        cylinder's end 3 and its side 2, a capsule's side 2, a round end or a sphere 1)."""
        touched = self.touched(collider.parts)
        if not len(touched):
            return 0
        normals, offsets = self.planes[touched, :3], self.planes[touched, 3]
        if collider.kind == "box":
            signs = np.array(np.meshgrid(*[[-1.0, 1.0]] * 3, indexing="ij")).reshape(3, -1).T
            corners = (signs * collider.half_extents) @ collider.rotation.T + collider.centre
            gap = corners @ normals.T + offsets
            return int((gap >= -self.slack[touched]).sum())
        if collider.kind == "sphere":
            return len(touched)
        along = np.abs(normals @ collider.rotation[:, 2])  # the axis against each normal
        side = along < 1e-3  # lying on its side
        if collider.kind == "cylinder":
            return int(np.where(along > 1 - 1e-3, 3, np.where(side, 2, 1)).sum())
        return int(np.where(side, 2, 1).sum())  # a capsule


def _faces(points: np.ndarray, hull, scale: float) -> list[np.ndarray]:
    """The hull's triangles (rows of its simplices) grouped into faces: the largest left
    takes every other within FACE_ANGLE of its normal whose corners lie within
    FACE_ANGLE * scale of its plane (a convex hull has one face a direction)."""
    triangles = points[hull.simplices]
    area = np.linalg.norm(np.cross(triangles[:, 1] - triangles[:, 0],
                                   triangles[:, 2] - triangles[:, 0]), axis=1)
    normals, offsets = hull.equations[:, :3], hull.equations[:, 3]
    left = np.ones(len(area), bool)
    faces = []
    for seed in np.argsort(-area, kind="stable"):
        if not left[seed]:
            continue
        near = normals @ normals[seed] >= np.cos(FACE_ANGLE)
        gap = np.abs(triangles @ normals[seed] + offsets[seed]).max(axis=1)
        rows = np.flatnonzero(left & near & (gap <= FACE_ANGLE * scale))
        rows = np.concatenate([[seed], rows[rows != seed]])
        left[rows] = False
        faces.append(rows)
    return faces


def _in_plane(points: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """2D coordinates of points in the plane of `normal` (any two axes across it)."""
    helper = np.array([1.0, 0, 0]) if abs(normal[0]) < 0.9 else np.array([0, 1.0, 0])
    u = np.cross(normal, helper)
    u /= np.linalg.norm(u)
    return np.column_stack([points @ u, points @ np.cross(normal, u)])


def _tip(corners: np.ndarray, plane: np.ndarray, centre: np.ndarray) -> float:
    """The least angle (radians) the body must be tipped by to roll off the face of these
    corners: atan of how far inside the face the centre of mass falls (to the nearest
    edge) over its height above the plane; negative where it falls outside."""
    normal = plane[:3]
    height = -float(normal @ centre + plane[3])  # above the face, on the hull's inner side
    flat = _in_plane(corners, normal)
    foot = _in_plane(centre[None, :], normal)[0]
    try:
        ring = flat[ConvexHull(flat).vertices]
    except (QhullError, ValueError):  # a degenerate face: nothing to stand on
        return -np.pi / 2
    edges = np.roll(ring, -1, axis=0) - ring
    inward = np.column_stack([-edges[:, 1], edges[:, 0]])  # qhull's 2D order: counter-clockwise
    inward /= np.linalg.norm(inward, axis=1, keepdims=True)
    inside = float(((foot - ring) * inward).sum(axis=1).min())
    return float(np.arctan2(inside, max(height, 0.0)))


def _diameter(points: np.ndarray) -> float:
    """The largest distance between two of a face's corners (coplanar points): between
    two corners of their hull in the face's plane."""
    if len(points) < 2:
        return 0.0
    flat = points - points.mean(axis=0)
    flat = flat @ np.linalg.svd(flat, full_matrices=False)[2][:2].T
    try:
        points = points[ConvexHull(flat).vertices]
    except (QhullError, ValueError):  # on a line: all of them
        pass
    gaps = points[:, None, :] - points[None, :, :]
    return float(np.sqrt((gaps ** 2).sum(axis=2)).max())
