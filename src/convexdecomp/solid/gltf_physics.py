"""GLB with the OMI physics extensions: the visual mesh and its colliders in one file.

Godot imports a body from ``OMI_physics_body`` (a node's motion: mass, centre of mass,
inertia) and its colliders from ``OMI_physics_shape`` (shapes of type box, sphere,
capsule, cylinder and convex, each referenced by a child node's ``collider``). The
shapes' round axis is the node's local +Y (glTF's up), so a capsule's or cylinder's
node turns local Y onto the collider's axis. A hull's convex shape refers to its mesh in
``meshes``; its node carries the collider, not the mesh, so the hulls are not drawn.
"""

from __future__ import annotations

import json
import struct

import numpy as np

from .mass import body_mass

__all__ = ["physics_glb", "glb_json"]

_JSON, _BIN = 0x4E4F534A, 0x004E4942


def glb_json(data: bytes) -> dict:
    """The JSON chunk of a GLB file.

    Examples
    --------
    >>> import trimesh
    >>> data = trimesh.Scene([trimesh.creation.box()]).export(file_type="glb")
    >>> glb_json(data)["asset"]["version"]
    '2.0'
    """
    length, kind = struct.unpack_from("<II", data, 12)
    if data[:4] != b"glTF" or kind != _JSON:
        raise ValueError("not a GLB file (no glTF header and JSON chunk)")
    return json.loads(data[20:20 + length])


def _pack(document: dict, rest: bytes) -> bytes:
    """A GLB of `document` and the chunks after the JSON one (`rest`, as they were)."""
    text = json.dumps(document, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), _JSON) + text + rest
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def _quaternion_xyzw(rotation: np.ndarray) -> list[float]:
    import trimesh

    matrix = np.eye(4)
    matrix[:3, :3] = rotation
    w, x, y, z = trimesh.transformations.quaternion_from_matrix(matrix)
    return [float(x), float(y), float(z), float(w)]


def _shape(collider, mesh_index: int | None) -> dict:
    if collider.kind == "hull":
        return {"type": "convex", "convex": {"mesh": int(mesh_index)}}
    if collider.kind == "box":
        return {"type": "box", "box": {"size": (2 * np.asarray(collider.half_extents,
                                                                float)).tolist()}}
    if collider.kind == "sphere":
        return {"type": "sphere", "sphere": {"radius": float(collider.radius)}}
    r = float(collider.radius)
    # OMI: a capsule's height is between its hemispheres' centres, a cylinder's whole.
    return {"type": collider.kind, collider.kind: {
        "height": float(2 * collider.half_height), "radiusBottom": r, "radiusTop": r}}


def physics_glb(result, visual=None, density: float = 1000.0, name: str = "body") -> bytes:
    """GLB bytes: a dynamic body node (the solid's mass and inertia at `density`) whose
    children are the visual mesh (when given) and one collider node per collider.

    Examples
    --------
    >>> import trimesh
    >>> from convexdecomp.solid import decompose_solid
    >>> box = trimesh.creation.box((1.0, 0.5, 0.2))
    >>> document = glb_json(physics_glb(decompose_solid(box, colliders="auto"), box))
    >>> [s["type"] for s in document["extensions"]["OMI_physics_shape"]["shapes"]]
    ['box']
    """
    import trimesh

    scene = trimesh.Scene()
    if visual is not None:
        scene.add_geometry(visual, geom_name="visual", node_name="visual")
    hull_parts = [c.parts[0] for c in result.colliders if not c.is_primitive]
    for p in hull_parts:
        scene.add_geometry(result.hulls[p], geom_name=f"hull_{p}", node_name=f"hull_{p}")
    if not scene.geometry:  # trimesh writes no GLB of an empty scene
        data = _empty_glb()
    else:
        data = scene.export(file_type="glb")
    document = glb_json(data)
    rest = data[20 + struct.unpack_from("<I", data, 12)[0]:]
    nodes = document.setdefault("nodes", [])
    by_name = {node.get("name"): i for i, node in enumerate(nodes)}
    children = list(document.get("scenes", [{}])[document.get("scene", 0)].get("nodes", []))
    shapes = []
    for k, c in enumerate(result.colliders):
        collider = {"OMI_physics_body": {"collider": {"shape": len(shapes)}}}
        if c.is_primitive:
            rotation = c.rotation
            if c.kind in ("capsule", "cylinder"):  # local Y onto the axis (local z)
                rotation = rotation[:, [1, 2, 0]]
            shapes.append(_shape(c, None))
            children.append(len(nodes))
            nodes.append({"name": f"{c.kind}_{k}",
                          "translation": np.asarray(c.centre, float).tolist(),
                          "rotation": _quaternion_xyzw(rotation), "extensions": collider})
        else:
            node = nodes[by_name[f"hull_{c.parts[0]}"]]
            shapes.append(_shape(c, node.pop("mesh")))
            node["extensions"] = collider
    mass, com, inertia, _ = body_mass(result, density)
    moments, axes = np.linalg.eigh(inertia)
    if np.linalg.det(axes) < 0:
        axes[:, 2] *= -1
    nodes.append({"name": name, "children": children, "extensions": {"OMI_physics_body": {
        "motion": {"type": "dynamic", "mass": float(mass),
                   "centerOfMass": np.asarray(com, float).tolist(),
                   "inertiaDiagonal": np.maximum(moments, 0).tolist(),
                   "inertiaOrientation": _quaternion_xyzw(axes)}}}})
    document["scenes"] = [{"nodes": [len(nodes) - 1]}]
    document["scene"] = 0
    used = document.setdefault("extensionsUsed", [])
    used += [e for e in ("OMI_physics_body", "OMI_physics_shape") if e not in used]
    document.setdefault("extensions", {})["OMI_physics_shape"] = {"shapes": shapes}
    return _pack(document, rest)


def _empty_glb() -> bytes:
    return _pack({"asset": {"version": "2.0", "generator": "convexdecomp"}}, b"")
