"""URDF and MJCF bodies whose collision geometry is the result's colliders: primitives
as the formats' own shapes, hulls as mesh files (URDF) or their corners inline (MJCF).

URDF has boxes, spheres and cylinders but no capsule: a capsule is written as its exact
union, a cylinder and a sphere at each end. MJCF has all four (capsules and cylinders
along the geom's local z, as here). Mass and inertia are the solid's
(:func:`~convexdecomp.solid.mass.body_mass`).
"""

from __future__ import annotations

import numpy as np

from .mass import body_mass, mjcf_inertial, urdf_inertial
from .text import fixed

__all__ = ["collider_urdf", "collider_mjcf", "mjcf_text", "collider_decimals"]

#: Collider files (``colliders="auto"`` / ``"primitives"``) round coordinates to a step
#: of at most epsilon / COLLIDER_ROUNDING: a vertex moves by under 0.9 of that step
#: (half a step on each axis): under a thousandth of epsilon, 1/190 of the half cell
#: the bound keeps in hand (hulls and primitives are held to epsilon less half a cell).
COLLIDER_ROUNDING = 1000.0


def collider_decimals(result) -> int:
    """Decimal places of a collider file's coordinates: the fewest whose step is at
    most epsilon / COLLIDER_ROUNDING (5 for a mesh 2 long at CoACD's 0.05).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> collider_decimals(SimpleNamespace(epsilon_abs=0.05))
    5
    """
    step = float(result.epsilon_abs) / COLLIDER_ROUNDING
    return int(np.clip(np.ceil(-np.log10(step)), 0, 17))


def _numbers(values, decimals: int | None = None) -> str:
    """Lengths with `decimals` places (collider_decimals); angles and quaternions
    (no `decimals`) with 9 significant digits (1e-9 rad: far below any rounding of a
    length)."""
    if decimals is None:
        return " ".join(f"{float(v):.9g}" for v in np.ravel(values))
    return " ".join(fixed(np.ravel(values), decimals))


def _rpy(rotation: np.ndarray) -> np.ndarray:
    """URDF's roll, pitch, yaw (fixed axes x, y, z) of a rotation matrix."""
    import trimesh

    matrix = np.eye(4)
    matrix[:3, :3] = rotation
    return np.asarray(trimesh.transformations.euler_from_matrix(matrix, "sxyz"))


def _urdf_collisions(c, k: int, folder: str, d: int) -> list[str]:
    if not c.is_primitive:
        p = c.parts[0]
        return [f'    <collision name="hull_{p}"><geometry><mesh filename="{folder}/hull_{p}'
                '.obj"/></geometry></collision>']
    origin = f'<origin xyz="{_numbers(c.centre, d)}" rpy="{_numbers(_rpy(c.rotation))}"/>'
    if c.kind == "box":
        shape = f'<box size="{_numbers(2 * np.asarray(c.half_extents), d)}"/>'
    elif c.kind == "sphere":
        shape = f'<sphere radius="{_numbers(c.radius, d)}"/>'
    else:
        shape = (f'<cylinder radius="{_numbers(c.radius, d)}" '
                 f'length="{_numbers(2 * c.half_height, d)}"/>')
    out = [f'    <collision name="{c.kind}_{k}">{origin}<geometry>{shape}</geometry>'
           "</collision>"]
    if c.kind == "capsule":
        for side, sign in (("top", 1), ("bottom", -1)):
            end = c.centre + sign * c.half_height * c.rotation[:, 2]
            out.append(f'    <collision name="capsule_{k}_{side}"><origin xyz="'
                       f'{_numbers(end, d)}"/><geometry><sphere radius="'
                       f'{_numbers(c.radius, d)}"/>'
                       "</geometry></collision>")
    return out


