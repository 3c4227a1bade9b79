"""The immutable result of a decomposition: parts, cuts, hulls, convex graph, metrics.

It knows no file format: :mod:`convexdecomp.io.writers` takes a result and writes it,
and :class:`convexdecomp.planar.decomposition.Decomposition`, the class users get, adds
the methods that call them (``save``, ``to_dict``, ``to_svg``...).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry import LineString, MultiLineString, MultiPolygon, Polygon

from ..arrays import readonly
from ..metrics import hull_excess

if TYPE_CHECKING:
    import networkx as nx

    from .paths import NavMesh

__all__ = ["Cut", "PlanarResult"]


@dataclass(frozen=True)
class Cut:
    """One chosen cut: a chord of the shape.

    Attributes
    ----------
    segment : (2, 2) float
        End points, in input coordinates.
    length : float
    direction : (2,) float
        Direction of the height function whose level line the chord lies on.
    """

    segment: np.ndarray
    length: float
    direction: np.ndarray


@dataclass(frozen=True)
class PlanarResult:
    """Parts of bounded concavity and the cuts that make them, without file formats
    (the attributes are documented on :class:`convexdecomp.Decomposition`)."""

    shape: Polygon | MultiPolygon
    parts: tuple[Polygon, ...]
    cuts: tuple[Cut, ...]
    epsilon: float
    epsilon_abs: float
    R: float
    seconds: float
    solver: MappingProxyType
    part_depth: np.ndarray
    graph_edges: tuple[tuple[int, int, int], ...]
    metadata: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))

    @cached_property
    def hulls(self) -> tuple[Polygon, ...]:
        """Convex hull of each part."""
        return tuple(p.convex_hull for p in self.parts)

    @cached_property
    def graph(self) -> nx.Graph:
        """The convex graph: a node per part (its area and anchor point), an edge per shared
        cut, carrying the portal a planner crosses there (the cut's segment, the edge the
        two parts share), its length and a weight (anchor to the portal's middle to anchor)
        for networkx's shortest paths.

        Examples
        --------
        >>> import networkx as nx
        >>> from convexdecomp import decompose
        >>> ell = decompose([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], epsilon=0.01)
        >>> [sorted(data["portal"].round(2).tolist()) for *_, data in ell.graph.edges(data=True)]
        [[[1.0, 0.0], [1.0, 1.0]]]
        >>> nx.shortest_path(ell.graph, 0, 1, weight="weight")
        [0, 1]
        """
        import networkx as nx  # start-up budget: only for who asks for the graph

        g = nx.MultiGraph()
        for i, part in enumerate(self.parts):
            g.add_node(i, area=part.area, anchor=self.part_anchors[i])
        for a, b, cut in self.graph_edges:
            portal = readonly(self._portal(a, b, cut))
            middle = portal.mean(axis=0)
            weight = float(np.linalg.norm(self.part_anchors[a] - middle)
                           + np.linalg.norm(self.part_anchors[b] - middle))
            g.add_edge(a, b, cut=cut, length=self.cuts[cut].length, portal=portal,
                       weight=weight)
        return nx.freeze(g)

    def _portal(self, a: int, b: int, cut: int) -> np.ndarray:
        """(2, 2) ends of the boundary parts `a` and `b` share (the cut's chord as the
        sweep found it may lie a rounding off the parts' common edge)."""
        shared = shapely.line_merge(shapely.intersection(self.parts[a].boundary,
                                                         self.parts[b].boundary))
        lines = [g for g in shapely.get_parts(shared) if g.geom_type == "LineString"]
        if not lines:
            return np.asarray(self.cuts[cut].segment, dtype=float)
        coordinates = shapely.get_coordinates(max(lines, key=lambda g: g.length))
        return coordinates[[0, -1]]

    @cached_property
    def navmesh(self) -> NavMesh:
        """The parts split into truly convex polygons, with the edges they share: the
        navigation mesh that :meth:`shortest_path` and :meth:`inner_distances` search
        (:class:`convexdecomp.planar.paths.NavMesh`). Built on first use."""
        from .paths import navmesh_of_parts

        return navmesh_of_parts(self.parts, self.R)

    def shortest_path(self, a, b) -> LineString:
        """The exact Euclidean shortest path inside the shape from point `a` to `b`, a
        LineString bending only at reflex corners (whatever epsilon the parts were made
        with). Points outside the shape get an :class:`~convexdecomp.errors.InputError`.

        Examples
        --------
        >>> from convexdecomp import decompose
        >>> ell = decompose([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]])
        >>> ell.shortest_path((1.8, 0.8), (0.8, 1.8)).wkt
        'LINESTRING (1.8 0.8, 1 1, 0.8 1.8)'
        """
        return self.navmesh.shortest_path(a, b)

    def inner_distance(self, a, b) -> float:
        """The length of :meth:`shortest_path` (inf between separate pieces)."""
        return self.navmesh.inner_distance(a, b)

    def inner_distances(self, a, b=None) -> np.ndarray:
        """Inner distances: from each ``a[i]`` to ``b[i]``, or, without `b`, the (n, n)
        matrix between all points of `a` (the inner-distance shape context's samples).
        See :meth:`convexdecomp.planar.paths.NavMesh.inner_distances`."""
        return self.navmesh.inner_distances(a, b)

    @cached_property
    def part_directional(self) -> np.ndarray:
        """The paper's directional concavity of each part, in units of R.

        The largest, over the sampled directions (and those the verification added), of
        the dip two same-height points of the part must take to meet inside it
        (:func:`convexdecomp.mutex.directional_concavity`). Computed on first use. The
        parts of a detailed input are measured on copies simplified as the engine's copy
        was (by ``metadata["simplify_tolerance"]``, 1 % of epsilon): a 200,000-vertex
        outline's parts are swept as a few hundred vertices, and each figure is within
        twice that tolerance of the part's own.
        """
        from .. import _core
        from ..directions import half_circle_directions
        from .shape import PlanarShape

        directions = half_circle_directions(int(self.solver.get("base_directions", 16)))
        simplified = self.metadata.get("simplify_deviation", 0.0) > 0
        tolerance = self.metadata.get("simplify_tolerance", 0.0) if simplified else 0.0
        values = []
        for part in self.parts:
            copy = part.simplify(tolerance, preserve_topology=True) if tolerance else part
            shape = PlanarShape(copy)
            # mutex.directional_concavity on the sweep, read by the core from the sweep
            # itself (its arrays read out a sweep at a time were most of this loop)
            values.append(max(_core.sweep_directional_concavity(shape.sweep(d).core)
                              for d in directions))
        return readonly(np.array(values) / self.R)

    @cached_property
    def part_anchors(self) -> np.ndarray:
        """(q, 2) a point per part for the convex graph: its centroid, or, when the
        centroid falls outside the part (a C-shaped part), a point inside it."""
        points = []
        for part in self.parts:
            point = part.centroid
            if not part.contains(point):
                point = part.point_on_surface()
            points.append((point.x, point.y))
        return readonly(np.array(points).reshape(-1, 2))

    @cached_property
    def skeleton(self) -> MultiLineString:
        """The approximate skeleton from the convex graph (paper section 5): for every cut,
        the polyline from one part's anchor through the cut's midpoint to the other's."""
        lines = []
        for a, b, cut in self.graph_edges:
            middle = np.asarray(self.cuts[cut].segment).mean(axis=0)
            lines.append([self.part_anchors[a], middle, self.part_anchors[b]])
        return MultiLineString(lines)

    def reeb_graphs(self, direction=None, prune: float | None = None) -> list:
        """The Reeb graph of each connected component of the shape for one direction.

        Parameters
        ----------
        direction : float (degrees) or (2,) vector, optional
            Direction of the height function; default 90 degrees (the y axis; for an
            image that is down the rows, the paper's "vertical").
        prune : float, optional
            Leaf arcs spanning less height than this are dropped (default: epsilon_abs,
            which removes the bumps of a traced pixel boundary).

        Returns
        -------
        list of :class:`convexdecomp.planar.reeb.ReebGraph`
        """
        from .reeb import reeb_graph
        from .shape import sweepable_pieces

        if direction is None:
            direction = 90.0
        if np.ndim(direction) == 0:
            angle = np.radians(float(direction))
            direction = np.array([np.cos(angle), np.sin(angle)])
        direction = np.asarray(direction, dtype=float)
        direction = direction / np.linalg.norm(direction)
        prune = self.epsilon_abs if prune is None else float(prune)
        return [reeb_graph(piece, direction, prune)
                for piece in sweepable_pieces(self.shape, self.R)]

    @property
    def total_cut_length(self) -> float:
        """Sum of the cut lengths, in input units."""
        return float(sum(c.length for c in self.cuts))

    @property
    def max_depth(self) -> float:
        """Largest part depth concavity, in units of R."""
        return float(self.part_depth.max()) if len(self.part_depth) else 0.0

    @cached_property
    def hull_excess(self) -> np.ndarray:
        """area(H(P)) / area(P) - 1 for each part."""
        return readonly([hull_excess(p) for p in self.parts])

    def __repr__(self) -> str:
        return (f"Decomposition(parts={len(self.parts)}, cuts={len(self.cuts)}, "
                f"epsilon={self.epsilon:g}, max_depth={self.max_depth:.4f}, "
                f"seconds={self.seconds:.3f})")

