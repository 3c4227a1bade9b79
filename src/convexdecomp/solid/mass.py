"""Mass properties of the solid itself, for the simulator exports.

Overlapping hulls count their shared volume twice, and primitives are not the solid
either: URDF, MJCF and glTF bodies get the mass, centre of mass and inertia of the
watertight input mesh (trimesh's exact integrals over its triangles), and only for an
open mesh those of the union of hulls.
"""

from __future__ import annotations

import numpy as np

__all__ = ["mesh_mass_properties", "body_mass", "urdf_inertial", "mjcf_inertial"]


def mesh_mass_properties(mesh) -> dict | None:
    """Volume, centre of mass and inertia tensor at unit density (about the centre of
    mass, mesh axes) of a watertight mesh; None when it encloses no volume.

    Examples
    --------
    >>> import trimesh
    >>> m = mesh_mass_properties(trimesh.creation.box((2.0, 1.0, 1.0)))
    >>> round(float(m["volume"]), 6), [round(float(v), 6) for v in np.diag(m["inertia"])]
    (2.0, [0.333333, 0.833333, 0.833333])
    """
    if not len(mesh.faces):
        return None
    volume = float(mesh.volume)
    if not np.isfinite(volume) or abs(volume) <= 0:
        return None
    if volume < 0:  # wound inwards: the same solid
        mesh = mesh.copy()
        mesh.invert()
    props = mesh.mass_properties
    return {"source": "mesh", "volume": float(props["volume"]),
            "center_mass": np.asarray(props["center_mass"], float).tolist(),
            "inertia": np.asarray(props["inertia"], float).tolist()}


def body_mass(result, density: float) -> tuple[float, np.ndarray, np.ndarray, str]:
    """Mass, centre of mass and inertia (about it) of `result`'s body at `density`,
    and where they come from: the mesh's solid when the result has its mass
    properties, otherwise the union of hulls."""
    props = result.metadata.get("mass_properties")
    if props is not None:
        return (density * props["volume"], np.asarray(props["center_mass"], float),
                density * np.asarray(props["inertia"], float), "the mesh's solid")
    import trimesh

    union = trimesh.util.concatenate([h for h in result.hulls if len(h.faces)])
    union.density = density
    return (float(union.mass), np.asarray(union.center_mass),
            np.asarray(union.moment_inertia), "the hulls' volume")


def urdf_inertial(mass: float, com: np.ndarray, inertia: np.ndarray) -> str:
    """A URDF ``<inertial>`` element (indented for a link)."""
    x, y, z = np.asarray(com, float).tolist()
    i = np.asarray(inertia, float)
    return f"""    <inertial>
      <origin xyz="{x:.17g} {y:.17g} {z:.17g}"/>
      <mass value="{mass:.9g}"/>
      <inertia ixx="{i[0, 0]:.9g}" ixy="{i[0, 1]:.9g}" ixz="{i[0, 2]:.9g}"
               iyy="{i[1, 1]:.9g}" iyz="{i[1, 2]:.9g}" izz="{i[2, 2]:.9g}"/>
    </inertial>"""


def mjcf_inertial(mass: float, com: np.ndarray, inertia: np.ndarray) -> str:
    """An MJCF ``<inertial>`` element: with it MuJoCo takes the body's mass from here,
    not from its geoms (``inertiafromgeom="auto"``, the default)."""
    x, y, z = np.asarray(com, float).tolist()
    i = np.asarray(inertia, float)
    full = " ".join(f"{v:.9g}" for v in (i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2],
                                         i[1, 2]))
    return (f'      <inertial pos="{x:.17g} {y:.17g} {z:.17g}" mass="{mass:.9g}" '
            f'fullinertia="{full}"/>')
