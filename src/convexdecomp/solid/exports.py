"""Files for the tools people load hulls into: JSON, OBJ, GLB, a folder of OBJ files, URDF
(pybullet, ROS), MJCF (MuJoCo) and a label grid (.npy).

Units are the input's; URDF and MJCF read them as metres. Every export says so.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..io.writers import atomic_write_bytes
from .collider_exports import collider_decimals, mjcf_text
from .mass import body_mass, mjcf_inertial, urdf_inertial
from .result import SolidDecomposition, obj_lines

__all__ = ["SOLID_OUTPUTS", "write_solid_output", "simplify_hull", "check_output_path"]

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


def write_solid_output(result: SolidDecomposition, path: str | Path, *,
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
        atomic_write_bytes(path, json.dumps(result.to_dict()).encode())
        return [path]
    if kind == ".npy":
        buffer = io.BytesIO()
        np.save(buffer, result.label_grid())
        atomic_write_bytes(path, buffer.getvalue())
        return [path]
    if kind == ".obj":
        atomic_write_bytes(path, result.to_obj().encode())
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


def simplify_hull(hull, max_vertices: int):
    """A convex hull of at most `max_vertices` corners that contains `hull`.

    Support planes of the hull along its largest facets' normals (and the six axis
    directions, so the result is bounded) are intersected; the most facets whose
    intersection has few enough corners are kept. Every plane touches the hull and has
    it on its inner side, so the result contains the hull: collision stays conservative.

    Examples
    --------
    >>> import trimesh
    >>> ball = trimesh.creation.icosphere(subdivisions=2)
    >>> small = simplify_hull(ball, 16)
    >>> len(small.vertices) <= 16, bool(small.contains(ball.vertices * 0.999).all())
    (True, True)
    """
    import trimesh
    from scipy.spatial import ConvexHull, HalfspaceIntersection

    if max_vertices < 8:
        raise ParameterError(f"max_vertices must be at least 8 (a box), got {max_vertices}")
    if len(hull.vertices) <= max_vertices:
        return hull
    vertices = np.asarray(hull.vertices)
    centre = vertices.mean(axis=0)
    normals = np.asarray(hull.face_normals)
    areas = np.asarray(hull.area_faces)
    # A sliver triangle has no normal (trimesh gives it zeros): its "plane" would be
    # 0 <= 0, which every point lies on, and qhull refuses the whole intersection.
    real = np.linalg.norm(normals, axis=1) > 0.5
    normals, areas = normals[real], areas[real]
    # One normal per plane of the hull (coplanar triangles share theirs), largest first.
    keys = np.round(normals, 6)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    plane_area = np.bincount(inverse.ravel(), weights=areas)
    order = np.argsort(-plane_area, kind="stable")
    candidates = normals[first[order]]
    box = np.vstack([np.eye(3), -np.eye(3)])

    def polytope(count):
        n = np.vstack([box, candidates[:count]])
        offsets = (vertices @ n.T).max(axis=0)
        halfspaces = np.column_stack([n, -offsets])
        points = HalfspaceIntersection(halfspaces, centre).intersections
        # Several planes through one corner give near-copies of it: keep one, or the
        # hull gets sliver faces that are not convex to rounding.
        step = 1e-6 * float(np.ptp(vertices, axis=0).max())
        _, keep = np.unique(np.round(points / step), axis=0, return_index=True)
        points = points[np.sort(keep)]
        corners = points[ConvexHull(points).vertices]
        return trimesh.convex.convex_hull(corners)

    best = polytope(0)
    low, high = 0, len(candidates)
    while low < high:  # the most planes with at most max_vertices corners
        mid = (low + high + 1) // 2
        trial = polytope(mid)
        if len(trial.vertices) <= max_vertices:
            best, low = trial, mid
        else:
            high = mid - 1
    return best
