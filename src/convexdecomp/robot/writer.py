"""The output robot: the input's tree with only the elements that must change changed.

URDF: each decomposed ``<collision>`` becomes one ``<collision>`` per collider, with the
same ``<origin>`` (a primitive's own pose composed with it), hulls as OBJ files in
``meshes/LINK/`` beside the output; with ``source="visual"`` the colliders are added
after the visual element. Every other mesh and texture path is rewritten relative to the
output's folder, so the output loads from where it is.

MJCF: each decomposed mesh geom gets one geom per collider after it (hulls as new
``<mesh>`` assets holding their corners inline: MuJoCo hulls a mesh's vertices anyway,
so no faces and no files are needed; primitives inside a ``<frame>`` with the geom's
pose), each with the original's attributes (class, friction, material, ...) and
``mass="0"``, so the body's mass and inertia stay what they were; the original collision
geom turns visual-only (``contype="0" conaffinity="0"``, group :data:`VISUAL_GROUP`).
``compiler meshdir`` and ``texturedir`` are rewritten to point from the output's folder
at the input's files.
"""

from __future__ import annotations

import copy
import os
import re
import xml.etree.ElementTree as ET
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from .model import MeshRef, RobotModel

__all__ = ["plan_output", "VISUAL_GROUP", "COLLISION_GROUP", "mesh_folder"]

#: MJCF group of an original collision geom turned visual-only (MuJoCo's viewer shows
#: groups 0 to 2, so it is still drawn where it was).
VISUAL_GROUP = "2"
#: MJCF group of the colliders made from visual meshes (``source="visual"``).
COLLISION_GROUP = "3"
#: Geom attributes that place it; a ``<frame>`` takes them for its primitives.
POSE = ("pos", "quat", "euler", "axisangle", "xyaxes", "zaxis")


def mesh_folder(link: str) -> str:
    """The folder name of a link's hull files (characters a file system may refuse are
    replaced).

    Examples
    --------
    >>> mesh_folder("panda/link 1")
    'panda_link_1'
    """
    return re.sub(r"[^A-Za-z0-9_.-]", "_", link) or "link"


def _relative(path: Path, folder: Path) -> str:
    return Path(os.path.relpath(path, folder)).as_posix()


def _number(value: float) -> str:
    return repr(float(value)) if value != 0 else "0"  # repr: the exact double


def _numbers(values) -> str:
    return " ".join(_number(v) for v in np.ravel(values))


def _obj(collider: dict[str, Any], name: str) -> bytes:
    lines = [f"# convexdecomp {name}: one convex hull; units: the robot's"]
    lines += [f"v {_numbers(v)}" for v in collider["vertices"]]
    lines += ["f " + " ".join(str(int(i) + 1) for i in f) for f in collider["faces"]]
    return ("\n".join(lines) + "\n").encode()


def _parents(root: ET.Element) -> dict[ET.Element, ET.Element]:
    return {child: parent for parent in root.iter() for child in parent}


def _replace(parent: ET.Element, old: ET.Element, new: list[ET.Element], keep: bool) -> None:
    """Put `new` where `old` is (after it when `keep`), with `old`'s indentation."""
    position = list(parent).index(old)
    before = parent[position - 1].tail if position else parent.text
    indent = before if before and not before.strip() else "\n"
    for element in new:
        element.tail = indent
    if new and not keep:  # the last new element closes as the old one did
        new[-1].tail = old.tail
    elif new:  # after `old`: it now ends with the indent, the last new one as it did
        new[-1].tail, old.tail = old.tail, indent
    if not keep:
        parent.remove(old)
        position -= 1
    for offset, element in enumerate(new, start=1):
        parent.insert(position + offset, element)


def _append(parent: ET.Element, element: ET.Element) -> None:
    """Append `element` at its siblings' indentation."""
    if len(parent):
        last = parent[-1]
        element.tail = last.tail
        last.tail = parent.text if parent.text and not parent.text.strip() else "\n"
    parent.append(element)


