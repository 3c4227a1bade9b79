"""The 3D / n-D decomposition users get: the result with the methods that write it.

:class:`~convexdecomp.solid.result.SolidResult` holds the parts and knows no file
format; :mod:`.exports` takes a result and writes it. This class sits on both, so the
result and the exports never import each other.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..io.files import refuse_existing
from .exports import solid_dict, solid_obj, write_solid_output
from .result import SolidResult

__all__ = ["SolidDecomposition"]


class SolidDecomposition(SolidResult):
    """Parts of a solid, point set or n-D grid, each of concavity at most epsilon, with
    their file formats.

    The parts, cuts, hulls and graph are those of
    :class:`~convexdecomp.solid.result.SolidResult`; this class adds the methods that
    write them (:mod:`convexdecomp.solid.exports` takes the result and does the work).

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

    def save(self, path, *, force: bool = False) -> list[Path]:
        """Write the result as `path` names it (.json, .obj, .glb, .npy, .urdf, .xml, or a
        folder ending in /); an existing file is kept unless `force`. Returns the files
        written.

        Examples
        --------
        >>> import tempfile, pathlib, trimesh
        >>> from convexdecomp import decompose
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "box.obj"
        >>> [p.name for p in decompose(trimesh.creation.box()).save(path)]
        ['box.obj']
        """
        if not str(path).endswith("/"):  # a folder checks its own files
            refuse_existing(path, force)
        return write_solid_output(self, path, force=force)

    def to_dict(self) -> dict[str, Any]:
        """The JSON contract: the 2D keys (parts, cuts, graph, solver...) plus ``hulls``
        and ``grid``, all in the input's coordinates."""
        return solid_dict(self)

    def to_obj(self) -> str:
        """Wavefront OBJ text with one object (``o hull_i``) per hull (3D only)."""
        return solid_obj(self)
