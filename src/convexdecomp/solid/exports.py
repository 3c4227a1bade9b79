"""Files for the tools people load hulls into: JSON, OBJ, GLB, a folder of OBJ files, URDF
(pybullet, ROS), MJCF (MuJoCo) and a label grid (.npy).

Units are the input's; URDF and MJCF read them as metres. Every export says so.
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..arrays import hull_arrays
from ..errors import ParameterError
from ..io.files import atomic_write_bytes, plain
from .collider_exports import collider_decimals, mjcf_text
from .mass import body_mass, mjcf_inertial, urdf_inertial
from .text import obj_lines

if TYPE_CHECKING:  # annotations only: the exports take a result, it knows none of them
    from .result import SolidResult

__all__ = ["SOLID_OUTPUTS", "write_solid_output", "check_output_path", "solid_dict",
           "solid_obj"]

SOLID_OUTPUTS = (".json", ".obj", ".glb", ".npy", ".urdf", ".xml", "FOLDER/")
#: Density for the mass of URDF / MJCF bodies, kg per cubic unit (water, in metres).
DENSITY = 1000.0


def check_output_path(path: str | Path) -> str:
    """The kind of output `path` names: a suffix in SOLID_OUTPUTS or 'folder'."""
    path = Path(path)
    if str(path).endswith(("/", "\\")) or (path.exists() and path.is_dir()) or not path.suffix:
        return "folder"
    suffix = path.suffix.lower()
    if suffix not in SOLID_OUTPUTS:
        raise ParameterError(f"output {str(path)!r}: suffix {suffix!r} is not a 3D format, "
                             f"must be one of {', '.join(SOLID_OUTPUTS)}")
    return suffix


def write_solid_output(result: SolidResult, path: str | Path, *,
                       visual=None, force: bool = False,
                       written: set[Path] | None = None) -> list[Path]:
    """Write `result` as `path` names it; returns every file written.

    URDF and MJCF files come with a folder ``NAME_meshes/`` beside them holding one OBJ
    per hull and the visual mesh (`visual`, the input mesh). Existing files are not
    overwritten unless `force`, except those in `written` (this run's own).
    """
    written = set() if written is None else written
    kind = check_output_path(path)
    path = Path(path)
    if kind in (".obj", ".urdf", ".xml", ".glb", "folder") and result.dim != 3:
        raise ParameterError(f"{kind} holds 3D hulls; this result is {result.dim}D "
                             "(write .json or .npy)")
    if kind == ".json":
        atomic_write_bytes(path, json.dumps(solid_dict(result)).encode())
        return [path]
    if kind == ".npy":
        buffer = io.BytesIO()
        np.save(buffer, result.label_grid())
        atomic_write_bytes(path, buffer.getvalue())
        return [path]
    if kind == ".obj":
        atomic_write_bytes(path, solid_obj(result).encode())
        return [path]
    if kind == ".glb":
        if result.colliders:
            from .gltf_physics import physics_glb

            atomic_write_bytes(path, physics_glb(result, visual, DENSITY))
        else:
            atomic_write_bytes(path, _scene(result).export(file_type="glb"))
        return [path]
    if kind == "folder":
        return _write_folder(result, path, force=force, written=written)
    folder = path.with_name(path.stem + "_meshes")
    only = ([c.parts[0] for c in result.colliders if not c.is_primitive]
            if result.colliders else None)
    if result.colliders and kind == ".xml":
        only = []  # MJCF carries its hull colliders' corners inline
    meshes = _write_folder(result, folder, visual=visual, force=force, written=written,
                           only=only,
                           decimals=collider_decimals(result) if result.colliders else None,
                           exact={c.parts[0] for c in result.colliders if c.exact})
    relative = folder.name
    if result.colliders:
        from .collider_exports import collider_mjcf, collider_urdf

        text = (collider_urdf(result, path.stem, relative, visual is not None, DENSITY)
                if kind == ".urdf"
                else collider_mjcf(result, path.stem, relative, visual is not None, DENSITY))
    else:
        text = (_urdf(result, path.stem, relative, visual is not None) if kind == ".urdf"
                else _mjcf(result, path.stem, relative, visual is not None))
    atomic_write_bytes(path, text.encode())
    return [path, *meshes]


def _write_folder(result, folder: Path, *, visual=None, force: bool = False,
                  written: set[Path], only: list[int] | None = None,
                  decimals: int | None = None, exact: set | None = None) -> list[Path]:
    hulls = list(range(len(result.hulls))) if only is None else only
    if hulls or visual is not None:
        folder.mkdir(parents=True, exist_ok=True)
    names = [folder / f"hull_{i}.obj" for i in hulls]
    if visual is not None:
        names.append(folder / "visual.obj")
    existing = [str(n) for n in names if n.exists() and n not in written]
    if existing and not force:
        raise ParameterError(f"{existing[0]} already exists; pass --force to overwrite")
    for name, i in zip(names, hulls, strict=False):
        hull = result.hulls[i]
        places = None if exact and i in exact else decimals  # exact: all its digits
        atomic_write_bytes(name, _obj_text(hull.vertices, hull.faces, f"hull_{i}", places))
    if visual is not None:
        atomic_write_bytes(names[-1], _obj_text(visual.vertices, visual.faces, "visual"))
    return names


def _obj_text(vertices, faces, name: str, decimals: int | None = None) -> bytes:
    lines = [f"# convexdecomp {name}; units: the input's",
             *obj_lines(vertices, faces, name, decimals=decimals)]
    return ("\n".join(lines) + "\n").encode()


def _scene(result):
    import trimesh

    scene = trimesh.Scene()
    for i, hull in enumerate(result.hulls):
        scene.add_geometry(hull, geom_name=f"hull_{i}", node_name=f"hull_{i}")
    return scene


def _urdf(result, name: str, folder: str, with_visual: bool) -> str:
    mass, com, inertia, source = body_mass(result, DENSITY)
    collisions = "\n".join(
        f'    <collision name="hull_{i}"><geometry><mesh filename="{folder}/hull_{i}.obj"/>'
        "</geometry></collision>" for i in range(len(result.hulls)))
    visual = (f'    <visual><geometry><mesh filename="{folder}/visual.obj"/></geometry>'
              "</visual>\n" if with_visual else "")
    return f"""<?xml version="1.0"?>
<!-- convexdecomp: {len(result.hulls)} convex collision hulls, epsilon {result.epsilon:.4g} R.
     Units: the input's, read as metres; frame: the input mesh's. Mass from {source}
     at {DENSITY:g} kg/m^3. -->
<robot name="{name}">
  <link name="{name}">
{urdf_inertial(mass, com, inertia)}
{visual}{collisions}
  </link>
</robot>
"""


def _mjcf(result, name: str, folder: str, with_visual: bool) -> str:
    assets = [f'    <mesh name="hull_{i}" file="{folder}/hull_{i}.obj"/>'
              for i in range(len(result.hulls))]
    geoms = [f'      <geom name="hull_{i}" type="mesh" mesh="hull_{i}" contype="1" '
             f'conaffinity="1" group="3" density="{DENSITY:g}"/>'
             for i in range(len(result.hulls))]
    if with_visual:
        assets.append(f'    <mesh name="visual" file="{folder}/visual.obj"/>')
        geoms.append('      <geom name="visual" type="mesh" mesh="visual" contype="0" '
                     'conaffinity="0" group="1" mass="0"/>')
    mass, com, inertia, source = body_mass(result, DENSITY)
    geoms.insert(0, mjcf_inertial(mass, com, inertia))
    comment = (f"{len(result.hulls)} convex collision hulls (group 3, collide),\n     the "
               "input mesh as visual only (group 1, contype/conaffinity 0). Units: the "
               "input's,\n     read as metres; frame: the input mesh's. Mass from "
               f"{source}.")
    return mjcf_text(comment, name, assets, geoms)


def solid_dict(result: SolidResult) -> dict[str, Any]:
    """The JSON contract of a result: the 2D keys (parts, cuts, graph, solver...) plus
    ``hulls`` and ``grid``, all in the input's coordinates (plain Python types only).

    Examples
    --------
    >>> import trimesh
    >>> from convexdecomp import decompose
    >>> document = solid_dict(decompose(trimesh.creation.box()))
    >>> len(document["hulls"]), document["dimension"]
    (1, 3)
    """
    cell_volume = result.cell_size ** result.dim if len(result.cells) else 0.0
    volumes = result.hull_volumes()
    parts = [
        {"id": i, "cells": int(len(c)), "volume": float(len(c) * cell_volume),
         "hull_volume": float(v), "concavity": float(k)}
        for i, (c, v, k) in enumerate(zip(result.part_cells, volumes, result.part_concavity,
                                           strict=True))
    ]
    cuts = [
        {"id": i, "normal": c.normal.tolist(), "offset": c.offset, "area": c.area,
         "parts": list(c.parts), "polygon": c.polygon.tolist(), "kind": c.kind}
        for i, c in enumerate(result.cuts)
    ]
    hulls = []
    for i, hull in enumerate(result.hulls):
        vertices, faces = hull_arrays(hull)
        hulls.append({"id": i, "vertices": vertices.tolist(), "faces": faces.tolist(),
                      "volume": float(volumes[i]),
                      "concavity": float(result.part_concavity[i])})
    extra = ({"colliders": [c.to_dict() for c in result.colliders]}
             if result.colliders else {})
    if result.overlap_volume is not None:
        extra["overlap_volume"] = result.overlap_volume
    return {
        "epsilon": result.epsilon, "epsilon_abs": result.epsilon_abs, "R": result.R,
        "seconds": result.seconds, "dimension": result.dim,
        "units": "the input's (mesh units, grid cells times cell_size, or point units); "
                 "frame: the input's",
        "parts": parts, "cuts": cuts,
        "graph": {"edges": [list(e) for e in result.graph_edges]},
        "hulls": hulls,
        "grid": {"origin": np.asarray(result.origin).tolist(), "cell_size": result.cell_size,
                 "shape": list(result.grid_shape)},
        "solver": plain(dict(result.solver)),
        "metadata": plain(dict(result.metadata)),
        **extra,
    }


def solid_obj(result: SolidResult) -> str:
    """Wavefront OBJ text of a result, one object (``o hull_i``) per hull (3D only).

    Examples
    --------
    >>> import trimesh
    >>> from convexdecomp import decompose
    >>> solid_obj(decompose(trimesh.creation.box())).count("o hull_")
    1
    """
    if result.dim != 3:
        raise ValueError(f"OBJ holds 3D geometry; this result is {result.dim}D")
    lines = ["# convexdecomp: one convex hull per part, in the input's units"]
    first = 1
    for i, hull in enumerate(result.hulls):
        vertices, faces = hull_arrays(hull)
        lines += obj_lines(vertices, faces, f"hull_{i}", first)
        first += len(vertices)
    return "\n".join(lines) + "\n"