def _transform(origin: ET.Element | None) -> np.ndarray:
    import trimesh

    xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None
                              else "0 0 0").split()]
    rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None
                              else "0 0 0").split()]
    matrix = trimesh.transformations.euler_matrix(*rpy, axes="sxyz")  # URDF's fixed x, y, z
    matrix[:3, 3] = xyz
    return matrix


def _urdf_primitives(c: dict[str, Any], origin: np.ndarray) -> list[tuple[np.ndarray, str]]:
    """(pose in the link, geometry XML) of a primitive; a capsule is a cylinder and two
    spheres (URDF has no capsule)."""
    pose = np.eye(4)
    pose[:3, :3] = np.asarray(c["rotation"])
    pose[:3, 3] = c["centre"]
    pose = origin @ pose
    r = c["radius"]
    if c["kind"] == "box":
        return [(pose, f'<box size="{_numbers(2 * np.asarray(c["half_extents"]))}"/>')]
    if c["kind"] == "sphere":
        return [(pose, f'<sphere radius="{_number(r)}"/>')]
    out = [(pose, f'<cylinder radius="{_number(r)}" length="{_number(2 * c["half_height"])}"/>')]
    if c["kind"] == "capsule":
        for sign in (1, -1):
            end = pose.copy()
            end[:3, 3] = pose[:3, 3] + sign * c["half_height"] * pose[:3, 2]
            out.append((end, f'<sphere radius="{_number(r)}"/>'))
    return out


def _urdf(model: RobotModel, outcomes: dict[MeshRef, dict], out: Path) -> dict[Path, bytes]:
    import trimesh

    folder = out.parent
    files: dict[Path, bytes] = {}
    for element, attribute, resolved in model.files:
        element.set(attribute, _relative(resolved, folder))
    parents = _parents(model.root)
    count: Counter[str] = Counter()
    folders: dict[str, str] = {}
    for ref in model.meshes:
        colliders = outcomes[ref]["colliders"]
        if not colliders:
            continue
        k = count[ref.link]
        count[ref.link] += 1
        if ref.link not in folders:  # two links whose names clean alike get two folders
            name = mesh_folder(ref.link)
            while name in folders.values():
                name += "_"
            folders[ref.link] = name
        base = ref.element.get("name") or f"{ref.link}_convex_{k}"
        origin_element = ref.element.find("origin")
        origin = _transform(origin_element)
        new = []
        for i, c in enumerate(colliders):
            if c["kind"] == "hull":
                path = folder / "meshes" / folders[ref.link] / f"{ref.role}{k}_hull{i}.obj"
                files[path] = _obj(c, f"{ref.link} {ref.role} {k} hull {i}")
                element = ET.Element("collision", name=f"{base}_{i}")
                if origin_element is not None:
                    element.append(copy.deepcopy(origin_element))
                geometry = ET.SubElement(element, "geometry")
                ET.SubElement(geometry, "mesh", filename=_relative(path, folder))
                new.append(element)
                continue
            for j, (pose, shape) in enumerate(_urdf_primitives(c, origin)):
                element = ET.Element("collision", name=f"{base}_{i}" + (f"_{j}" if j else ""))
                rpy = trimesh.transformations.euler_from_matrix(pose, axes="sxyz")
                ET.SubElement(element, "origin", xyz=_numbers(pose[:3, 3]), rpy=_numbers(rpy))
                geometry = ET.SubElement(element, "geometry")
                geometry.append(ET.fromstring(shape))
                new.append(element)
        _replace(parents[ref.element], ref.element, new, keep=ref.role == "visual")
    text = ET.tostring(model.root, encoding="unicode")
    files[out] = ('<?xml version="1.0"?>\n' + text + "\n").encode()
    return files


