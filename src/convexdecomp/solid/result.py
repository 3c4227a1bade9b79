"""The result of a 3D / n-D decomposition: parts as cell sets, cuts, convex graph, hulls.

It knows no file format: :mod:`.exports` takes a result and writes it, and
:class:`convexdecomp.solid.decomposition.SolidDecomposition`, the class users get, adds
the methods that call it (``save``, ``to_dict``, ``to_obj``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from ..arrays import groups

__all__ = ["SolidResult", "SolidCut"]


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
class SolidResult:
    """Parts of a solid, point set or n-D grid, each of concavity at most epsilon, without
    file formats (the attributes are documented on
    :class:`convexdecomp.SolidDecomposition`)."""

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

    @property
    def max_concavity(self) -> float:
        return float(self.part_concavity.max()) if self.n_parts else 0.0

    def with_hulls(self, hulls) -> SolidResult:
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
        from .disjoint import pairwise_overlap  # below this module; lazy for scipy's sake

        return float(sum(pairwise_overlap(list(self.hulls)).values()))

    def hull_volumes(self) -> np.ndarray:
        return np.array([_volume(h) for h in self.hulls])

    def __repr__(self) -> str:
        return (f"SolidDecomposition(dim={self.dim}, parts={self.n_parts}, "
                f"cuts={len(self.cuts)}, epsilon={self.epsilon:g}, "
                f"max_concavity={self.max_concavity:.4f}, seconds={self.seconds:.3f})")


def _volume(hull) -> float:
    return float(hull.volume) if hull is not None else 0.0