def collider_urdf(result, name: str, folder: str, with_visual: bool,
                  density: float) -> str:
    """URDF text: one link, one ``collision`` per collider (a capsule: three).

    Examples
    --------
    >>> import trimesh
    >>> from convexdecomp.solid import decompose_solid
    >>> result = decompose_solid(trimesh.creation.box((1.0, 0.5, 0.2)), colliders="auto")
    >>> text = collider_urdf(result, "block", "block_meshes", False, 1000.0)
    >>> '<box size="1 0.5 0.2' in text
    True
    """
    mass, com, inertia, source = body_mass(result, density)
    d = collider_decimals(result)
    collisions = [line for k, c in enumerate(result.colliders)
                  for line in _urdf_collisions(c, k, folder, d)]
    visual = (f'    <visual><geometry><mesh filename="{folder}/visual.obj"/></geometry>'
              "</visual>\n" if with_visual else "")
    kinds = _kinds(result)
    newline = "\n"
    return f"""<?xml version="1.0"?>
<!-- convexdecomp: {len(result.colliders)} colliders ({kinds}), epsilon
     {result.epsilon:.4g} R. A capsule is a cylinder and two spheres (URDF has no capsule).
     Units: the input's, read as metres; frame: the input mesh's. Mass from {source} at
     {density:g} kg/m^3. -->
<robot name="{name}">
  <link name="{name}">
{urdf_inertial(mass, com, inertia)}
{visual}{newline.join(collisions)}
  </link>
</robot>
"""


def _kinds(result) -> str:
    names = [c.kind for c in result.colliders]
    return ", ".join(f"{names.count(k)} {k}" for k in dict.fromkeys(names))


def collider_mjcf(result, name: str, folder: str, with_visual: bool,
                  density: float) -> str:
    """MJCF text: a free body with one ``geom`` per collider (group 3, colliding; a
    hull as an inline mesh of its corners), the input mesh as a visual-only geom, and
    the solid's inertia.

    Examples
    --------
    >>> import trimesh
    >>> from convexdecomp.solid import decompose_solid
    >>> rod = trimesh.creation.cylinder(radius=0.1, height=1.0, sections=64)
    >>> result = decompose_solid(rod, colliders="auto")
    >>> 'type="cylinder"' in collider_mjcf(result, "rod", "rod_meshes", False, 1000.0)
    True
    """
    mass, com, inertia, source = body_mass(result, density)
    assets, geoms = [], [mjcf_inertial(mass, com, inertia)]
    common = 'contype="1" conaffinity="1" group="3"'
    d = collider_decimals(result)
    for k, c in enumerate(result.colliders):
        if not c.is_primitive:
            # The hull's corners inline, no faces: MuJoCo takes the convex hull of a
            # mesh's vertices anyway (and makes the faces itself when none are given).
            p = c.parts[0]
            vertices = np.asarray(result.hulls[p].vertices, dtype=float).ravel()
            # A hull standing on a face the body rests on keeps every digit (`exact`).
            corners = " ".join(np.char.mod("%.17g", vertices).tolist() if c.exact
                               else fixed(vertices, d))
            assets.append(f'    <mesh name="hull_{p}" vertex="{corners}"/>')
            geoms.append(f'      <geom name="hull_{p}" type="mesh" mesh="hull_{p}" {common}/>')
            continue
        size = {"box": np.asarray(c.half_extents), "sphere": [c.radius],
                "capsule": [c.radius, c.half_height],
                "cylinder": [c.radius, c.half_height]}[c.kind]
        geoms.append(f'      <geom name="{c.kind}_{k}" type="{c.kind}" size="{_numbers(size, d)}" '
                     f'pos="{_numbers(c.centre, d)}" quat="{_numbers(c.quaternion())}" {common}/>')
    if with_visual:
        assets.append(f'    <mesh name="visual" file="{folder}/visual.obj"/>')
        geoms.append('      <geom name="visual" type="mesh" mesh="visual" contype="0" '
                     'conaffinity="0" group="1" mass="0"/>')
    comment = (f"{len(result.colliders)} colliders ({_kinds(result)}; group 3,\n     collide), "
               "the input mesh as visual only (group 1). Units: the input's, read as\n     "
               f"metres; frame: the input mesh's. Mass from {source} at {density:g} kg/m^3.")
    return mjcf_text(comment, name, assets, geoms)


def mjcf_text(comment: str, name: str, assets: list[str], geoms: list[str]) -> str:
    """An MJCF document: one free body of `geoms`, with the mesh `assets` they use."""
    newline = "\n"
    asset = f"  <asset>\n{newline.join(assets)}\n  </asset>\n" if assets else ""
    return f"""<!-- convexdecomp: {comment} -->
<mujoco model="{name}">
  <compiler angle="radian" boundmass="1e-6" boundinertia="1e-9"/>
{asset}  <worldbody>
    <body name="{name}">
      <freejoint/>
{newline.join(geoms)}
    </body>
  </worldbody>
</mujoco>
"""
