"""One mesh of a robot decomposed: the work a worker process does.

The outcome is plain data (JSON-ready), so it crosses the process pool, goes into the
cache and comes back out unchanged: ``{"triangles", "seconds", "colliders", "warning",
"error"}``, each collider ``{"kind": "hull", "vertices", "faces"}`` or a primitive
``{"kind", "centre", "rotation", "half_extents", "radius", "half_height"}`` in the
mesh's coordinates with its scale applied.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["decompose_mesh", "load_scaled_mesh", "SOLID_OPTIONS"]

#: The options of :func:`convexdecomp.decompose_solid` a robot run passes on.
SOLID_OPTIONS = ("epsilon", "epsilon_abs", "epsilon_coacd", "resolution", "max_hulls",
                 "colliders")


def load_scaled_mesh(path: str | Path, scale) -> Any:
    """The mesh file as one trimesh (a scene's meshes joined, placed by their nodes),
    scaled as the robot file says; faces turned back when the scale mirrors it.

    Examples
    --------
    >>> import tempfile, trimesh
    >>> name = Path(tempfile.mkdtemp()) / "b.stl"
    >>> _ = trimesh.creation.box((1, 2, 3)).export(name)
    >>> load_scaled_mesh(name, (2, 1, 1)).extents.tolist()
    [2.0, 2.0, 3.0]
    """
    import trimesh

    mesh = trimesh.load(str(path), force="mesh", process=False)
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ValueError("no triangles in it")
    scale = np.asarray(scale, dtype=float)
    faces = np.asarray(mesh.faces)
    if np.prod(np.sign(scale)) < 0:  # a mirror turns every face inside out
        faces = faces[:, ::-1]
    return trimesh.Trimesh(np.asarray(mesh.vertices, dtype=float) * scale, faces,
                           process=False)


def _collider(c, hulls) -> dict[str, Any]:
    if not c.is_primitive:
        return _hull(hulls[c.parts[0]])
    return {"kind": c.kind, "centre": np.asarray(c.centre, float).tolist(),
            "rotation": np.asarray(c.rotation, float).tolist(),
            "half_extents": np.asarray(c.half_extents, float).tolist(),
            "radius": float(c.radius), "half_height": float(c.half_height)}


def _hull(hull) -> dict[str, Any]:
    return {"kind": "hull", "vertices": np.asarray(hull.vertices, float).tolist(),
            "faces": np.asarray(hull.faces, int).tolist()}


def decompose_mesh(path: str, scale, options: dict[str, Any],
                   max_hull_vertices: int | None = None) -> dict[str, Any]:
    """Decompose one mesh file with :func:`convexdecomp.decompose_solid`.

    A file trimesh cannot read sets ``error`` (the robot run stops before writing); a
    mesh that reads but does not decompose (open, flat, degenerate) sets ``warning`` and
    no colliders (its original element is kept).

    Examples
    --------
    >>> import tempfile, trimesh
    >>> name = Path(tempfile.mkdtemp()) / "b.stl"
    >>> _ = trimesh.creation.box((1, 2, 3)).export(name)
    >>> outcome = decompose_mesh(str(name), (1, 1, 1), {})
    >>> outcome["triangles"], [c["kind"] for c in outcome["colliders"]]
    (12, ['hull'])
    """
    from ..solid import decompose_solid, simplify_hull

    start = time.perf_counter()
    outcome: dict[str, Any] = {"triangles": 0, "seconds": 0.0, "colliders": [],
                               "warning": None, "error": None}
    try:
        mesh = load_scaled_mesh(path, scale)
    except Exception as exc:  # trimesh raises many kinds on a file it cannot parse
        outcome["error"] = f"cannot be read as a mesh ({type(exc).__name__}: {exc})"
        return outcome
    outcome["triangles"] = int(len(mesh.faces))
    try:
        result = decompose_solid(mesh, **{k: v for k, v in options.items() if v is not None})
        if result.colliders:
            colliders = [_collider(c, result.hulls) for c in result.colliders]
        else:
            hulls = [h for h in result.hulls if h is not None]
            if max_hull_vertices is not None:
                hulls = [simplify_hull(h, max_hull_vertices) for h in hulls]
            colliders = [_hull(h) for h in hulls]
        if not colliders:
            raise ValueError("no hull came out")
        outcome["colliders"] = colliders
        if "warning" in result.metadata:
            outcome["warning"] = str(result.metadata["warning"])
    except Exception as exc:  # one bad mesh keeps its element; the robot goes on
        outcome["warning"] = (f"not decomposed, original element kept "
                              f"({type(exc).__name__}: {exc})")
    outcome["seconds"] = time.perf_counter() - start
    return outcome
