"""The result of a 3D / n-D decomposition: parts as cell sets, cuts, convex graph, hulls."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Any

import numpy as np

from ..arrays import groups
from ..io.writers import plain, refuse_existing

__all__ = ["SolidDecomposition", "SolidCut", "hull_arrays", "obj_lines", "fixed"]


@dataclass(frozen=True)
class SolidCut:
    """A chosen cut: the plane ``x . normal = offset`` it lies on, its area, the parts on
    its two sides, and its outline in that plane (3D; empty in other dimensions)."""

    normal: np.ndarray
    offset: float
    area: float
    parts: tuple[int, int]
    polygon: np.ndarray
    kind: str


@dataclass(frozen=True, eq=False)
class SolidDecomposition:
    """Parts of a solid, point set or n-D grid, each of concavity at most epsilon.

    Attributes
    ----------
    epsilon, epsilon_abs, R, seconds
        As in :class:`convexdecomp.Decomposition` (epsilon is a fraction of R).
    cells : (N, n) int
        Grid index of every solid cell (point sets: none, shape (0, n)).
    points : (N, n) float
        Cell centres (point sets: the points), in the input's units.
    part_of : (N,) int
        Part of each cell or point.
    cell_size : float
    origin : (n,) float
        Corner of grid cell (0, ..., 0).
    grid_shape : tuple
    cuts : tuple of SolidCut
    part_concavity : (P,) float
        Each part's concavity as a fraction of R: with ``metadata["fit"] == "solid"``
        (meshes' default) the largest distance from its hull's surface to the solid
        (how far the hull sticks out of it), with ``"part"`` the largest distance from
        its hull to the part itself.
    hulls : tuple
        One convex hull per part: a watertight ``trimesh.Trimesh`` in 3D, a
        ``scipy.spatial.ConvexHull`` otherwise.
    graph_edges : tuple of (a, b, cut)
    solver, metadata : mapping
    colliders : tuple of Collider
        With ``colliders="auto"`` or ``"primitives"``: a box, sphere, capsule, cylinder
        or the hull of each part (or group of parts), with its parameters
        (:class:`convexdecomp.solid.primitives.Collider`); empty by default.
    """

    epsilon: float
    epsilon_abs: float
    R: float
    seconds: float
    cells: np.ndarray
    points: np.ndarray
    part_of: np.ndarray
    cell_size: float
    origin: np.ndarray
    grid_shape: tuple
    cuts: tuple
    part_concavity: np.ndarray
    hulls: tuple
    graph_edges: tuple
    solver: Mapping
    metadata: Mapping
    colliders: tuple = ()

    @property
    def dim(self) -> int:
        return self.points.shape[1]

    @property
    def n_parts(self) -> int:
        return len(self.part_concavity)

    @cached_property
    def part_cells(self) -> tuple[np.ndarray, ...]:
        """Cell (or point) ids of each part."""
        return tuple(groups(self.part_of, self.n_parts))

    @property
    def parts(self) -> tuple[np.ndarray, ...]:
        """Each part as the ids of its cells (grids, meshes) or points (point sets):
        ``result.points[part]`` are its coordinates. The same name as the 2D result's."""
        return self.part_cells

    @cached_property
    def graph(self):
        """The convex graph: a node per part (with its concavity), an edge per cut
        (networkx MultiGraph, as in 2D)."""
        import networkx as nx

        g = nx.MultiGraph()
        for i, concavity in enumerate(self.part_concavity.tolist()):
            g.add_node(i, concavity=concavity)
        for a, b, cut in self.graph_edges:
            g.add_edge(a, b, cut=cut, area=self.cuts[cut].area)
        return nx.freeze(g)

    def save(self, path, *, force: bool = False) -> list:
        """Write the result as `path` names it (.json, .obj, .glb, .npy, .urdf, .xml, or a
        folder ending in /); an existing file is kept unless `force`. Returns the files
        written."""
        from .exports import write_solid_output

        if not str(path).endswith("/"):  # a folder checks its own files
            refuse_existing(path, force)
        return write_solid_output(self, path, force=force)

    @property
    def max_concavity(self) -> float:
        return float(self.part_concavity.max()) if self.n_parts else 0.0

    def with_hulls(self, hulls) -> SolidDecomposition:
        """The same result with other hulls (say, simplified ones)."""
        return replace(self, hulls=tuple(hulls))

    def label_grid(self) -> np.ndarray:
        """Grid of part numbers: 0 outside, 1..P for the parts (grids and meshes)."""
        if self.metadata.get("own_hull"):
            raise ValueError("this mesh is within epsilon of its own hull, found without a "
                             "grid (metadata['own_hull']); write .json or .obj instead")
        if not len(self.cells):
            raise ValueError("a point set has no grid; use part_of")
        labels = np.zeros(self.grid_shape, dtype=np.int32)
        labels[tuple(self.cells.T)] = self.part_of + 1
        return labels

    @cached_property
    def overlap_volume(self) -> float | None:
        """The total volume the hulls share, pair by pair, in the input's units (exact
        to rounding: :func:`~convexdecomp.solid.disjoint.pairwise_overlap`), for a
        result asked with ``disjoint=True``; None otherwise (it is measured then, on
        the final hulls, not kept from the run)."""
        if "disjoint" not in self.metadata or self.dim != 3:
            return None
        from .disjoint import pairwise_overlap

        return float(sum(pairwise_overlap(list(self.hulls)).values()))

    def hull_volumes(self) -> np.ndarray:
        return np.array([_volume(h) for h in self.hulls])

    def to_dict(self) -> dict[str, Any]:
        """The JSON contract: the 2D keys (parts, cuts, graph, solver...) plus ``hulls``
        and ``grid``, all in the input's coordinates."""
        cell_volume = self.cell_size ** self.dim if len(self.cells) else 0.0
        volumes = self.hull_volumes()
        parts = [
            {"id": i, "cells": int(len(c)), "volume": float(len(c) * cell_volume),
             "hull_volume": float(v), "concavity": float(k)}
            for i, (c, v, k) in enumerate(zip(self.part_cells, volumes, self.part_concavity,
                                               strict=True))
        ]
        cuts = [
            {"id": i, "normal": c.normal.tolist(), "offset": c.offset, "area": c.area,
             "parts": list(c.parts), "polygon": c.polygon.tolist(), "kind": c.kind}
            for i, c in enumerate(self.cuts)
        ]
        hulls = []
        for i, hull in enumerate(self.hulls):
            vertices, faces = hull_arrays(hull)
            hulls.append({"id": i, "vertices": vertices.tolist(), "faces": faces.tolist(),
                          "volume": float(volumes[i]),
                          "concavity": float(self.part_concavity[i])})
        extra = ({"colliders": [c.to_dict() for c in self.colliders]}
                 if self.colliders else {})
        if self.overlap_volume is not None:
            extra["overlap_volume"] = self.overlap_volume
        return {
            "epsilon": self.epsilon, "epsilon_abs": self.epsilon_abs, "R": self.R,
            "seconds": self.seconds, "dimension": self.dim,
            "units": "the input's (mesh units, grid cells times cell_size, or point units); "
                     "frame: the input's",
            "parts": parts, "cuts": cuts,
            "graph": {"edges": [list(e) for e in self.graph_edges]},
            "hulls": hulls,
            "grid": {"origin": np.asarray(self.origin).tolist(), "cell_size": self.cell_size,
                     "shape": list(self.grid_shape)},
            "solver": plain(dict(self.solver)),
            "metadata": plain(dict(self.metadata)),
            **extra,
        }

    def to_obj(self) -> str:
        """Wavefront OBJ text with one object (``o hull_i``) per hull (3D only)."""
        if self.dim != 3:
            raise ValueError(f"OBJ holds 3D geometry; this result is {self.dim}D")
        lines = ["# convexdecomp: one convex hull per part, in the input's units"]
        first = 1
        for i, hull in enumerate(self.hulls):
            vertices, faces = hull_arrays(hull)
            lines += obj_lines(vertices, faces, f"hull_{i}", first)
            first += len(vertices)
        return "\n".join(lines) + "\n"

    def __repr__(self) -> str:
        return (f"SolidDecomposition(dim={self.dim}, parts={self.n_parts}, "
                f"cuts={len(self.cuts)}, epsilon={self.epsilon:g}, "
                f"max_concavity={self.max_concavity:.4f}, seconds={self.seconds:.3f})")


def obj_lines(vertices, faces, name: str, first: int = 1,
              decimals: int | None = None) -> list[str]:
    """OBJ lines of one object: ``o name``, its vertices and its faces numbered from
    `first`. Vertices are exact (17 digits, so a convex hull read back is still convex),
    or with `decimals`, rounded to that many places (trailing zeros dropped).

    Examples
    --------
    >>> obj_lines([[0.1234567, 2.0, -1e-9]], [[0, 0, 0]], "h", decimals=4)[1]
    'v 0.1235 2 -0'
    """
    lines = [f"o {name}"]
    if decimals is None:
        lines += [f"v {x:.17g} {y:.17g} {z:.17g}"
                  for x, y, z in np.asarray(vertices).tolist()]
    else:
        lines += ["v " + " ".join(fixed(np.asarray(vertices, float).ravel(), decimals)[k:k + 3])
                  for k in range(0, 3 * len(vertices), 3)]
    lines += [f"f {a + first} {b + first} {c + first}"
              for a, b, c in np.asarray(faces).tolist()]
    return lines


def fixed(values, decimals: int) -> list[str]:
    """Each value with `decimals` places, trailing zeros and point dropped.

    Examples
    --------
    >>> fixed([1.5, 2.0, 0.333333], 3), fixed([100.4], 0)
    (['1.5', '2', '0.333'], ['100'])
    """
    text = np.char.mod(f"%.{int(decimals)}f", np.asarray(values, float))
    if decimals > 0:  # "1.500" -> "1.5", "2.000" -> "2" (and never "100" -> "1")
        text = np.char.rstrip(np.char.rstrip(text, "0"), ".")
    return text.tolist()


def hull_arrays(hull) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of a hull: a trimesh, or a scipy ConvexHull (its own
    vertices only, triangles renumbered to them)."""
    if hasattr(hull, "faces"):  # trimesh
        return np.asarray(hull.vertices, dtype=float), np.asarray(hull.faces, dtype=np.int64)
    remap = np.full(len(hull.points), -1, dtype=np.int64)
    remap[hull.vertices] = np.arange(len(hull.vertices))
    return hull.points[hull.vertices], remap[hull.simplices]


def _volume(hull) -> float:
    return float(hull.volume) if hull is not None else 0.0
