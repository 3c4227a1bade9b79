"""Exact shortest paths and inner distances through the parts: a navigation mesh.

The parts of a decomposition are convex only to within epsilon, so each is split into
truly convex polygons first: a constrained triangulation of the part (GEOS, through
shapely) merged back across its diagonals wherever the union stays convex (Hertel and
Mehlhorn, 1983: at most four times the fewest convex pieces). The polygons and their
shared edges (portals) are the navigation mesh.

A shortest path inside a polygon with holes is straight between the reflex corners of
the domain it bends at (Lee and Preparata, 1984). The compiled core
(``cpp/paths.cpp``) finds what a point sees by carrying a window of visibility from its
polygon through the portals, polygon by polygon (every polygon is convex, so what enters
through a portal within the window is seen), builds once the graph of corners that see
each other along a line tangent at both, and answers a query by A* over that graph from
the corners the start sees to those the goal sees. The answer is the exact Euclidean
shortest path whatever epsilon the parts were made with; all side decisions are exact
orientation tests, only lengths are rounded.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon

from .. import _core
from ..errors import InputError, ParameterError
from ..io.files import atomic_write_bytes, refuse_existing

__all__ = ["NavMesh", "navmesh_of_parts", "is_navmesh_file", "FORMAT"]

FORMAT = "convexdecomp.navmesh/1"
# Points this close to the shape (as a fraction of its size) count as on it: samples of
# its boundary computed in floating point fall a hair to either side.
POINT_TOLERANCE = 1e-9


@dataclass(frozen=True, eq=False)
class NavMesh:
    """Convex polygons that tile a shape, with the edges they share, and exact shortest
    paths through them.

    Attributes
    ----------
    vertices : (V, 2) float
        Every polygon's corners, shared between the polygons that meet there.
    indptr : (P + 1,) int
        Polygon p's corners are ``vertices[corners[indptr[p]:indptr[p + 1]]]``, CCW.
    corners : (E,) int
        Vertex indices of the polygons' corners, polygon after polygon.
    neighbour : (E,) int
        The polygon across each polygon edge (edge j runs from corner j to the next one
        of its polygon), -1 where the edge is the shape's boundary.
    part : (P,) int
        The part of the decomposition each polygon comes from.
    size : float
        The shape's size (its R), which scales the tolerance on points.
    """

    vertices: np.ndarray
    indptr: np.ndarray
    corners: np.ndarray
    neighbour: np.ndarray
    part: np.ndarray
    size: float
    _mesh: Any = field(repr=False, compare=False)

    @classmethod
    def from_arrays(cls, vertices, indptr, corners, neighbour, part, size: float) -> NavMesh:
        """The mesh of given polygons; raises :class:`InputError` if they do not fit."""
        vertices = np.ascontiguousarray(vertices, dtype=float).reshape(-1, 2)
        arrays = [np.ascontiguousarray(a, dtype=np.int64)
                  for a in (indptr, corners, neighbour, part)]
        if len(arrays[3]) != len(arrays[0]) - 1:
            raise InputError("navmesh: 'part' needs one entry per polygon")
        try:
            mesh = _core.PathMesh(vertices, arrays[0], arrays[1], arrays[2],
                                  POINT_TOLERANCE * float(size))
        except ValueError as error:
            raise InputError(f"navmesh: {error}; write it with NavMesh.save") from None
        for a in (vertices, *arrays):
            a.setflags(write=False)
        return cls(vertices, *arrays, float(size), mesh)

    @property
    def n_polygons(self) -> int:
        return len(self.indptr) - 1

    @cached_property
    def polygons(self) -> tuple[Polygon, ...]:
        """The convex polygons, as shapely polygons (CCW)."""
        counts = np.diff(self.indptr)
        rings = shapely.linearrings(self.vertices[self.corners], indices=np.repeat(
            np.arange(self.n_polygons), counts))
        return tuple(shapely.polygons(rings))

    @cached_property
    def portals(self) -> np.ndarray:
        """(K, 2, 2) int: for each shared edge, its two polygons and its two vertices,
        ``[[polygon_a, polygon_b], [vertex_0, vertex_1]]`` (polygon_a < polygon_b)."""
        owner = np.repeat(np.arange(self.n_polygons), np.diff(self.indptr))
        following = np.arange(len(self.corners)) + 1
        following[self.indptr[1:] - 1] = self.indptr[:-1]
        keep = self.neighbour > owner
        pairs = np.stack([owner[keep], self.neighbour[keep]], axis=1)
        ends = np.stack([self.corners[keep], self.corners[following][keep]], axis=1)
        return np.stack([pairs, ends], axis=1)

    def neighbours(self, polygon: int) -> list[int]:
        """The polygons sharing an edge with `polygon`, in its edge order."""
        edges = self.neighbour[self.indptr[polygon]:self.indptr[polygon + 1]]
        return [int(q) for q in edges if q >= 0]

    @property
    def n_corners(self) -> int:
        """How many reflex corners of the shape a path can bend at."""
        return int(self._mesh.n_corners)

    @property
    def n_links(self) -> int:
        """Links of the corners' visibility graph built so far (each corner's are built
        the first time a search reaches it, and kept)."""
        return int(self._mesh.n_links)

    def shortest_path(self, a, b) -> LineString:
        """The shortest path inside the shape from `a` to `b`.

        Parameters
        ----------
        a, b : (2,) float
            Points in the shape (on its boundary counts).

        Returns
        -------
        shapely.LineString
            From `a` to `b`, bending only at reflex corners of the shape.

        Examples
        --------
        >>> from convexdecomp import decompose
        >>> ell = decompose([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]])
        >>> list(ell.navmesh.shortest_path((1.5, 0.5), (0.5, 1.5)).coords)  # touches (1, 1)
        [(1.5, 0.5), (0.5, 1.5)]
        >>> list(ell.navmesh.shortest_path((1.8, 0.8), (0.8, 1.8)).coords)
        [(1.8, 0.8), (1.0, 1.0), (0.8, 1.8)]
        """
        a, b = (self._points(p, name) for p, name in ((a, "start"), (b, "goal")))
        self._check_inside(a, "start")
        self._check_inside(b, "goal")
        coordinates = self._mesh.path(a[0], b[0])
        if len(coordinates) == 0:
            raise InputError(f"no path from {tuple(a[0])} to {tuple(b[0])}: they lie in separate "
                             "pieces of the shape")
        return LineString(coordinates)

    def inner_distance(self, a, b) -> float:
        """The length of the shortest path inside the shape from `a` to `b` (inf when
        they lie in separate pieces of it).

        Examples
        --------
        >>> from convexdecomp import decompose
        >>> ell = decompose([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]])
        >>> round(ell.navmesh.inner_distance((1.8, 0.8), (0.8, 1.8)), 6)
        1.649242
        """
        return float(self.inner_distances([a], [b])[0])

    def inner_distances(self, a, b=None) -> np.ndarray:
        """Inner distances, vectorised.

        Parameters
        ----------
        a : (n, 2) float
        b : (n, 2) float, optional
            With `b`: the distance from each ``a[i]`` to ``b[i]``. Without: the (n, n)
            matrix between every two points of `a` (the inner-distance shape context's
            boundary samples).

        Returns
        -------
        (n,) or (n, n) float
            inf between points in separate pieces of the shape.

        Examples
        --------
        >>> from convexdecomp import decompose
        >>> ell = decompose([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]).navmesh
        >>> ell.inner_distances([(2, 0), (0, 2), (2, 1)]).round(3).tolist()
        [[0.0, 2.828, 1.0], [2.828, 0.0, 2.414], [1.0, 2.414, 0.0]]
        """
        a = self._points(a, "a")
        if b is None:
            lengths = self._mesh.distance_matrix(a)
            if np.isnan(lengths.diagonal()).any():  # a point outside the shape
                self._check_inside(a, "a")
            return lengths
        b = self._points(b, "b")
        if len(a) != len(b):
            raise ParameterError(f"inner_distances: a has {len(a)} points and b {len(b)}; "
                                 "give one b per a, or leave b out for the matrix")
        lengths = self._mesh.distances(a, b)
        if np.isnan(lengths).any():  # a point outside the shape: say which
            self._check_inside(a, "a")
            self._check_inside(b, "b")
        return lengths

    def _points(self, points, name: str) -> np.ndarray:
        """(n, 2) finite float64 points."""
        try:
            points = np.ascontiguousarray(points, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(f"{name} must be points (x, y), not {points!r}") from None
        if points.ndim == 1:
            points = points.reshape(1, -1)
        if points.ndim != 2 or points.shape[1] != 2 or not np.isfinite(points).all():
            raise ParameterError(f"{name} must be finite points (x, y) or an (n, 2) array")
        return points

    def _check_inside(self, points: np.ndarray, name: str) -> None:
        """InputError naming the points that lie outside the shape, if any."""
        outside = np.flatnonzero(self._mesh.locate(points) < 0)
        if len(outside):
            shown = ", ".join(f"({x:g}, {y:g})" for x, y in points[outside[:5]])
            more = f" and {len(outside) - 5} more" if len(outside) > 5 else ""
            count = "1 point lies" if len(outside) == 1 else f"{len(outside)} points lie"
            raise InputError(f"{name}: {count} outside the shape: {shown}{more}; paths run "
                             "inside it (on its boundary counts)")

    def to_dict(self) -> dict[str, Any]:
        """The navmesh JSON (docs/formats.md): vertices, polygons, neighbours, portals."""
        polygons = np.split(self.corners, self.indptr[1:-1])
        sides = np.split(self.neighbour, self.indptr[1:-1])
        return {
            "format": FORMAT,
            "size": self.size,
            "vertices": self.vertices.tolist(),
            "polygons": [p.tolist() for p in polygons],
            "edge_neighbours": [s.tolist() for s in sides],
            "neighbours": [self.neighbours(p) for p in range(self.n_polygons)],
            "part": self.part.tolist(),
            "portals": [{"polygons": pair.tolist(), "vertices": ends.tolist()}
                        for pair, ends in self.portals],
        }

    @classmethod
    def from_dict(cls, document: dict[str, Any]) -> NavMesh:
        """The mesh a :meth:`to_dict` document describes."""
        if not isinstance(document, dict) or document.get("format") != FORMAT:
            raise InputError(f"not a navmesh document (its 'format' must be {FORMAT!r})")
        polygons = document["polygons"]
        indptr = np.concatenate([[0], np.cumsum([len(p) for p in polygons])])
        return cls.from_arrays(document["vertices"], indptr,
                               np.concatenate([np.asarray(p, dtype=np.int64) for p in polygons]),
                               np.concatenate([np.asarray(s, dtype=np.int64)
                                               for s in document["edge_neighbours"]]),
                               document["part"], document["size"])

    def save(self, path, *, force: bool = False) -> None:
        """Write :meth:`to_dict` as JSON; an existing file is kept unless `force`."""
        refuse_existing(path, force)
        atomic_write_bytes(path, json.dumps(self.to_dict()).encode())

    @classmethod
    def load(cls, path) -> NavMesh:
        """Read a navmesh JSON written by :meth:`save`."""
        try:
            document = json.loads(Path(path).read_text())
        except (OSError, ValueError) as error:
            raise InputError(f"cannot read the navmesh {path}: {error}") from None
        return cls.from_dict(document)

    def __repr__(self) -> str:
        return f"NavMesh(polygons={self.n_polygons}, corners={self.n_corners})"


def is_navmesh_file(path) -> bool:
    """Whether `path` is a navmesh JSON (its first bytes name the format)."""
    path = Path(path)
    if path.suffix.lower() != ".json" or not path.is_file():
        return False
    with path.open("rb") as handle:
        return f'"format": "{FORMAT}"'.encode() in handle.read(200)


def navmesh_of_parts(parts, size: float) -> NavMesh:
    """The navigation mesh of parts that tile a shape: each part split into convex
    polygons (its triangulation merged while convex), portals where polygons meet.

    Parameters
    ----------
    parts : sequence of shapely.Polygon
        Parts that share their common edges vertex for vertex (a decomposition's).
    size : float
        The shape's size, for the tolerance on points.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> mesh = navmesh_of_parts([box(0, 0, 1, 1), box(1, 0, 2, 1)], size=1.0)
    >>> mesh.n_polygons, mesh.portals[:, 0].tolist()
    (2, [[0, 1]])
    """
    pieces = [(i, p) for i, part in enumerate(parts) for p in shapely.get_parts(part)]
    if not pieces:
        raise InputError("navmesh: there are no parts to walk through")
    owner = np.array([i for i, _ in pieces], dtype=np.int64)
    triangles = shapely.constrained_delaunay_triangles(
        np.array([p for _, p in pieces], dtype=object))
    faces = np.repeat(owner, shapely.get_num_geometries(triangles))
    corners = shapely.get_coordinates(shapely.get_parts(triangles)).reshape(-1, 4, 2)[:, :3]
    # GEOS gives the triangles clockwise; the core wants them counterclockwise.
    ab, ac = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    clockwise = ab[:, 0] * ac[:, 1] - ab[:, 1] * ac[:, 0] < 0
    corners[clockwise] = corners[clockwise][:, ::-1]
    vertices, ids = np.unique(corners.reshape(-1, 2), axis=0, return_inverse=True)
    ids = np.ascontiguousarray(ids.reshape(-1, 3), dtype=np.int64)
    indptr, polygon_corners, neighbour, part = _core.merge_convex(
        np.ascontiguousarray(vertices), ids, faces)
    return NavMesh.from_arrays(vertices, indptr, polygon_corners, neighbour, part, size)

