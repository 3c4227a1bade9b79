"""Mass properties of the solid itself, for the simulator exports.

Overlapping hulls count their shared volume twice, and primitives are not the solid
either: URDF, MJCF and glTF bodies get the mass, centre of mass and inertia of the
watertight input mesh (trimesh's exact integrals over its triangles), and only for an
open mesh those of the union of hulls.
"""

from __future__ import annotations

import numpy as np

__all__ = ["mesh_mass_properties", "body_mass", "urdf_inertial", "mjcf_inertial"]


# Triangles per block of the integrals: a 3.3M-triangle mesh in one call to trimesh
# holds about 1.2 GB of temporaries; in blocks the sums are the same to rounding.
MASS_BLOCK = 262144


def mesh_mass_properties(mesh) -> dict | None:
    """Volume, centre of mass and inertia tensor at unit density (about the centre of
    mass, mesh axes) of a watertight mesh; None when it encloses no volume.

    The integrals are trimesh's (`trimesh.triangles.mass_properties`), summed over
    blocks of triangles about the mesh's box centre (so that memory stays bounded and a
    mesh far from the origin keeps its digits); the first moments are the tetrahedra's
    from that centre.

    Examples
    --------
    >>> import trimesh
    >>> m = mesh_mass_properties(trimesh.creation.box((2.0, 1.0, 1.0)))
    >>> round(float(m["volume"]), 6), [round(float(v), 6) for v in np.diag(m["inertia"])]
    (2.0, [0.333333, 0.833333, 0.833333])
    """
    from trimesh.triangles import mass_properties

    vertices = np.asarray(mesh.vertices, dtype=float)
    faces = np.asarray(mesh.faces)
    if not len(faces):
        return None
    offset = 0.5 * (vertices.min(axis=0) + vertices.max(axis=0))
    volume, moment, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
    for start in range(0, len(faces), MASS_BLOCK):
        tri = vertices[faces[start:start + MASS_BLOCK]] - offset
        block = mass_properties(tri, center_mass=np.zeros(3))  # inertia about offset
        volume += float(block.volume)
        inertia += block.inertia
        signed = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])) / 6.0
        moment += signed @ tri.sum(axis=1) / 4.0
    if not np.isfinite(volume) or abs(volume) <= 0:
        return None
    if volume < 0:  # wound inwards: the same solid, every integral's sign turned
        volume, moment, inertia = -volume, -moment, -inertia
    centre = moment / volume
    # Parallel axes: from the box centre to the centre of mass.
    inertia = inertia - volume * (centre @ centre * np.eye(3) - np.outer(centre, centre))
    return {"source": "mesh", "volume": volume,
            "center_mass": (centre + offset).tolist(), "inertia": inertia.tolist()}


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
