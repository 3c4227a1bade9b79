"""A drop-in for ``trimesh.Trimesh.convex_decomposition()``.

::

    hulls = mesh.convex_decomposition()                       # V-HACD through trimesh
    hulls = convexdecomp.trimesh.decompose(mesh)              # this library

Both return a list of convex, watertight ``trimesh.Trimesh`` in the mesh's frame. Options
map as follows (V-HACD's names, which trimesh passes on, are accepted too):

=====================================  ===================================================
V-HACD / CoACD option                  here
=====================================  ===================================================
``maxConvexHulls`` / ``max_convex_hull``  ``max_hulls``: join parts until at most this many
``maxNumVerticesPerCH`` / ``max_ch_vertex``  ``max_hull_vertices``: conservative simplification
CoACD ``threshold``                    ``epsilon_coacd`` (same units: longest side = 2)
``resolution`` (voxels in all)         ``resolution``: cells along the longest side
=====================================  ===================================================

Any other keyword goes to :func:`convexdecomp.decompose_solid` (``epsilon``,
``epsilon_abs``, ``directions``, ``timeout``...).
"""

from __future__ import annotations

from .errors import ParameterError
from .solid import decompose_solid, simplify_hull

__all__ = ["decompose"]

_ALIASES = {"maxConvexHulls": "max_hulls", "max_convex_hull": "max_hulls",
            "maxNumVerticesPerCH": "max_hull_vertices", "max_ch_vertex": "max_hull_vertices",
            "threshold": "epsilon_coacd"}


def decompose(mesh, **options) -> list:
    """Convex hulls of `mesh` (a ``trimesh.Trimesh``), one per part.

    Without a bound the default is CoACD's: ``epsilon_coacd=0.05``.

    Examples
    --------
    >>> import trimesh
    >>> hulls = decompose(trimesh.creation.box((3.0, 1.0, 1.0)))
    >>> len(hulls), all(h.is_watertight and h.is_convex for h in hulls)
    (1, True)
    """
    for alias, name in _ALIASES.items():
        if alias in options:
            if name in options:
                raise ParameterError(f"give {alias} or {name}, not both")
            options[name] = options.pop(alias)
    if "resolution" in options and options["resolution"] is not None \
            and options["resolution"] > 1024:
        # V-HACD's resolution counts voxels in all; ours counts cells along a side.
        options["resolution"] = int(round(options["resolution"] ** (1 / 3)))
    max_vertices = options.pop("max_hull_vertices", None)
    if not any(k in options for k in ("epsilon", "epsilon_abs", "epsilon_coacd")):
        options["epsilon_coacd"] = 0.05
    result = decompose_solid(mesh, **options)
    hulls = [h for h in result.hulls if len(h.faces)]
    if max_vertices is not None:
        hulls = [simplify_hull(h, int(max_vertices)) for h in hulls]
    return hulls
