"""Primitive colliders (box, sphere, capsule, cylinder) where one meets a hull's bound.

Engines collide boxes, spheres and capsules far faster than hulls. For each part (its
hull's vertices) the candidates are the enclosing primitives of the usual kinds: the
smallest sphere, the least-volume oriented box and the axis-aligned one, and a cylinder
and a capsule around each of a few axes (the box's, the principal axes, the mesh axes),
each also inset by fractions of the bound (an inset trades what sticks out for what is
left uncovered). A candidate is kept only where it meets the bound the hulls meet
(:func:`collider_stray`): its surface no further than epsilon from the solid (the same
:class:`~convexdecomp.solid.hull_merge.SolidDistance` the hulls are measured with) and no
point of the part (the mesh points its hull is built from) further than epsilon outside
it. Of the candidates that pass, the best fitting (least stray) is taken; where the part
lies on faces the body can rest on (:mod:`.envelope`), each candidate is first put onto
them, and the one resting there on the fewest points wins before the fit: a leg's
capsule (one contact) over its box (four).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Collider", "PRIMITIVE_KINDS", "fit_primitive", "collider_stray",
           "primitive_candidates"]

#: The primitive kinds, in the order a tie between equally fitting ones is broken
#: (cheapest to collide first).
PRIMITIVE_KINDS = ("sphere", "capsule", "box", "cylinder")
#: Fractions of the bound by which a candidate is also tried inset.
INSETS = (0.0, 0.3, 0.6, 0.9)
#: Sides of the polygon the round primitives are sampled through (then projected on
#: the true surface).
SECTIONS = 48


@dataclass(frozen=True)
class Collider:
    """One collider: a primitive, or the convex hull of a part.

    Attributes
    ----------
    kind : {"box", "sphere", "capsule", "cylinder", "hull"}
    parts : tuple of int
        The parts it stands for (a primitive may cover neighbouring parts).
    centre : (3,) float
    rotation : (3, 3) float
        Its axes in the mesh's frame (columns: local x, y, z; a proper rotation). The
        axis of a capsule or a cylinder is local z.
    half_extents : (3,) float
        Box: half its sides along the local axes (zero for the other kinds).
    radius : float
        Sphere, capsule, cylinder.
    half_height : float
        Capsule: half the distance between its hemispheres' centres; cylinder: half its
        height.
    stray : float
        Its fit, in mesh units: the larger of how far its surface lies from the solid
        and how far the part's points lie outside it (hulls: the part's concavity).
    exact : bool
        A hull that stands on a face the body rests on: collider files write its corners
        with all their digits, as the default output does (rounded, a flat base jittered
        in MuJoCo where its own hulls rest).
    """

    kind: str
    parts: tuple
    centre: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    half_extents: np.ndarray = field(default_factory=lambda: np.zeros(3))
    radius: float = 0.0
    half_height: float = 0.0
    stray: float = 0.0
    exact: bool = False

    @property
    def is_primitive(self) -> bool:
        return self.kind != "hull"

    @property
    def volume(self) -> float:
        """Exact volume of a primitive (hulls: NaN; see the part's hull)."""
        r, hh = self.radius, self.half_height
        return {"box": float(np.prod(2 * self.half_extents)),
                "sphere": 4 / 3 * np.pi * r ** 3,
                "capsule": 4 / 3 * np.pi * r ** 3 + 2 * hh * np.pi * r ** 2,
                "cylinder": 2 * hh * np.pi * r ** 2}.get(self.kind, float("nan"))

    @property
    def area(self) -> float:
        """Exact surface area of a primitive (hulls: NaN)."""
        r, hh, e = self.radius, self.half_height, 2 * np.asarray(self.half_extents)
        return {"box": float(2 * (e[0] * e[1] + e[1] * e[2] + e[0] * e[2])),
                "sphere": 4 * np.pi * r ** 2,
                "capsule": 4 * np.pi * r ** 2 + 4 * np.pi * r * hh,
                "cylinder": 2 * np.pi * r ** 2 + 4 * np.pi * r * hh}.get(self.kind,
                                                                       float("nan"))

    def quaternion(self) -> np.ndarray:
        """The rotation as a unit quaternion (w, x, y, z)."""
        import trimesh

        matrix = np.eye(4)
        matrix[:3, :3] = self.rotation
        return trimesh.transformations.quaternion_from_matrix(matrix)

    def transform(self) -> np.ndarray:
        """4x4 pose: local coordinates to the mesh's frame."""
        matrix = np.eye(4)
        matrix[:3, :3], matrix[:3, 3] = self.rotation, self.centre
        return matrix

    def outside(self, points: np.ndarray) -> np.ndarray:
        """Distance from each point to the primitive (0 inside).

        Examples
        --------
        >>> ball = Collider("sphere", (0,), radius=1.0)
        >>> ball.outside(np.array([[0.0, 0, 0], [3, 0, 0]])).tolist()
        [0.0, 2.0]
        """
        local = (np.asarray(points, dtype=float) - self.centre) @ self.rotation
        if self.kind == "box":
            return np.linalg.norm(np.maximum(np.abs(local) - self.half_extents, 0), axis=1)
        if self.kind == "sphere":
            return np.maximum(np.linalg.norm(local, axis=1) - self.radius, 0)
        if self.kind == "capsule":
            axis = np.clip(local[:, 2], -self.half_height, self.half_height)
            local = local - np.column_stack([0 * axis, 0 * axis, axis])
            return np.maximum(np.linalg.norm(local, axis=1) - self.radius, 0)
        if self.kind == "cylinder":
            radial = np.linalg.norm(local[:, :2], axis=1) - self.radius
            axial = np.abs(local[:, 2]) - self.half_height
            return np.hypot(np.maximum(radial, 0), np.maximum(axial, 0))
        raise ValueError(f"a {self.kind} collider has no closed form")

    def support(self, directions: np.ndarray) -> np.ndarray:
        """The farthest the primitive reaches along each unit direction, max of d . x over
        it (exact: the closed form of each kind).

        Examples
        --------
        >>> pill = Collider("capsule", (0,), radius=0.5, half_height=1.0)
        >>> pill.support(np.array([[0.0, 0, 1], [1, 0, 0]])).tolist()
        [1.5, 0.5]
        """
        d = np.asarray(directions, dtype=float).reshape(-1, 3)
        local = d @ self.rotation  # the directions in the primitive's own axes
        reach = d @ np.asarray(self.centre, dtype=float)
        if self.kind == "box":
            return reach + np.abs(local) @ np.asarray(self.half_extents, dtype=float)
        if self.kind == "sphere":
            return reach + self.radius
        axial = self.half_height * np.abs(local[:, 2])
        if self.kind == "capsule":
            return reach + axial + self.radius
        if self.kind == "cylinder":
            return reach + axial + self.radius * np.hypot(local[:, 0], local[:, 1])
        raise ValueError(f"a {self.kind} collider has no closed form")

    def mesh(self, sections: int = SECTIONS):
        """A triangle mesh of the primitive (its vertices on the surface), in the mesh's
        frame."""
        import trimesh

        if self.kind == "box":
            shape = trimesh.creation.box(extents=2 * self.half_extents)
        elif self.kind == "sphere":
            shape = trimesh.creation.icosphere(subdivisions=3 if sections > 32 else 2,
                                               radius=self.radius)
        elif self.kind == "capsule":
            shape = trimesh.creation.capsule(height=2 * self.half_height, radius=self.radius,
                                             count=[sections, sections])
        elif self.kind == "cylinder":
            shape = trimesh.creation.cylinder(radius=self.radius,
                                              height=2 * self.half_height, sections=sections)
        else:
            raise ValueError("a hull collider's mesh is its part's hull")
        return shape.apply_transform(self.transform())

    def surface_points(self, count: int, seed: int = 0) -> np.ndarray:
        """Points on the true surface: its corners and rims first (where a primitive
        sticks out most), then about `count` drawn uniformly by area (seeded).

        Examples
        --------
        >>> pill = Collider("capsule", (0,), radius=0.5, half_height=1.0)
        >>> points = pill.surface_points(500)
        >>> bool(np.allclose(Collider("capsule", (0,), radius=0.5,
        ...      half_height=1.0).outside(points * 1.0001), 0, atol=1e-3))
        True
        """
        rng = np.random.default_rng(seed)
        r, hh = self.radius, self.half_height
        turn = rng.uniform(0, 2 * np.pi, count)
        ring = np.linspace(0, 2 * np.pi, 16, endpoint=False)
        if self.kind == "box":
            corners = np.array(np.meshgrid(*[[-1.0, 1.0]] * 3, indexing="ij")).reshape(3, -1).T
            e = np.asarray(self.half_extents, float)
            areas = np.array([e[1] * e[2], e[0] * e[2], e[0] * e[1]])
            axis = rng.choice(3, size=count, p=areas / areas.sum())
            local = rng.uniform(-1, 1, (count, 3))
            local[np.arange(count), axis] = rng.choice([-1.0, 1.0], count)
            local = np.concatenate([corners, local]) * e
        elif self.kind == "sphere":
            local = rng.normal(size=(count, 3))
            local = r * local / np.linalg.norm(local, axis=1, keepdims=True)
        elif self.kind == "capsule":
            side = 4 * np.pi * r * hh
            on_side = rng.uniform(0, side + 4 * np.pi * r ** 2, count) < side
            cap = rng.normal(size=(count, 3))
            cap = r * cap / np.linalg.norm(cap, axis=1, keepdims=True)
            cap[:, 2] += np.sign(cap[:, 2]) * hh
            wall = np.column_stack([r * np.cos(turn), r * np.sin(turn),
                                    rng.uniform(-hh, hh, count)])
            rims = np.concatenate([np.column_stack([r * np.cos(ring), r * np.sin(ring),
                                                    np.full(16, z)]) for z in (-hh, hh)])
            poles = np.array([[0, 0, hh + r], [0, 0, -hh - r]])
            local = np.concatenate([poles, rims, np.where(on_side[:, None], wall, cap)])
        elif self.kind == "cylinder":
            side = 4 * np.pi * r * hh
            on_side = rng.uniform(0, side + 2 * np.pi * r ** 2, count) < side
            radial = np.where(on_side, r, r * np.sqrt(rng.uniform(0, 1, count)))
            height = np.where(on_side, rng.uniform(-hh, hh, count),
                              rng.choice([-hh, hh], count))
            rims = np.concatenate([np.column_stack([r * np.cos(ring), r * np.sin(ring),
                                                    np.full(16, z)]) for z in (-hh, hh)])
            local = np.concatenate([rims, np.column_stack(
                [radial * np.cos(turn), radial * np.sin(turn), height])])
        else:
            raise ValueError("a hull collider's surface is its part's hull's")
        return local @ self.rotation.T + self.centre

    def inset(self, depth: float) -> Collider | None:
        """The primitive moved in by `depth` on every side (None when nothing is left)."""
        if depth <= 0:
            return self
        if self.kind == "box":
            half = self.half_extents - depth
            return None if (half <= 0).any() else _replace(self, half_extents=half)
        radius = self.radius - depth
        if radius <= 0:
            return None
        if self.kind == "cylinder":
            half_height = self.half_height - depth
            return None if half_height <= 0 else _replace(self, radius=radius,
                                                          half_height=half_height)
        return _replace(self, radius=radius)

    def to_dict(self) -> dict:
        """Plain numbers for JSON: kind, parts, centre, rotation (rows), quaternion
        (w, x, y, z), the kind's sizes and the stray."""
        out = {"kind": self.kind, "parts": [int(p) for p in self.parts],
               "stray": float(self.stray)}
        if self.is_primitive:
            out.update(centre=np.asarray(self.centre, float).tolist(),
                       rotation=np.asarray(self.rotation, float).tolist(),
                       quaternion=self.quaternion().tolist())
        if self.kind == "box":
            out["half_extents"] = np.asarray(self.half_extents, float).tolist()
        elif self.kind in ("sphere", "capsule", "cylinder"):
            out["radius"] = float(self.radius)
            if self.kind != "sphere":
                out["half_height"] = float(self.half_height)
        return out


def _replace(collider: Collider, **changes) -> Collider:
    from dataclasses import replace

    return replace(collider, **changes)


def _proper(rotation: np.ndarray) -> np.ndarray:
    """`rotation` with its last column turned if it is a reflection."""
    rotation = np.array(rotation, dtype=float)
    if np.linalg.det(rotation) < 0:
        rotation[:, 2] *= -1
    return rotation


def _nearest_frame(rotation: np.ndarray, half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The same box with its axes renamed and turned (24 proper ways) to be nearest the
    mesh axes: a block lying along x reads as a box along x, not one turned 90 degrees."""
    from itertools import permutations, product

    best, best_trace = (rotation, half), -np.inf
    for order in permutations(range(3)):
        for signs in product((1.0, -1.0), repeat=3):
            turned = rotation[:, order] * signs
            if np.linalg.det(turned) > 0 and np.trace(turned) > best_trace + 1e-12:
                best, best_trace = (turned, half[list(order)]), np.trace(turned)
    return best


def _frame(axis: np.ndarray) -> np.ndarray:
    """A proper rotation whose third column is `axis`."""
    axis = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0, 0]) if abs(axis[0]) < 0.9 else np.array([0, 1.0, 0])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    return np.column_stack([u, np.cross(axis, u), axis])


def primitive_candidates(vertices: np.ndarray, parts: tuple = (0,)) -> list[Collider]:
    """The enclosing primitives of a point set: the smallest sphere, the least-volume
    oriented box and the axis-aligned box, and a cylinder and a capsule around each of
    the oriented box's axes, the principal axes and the mesh axes.

    Examples
    --------
    >>> import trimesh
    >>> kinds = {c.kind for c in primitive_candidates(trimesh.creation.box().vertices)}
    >>> sorted(kinds)
    ['box', 'capsule', 'cylinder', 'sphere']
    """
    import trimesh

    points = np.unique(np.asarray(vertices, dtype=float), axis=0)
    found: list[Collider] = []
    centre, radius = trimesh.nsphere.minimum_nsphere(points)
    found.append(Collider("sphere", parts, np.asarray(centre, float), np.eye(3),
                          radius=float(radius)))
    to_origin, extents = trimesh.bounds.oriented_bounds(points)
    pose = np.linalg.inv(to_origin)
    box_axes, half = _nearest_frame(_proper(pose[:3, :3]), np.asarray(extents, float) / 2)
    low, high = points.min(axis=0), points.max(axis=0)
    found.append(Collider("box", parts, pose[:3, 3].copy(), box_axes, half_extents=half))
    found.append(Collider("box", parts, (low + high) / 2, np.eye(3),
                          half_extents=(high - low) / 2))
    # trimesh's least-radius cylinder search costs 50 ms a part; the box's axes and
    # the principal axes find a round part's axis as well.
    principal = np.linalg.eigh(np.cov((points - points.mean(axis=0)).T))[1]
    axes = [box_axes[:, k] for k in range(3)] + list(principal.T) + list(np.eye(3))
    seen: list[np.ndarray] = []
    for axis in axes:
        axis = np.asarray(axis, float) / np.linalg.norm(axis)
        if any(abs(axis @ s) > 1 - 1e-6 for s in seen):
            continue
        seen.append(axis)
        found += _round_around(points, _frame(axis), parts)
    return found


def _round_around(points: np.ndarray, frame: np.ndarray, parts: tuple) -> list[Collider]:
    """The enclosing cylinder and capsule of `points` around the axis frame[:, 2]."""
    import trimesh

    local = points @ frame
    flat, height = local[:, :2], local[:, 2]
    centre2, radius = trimesh.nsphere.minimum_nsphere(flat)
    radius = float(radius)
    if not radius > 0:
        return []
    low, high = float(height.min()), float(height.max())
    out = [Collider("cylinder", parts,
                    frame @ np.array([*centre2, (low + high) / 2]), frame,
                    radius=radius, half_height=(high - low) / 2)]
    # The capsule of that radius: each point fixes how far its hemisphere's centre may
    # be from it along the axis.
    reach = np.sqrt(np.maximum(radius ** 2 - np.sum((flat - centre2) ** 2, axis=1), 0))
    top, bottom = float((height - reach).max()), float((height + reach).min())
    if top > bottom:
        out.append(Collider("capsule", parts,
                            frame @ np.array([*centre2, (top + bottom) / 2]), frame,
                            radius=radius, half_height=(top - bottom) / 2))
    return out


def collider_stray(collider: Collider, solid, part_points: np.ndarray, eps_abs: float,
                   seed: int = 0, stop_above: float | None = None) -> float:
    """The fit of a primitive: the larger of how far its surface lies from the solid
    (`solid`: anything queried like a cKDTree, as the hulls are measured; sampled as a
    hull's surface is, about one point per (eps_abs / 3)^2) and how far `part_points`
    lie outside it. With `stop_above`, the surface is measured only once the points are
    within it (a candidate that fails needs no more).

    Examples
    --------
    >>> from scipy.spatial import cKDTree
    >>> ball = Collider("sphere", (0,), radius=1.0)
    >>> inside = np.random.default_rng(0).normal(size=(20000, 3))
    >>> inside /= np.linalg.norm(inside, axis=1, keepdims=True)  # on the unit sphere
    >>> bool(collider_stray(ball, cKDTree(inside), inside, 0.3) < 0.1)  # it fits
    True
    >>> round(collider_stray(ball.inset(0.5), cKDTree(inside), inside, 0.3), 2)
    0.5
    """
    from .hull_merge import MAX_SAMPLES, STRAY_BLOCK

    uncovered = float(collider.outside(part_points).max()) if len(part_points) else 0.0
    if stop_above is not None and uncovered > stop_above:
        return uncovered
    count = int(min(MAX_SAMPLES, max(64, collider.area / (eps_abs / 3) ** 2)))
    surface = collider.surface_points(count, seed)
    if stop_above is None:
        return max(uncovered, float(solid.query(surface)[0].max()))
    # A candidate that fails needs no more than its first block past the bound, and
    # beyond the bound a distance is only "too far": the tree's search stops there.
    bound = 1.01 * stop_above + 1e-12
    stray = uncovered
    for start in range(0, len(surface), STRAY_BLOCK):
        block = surface[start:start + STRAY_BLOCK]
        stray = max(stray, float(solid.query(block, distance_upper_bound=bound)[0].max()))
        if stray > stop_above:
            break
    return stray


def fit_primitive(vertices: np.ndarray, solid, part_points: np.ndarray, eps_abs: float,
                  limit: float, parts: tuple = (0,), adjust=None,
                  contacts=None) -> Collider | None:
    """The best fitting primitive of a part within `limit`, or None.

    Parameters
    ----------
    vertices : (k, 3) float
        The part's hull's vertices: the candidates enclose them.
    solid
        The solid's distance (:class:`~convexdecomp.solid.hull_merge.SolidDistance`) or
        a cKDTree of the part's points (the per-part fit).
    part_points : (m, 3) float
        The part's own points, which the primitive must cover within `limit`.
    eps_abs, limit : float
        Epsilon (sets the sampling) and the bound a candidate must meet.
    adjust : callable, optional
        Each candidate goes through it before it is measured, and is dropped where it
        gives None (the stable faces of the mesh's hull:
        :meth:`~convexdecomp.solid.envelope.Envelope.fit`).
    contacts : callable, optional
        How many points a candidate rests on
        (:meth:`~convexdecomp.solid.envelope.Envelope.contacts`): the fewest wins, before
        the fit.

    Examples
    --------
    >>> import trimesh
    >>> from scipy.spatial import cKDTree
    >>> box = trimesh.creation.box((2.0, 1.0, 0.5))
    >>> points = trimesh.sample.sample_surface(box, 20000, seed=0)[0]
    >>> best = fit_primitive(box.vertices, cKDTree(points), points, 0.1, 0.09)
    >>> best.kind, np.round(np.sort(best.half_extents), 3).tolist()
    ('box', [0.25, 0.5, 1.0])
    """
    best, best_key = None, None
    for candidate in primitive_candidates(vertices, parts):
        for k, fraction in enumerate(INSETS):
            trial = candidate.inset(fraction * limit)
            if trial is None:
                break
            if adjust is not None:
                trial = adjust(trial)
                if trial is None:
                    continue
            stray = collider_stray(trial, solid, part_points, eps_abs, stop_above=limit)
            if stray <= limit:
                # Strays a tenth of the bound apart are a tie: the sampled measure puts
                # a surface that lies on the mesh's up to half a sample spacing off it,
                # and an inset one in the solid's inner cells at 0, so it would favour
                # insets. Then the least inset, then the cheapest kind; first of all,
                # the fewest points it rests on (each a contact an engine solves for).
                key = (round(10 * stray / limit), fraction, PRIMITIVE_KINDS.index(trial.kind))
                if contacts is not None:
                    key = (contacts(trial), *key)
                if best_key is None or key < best_key:
                    best, best_key = _replace(trial, stray=stray), key
            # Moving in further leaves about that much of the part uncovered: no better.
            if k + 1 < len(INSETS) and stray <= INSETS[k + 1] * limit:
                break
    return best