def _mjcf(model: RobotModel, outcomes: dict[MeshRef, dict], out: Path) -> dict[Path, bytes]:
    import trimesh

    root, folder = model.root, out.parent
    compilers = root.findall("compiler")
    if not compilers:
        compilers = [ET.Element("compiler")]
        compilers[0].tail = "\n  "
        root.insert(0, compilers[0])
    for compiler in compilers:
        for key in ("assetdir", "meshdir", "texturedir"):
            compiler.attrib.pop(key, None)
    compilers[0].set("meshdir", _relative(model.meshdir, folder))
    compilers[0].set("texturedir", _relative(model.texturedir, folder))
    asset = root.find("asset")
    if asset is None:
        asset = ET.Element("asset")
        asset.tail = "\n  "
        root.insert(list(root).index(compilers[0]) + 1, asset)
    taken = {m.get("name") for m in root.iter("mesh") if m.get("name")}
    geoms = {g.get("name") for g in root.iter("geom") if g.get("name")}
    hull_names: dict[str, list[str]] = {}
    parents = _parents(root)
    for ref in model.meshes:
        colliders = outcomes[ref]["colliders"]
        if not colliders:
            continue
        if ref.mesh_name not in hull_names:  # a shared mesh asset: its hulls once
            names = []
            for i, c in enumerate(colliders):
                if c["kind"] != "hull":
                    names.append("")
                    continue
                name = f"{ref.mesh_name}_convex_{i}"
                while name in taken:
                    name += "_"
                taken.add(name)
                names.append(name)
                # scale 1: the corners are scaled already, and a <mesh> default may
                # scale every mesh that does not say otherwise
                mesh = ET.Element("mesh", name=name, scale="1 1 1",
                                  vertex=_numbers(c["vertices"]))
                _append(asset, mesh)
            hull_names[ref.mesh_name] = names
        keep = {k: v for k, v in ref.element.attrib.items()
                if k not in ("name", "mesh", "type", "mass", "density")}
        if ref.role == "visual":
            keep.update(contype="1", conaffinity="1", group=COLLISION_GROUP)
        label = ref.element.get("name") or ref.mesh_name
        new, frame = [], None
        for i, c in enumerate(colliders):
            if c["kind"] == "hull":
                new.append(ET.Element("geom", {**keep, "name": _geom_name(label, i, geoms),
                                               "type": "mesh",
                                               "mesh": hull_names[ref.mesh_name][i],
                                               "mass": "0"}))
                continue
            if frame is None:
                frame = ET.Element("frame", {k: v for k, v in ref.element.attrib.items()
                                             if k in POSE})
                new.append(frame)
            size = {"box": c["half_extents"], "sphere": [c["radius"]],
                    "capsule": [c["radius"], c["half_height"]],
                    "cylinder": [c["radius"], c["half_height"]]}[c["kind"]]
            matrix = np.eye(4)
            matrix[:3, :3] = c["rotation"]
            quat = trimesh.transformations.quaternion_from_matrix(matrix)  # w x y z
            ET.SubElement(frame, "geom", {**{k: v for k, v in keep.items() if k not in POSE},
                                          "name": _geom_name(label, i, geoms),
                                          "type": c["kind"], "size": _numbers(size),
                                          "pos": _numbers(c["centre"]), "quat": _numbers(quat),
                                          "mass": "0"})
        if ref.role == "collision":
            ref.element.set("contype", "0")
            ref.element.set("conaffinity", "0")
            ref.element.set("group", VISUAL_GROUP)
        _replace(parents[ref.element], ref.element, new, keep=True)
    return {out: (ET.tostring(root, encoding="unicode") + "\n").encode()}


def _geom_name(label: str, i: int, taken: set[str]) -> str:
    name = f"{label}_convex_{i}"
    while name in taken:
        name += "_"
    taken.add(name)
    return name


def plan_output(model: RobotModel, outcomes: dict[MeshRef, dict], out: Path
                ) -> dict[Path, bytes]:
    """Every file of the output robot and its bytes (nothing is written here); the
    robot file itself is the last key, so a writer that goes in order writes it last.

    `outcomes` maps each of ``model.meshes`` to its decomposition
    (:func:`~convexdecomp.robot.jobs.decompose_mesh`); one without colliders keeps its
    element. The model's tree is changed in place.
    """
    out = Path(out).resolve()
    return _urdf(model, outcomes, out) if model.kind == "urdf" else _mjcf(model, outcomes, out)
