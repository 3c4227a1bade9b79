"""Picture of a robot's colliders over its visual meshes, at the joint-zero pose (issue 39).

    convexdecomp robot ROBOT.urdf -o OUT/ROBOT.urdf
    python benchmarks/robot_picture.py OUT/ROBOT.urdf PICTURE.png [--size 400]
                                       [--azimuth 35] [--elevation 20]

Reads the URDF that ``convexdecomp robot`` wrote: each link placed by its joints' origins
with every joint at zero, its visual meshes in grey (left panel) and, in the right panel,
the same with each collider (a hull OBJ, or a box, cylinder or sphere) in its own colour
drawn half transparent over them. Rendered by benchmarks/hull_picture.py's flat-shaded
painter's algorithm (Pillow, no OpenGL); the colours are the 2D pictures' part colours.
"""

from __future__ import annotations

import argparse
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import trimesh
from PIL import Image

from convexdecomp.io.writers import part_colors
from convexdecomp.robot.jobs import load_scaled_mesh
from convexdecomp.robot.paths import resolve_reference

sys.path.insert(0, str(Path(__file__).resolve().parent))
from hull_picture import render, view_matrix  # noqa: E402

GREY = (190, 190, 190)
#: How much of a collider's colour covers the visual mesh behind it.
OPACITY = 0.6
MARGIN = 8


def origin(element) -> np.ndarray:
    """The 4x4 transform of an element's ``<origin xyz rpy>`` (URDF's fixed-axis
    roll, pitch, yaw); the identity without one."""
    found = element.find("origin") if element is not None else None
    if found is None:
        return np.eye(4)
    xyz = [float(v) for v in found.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in found.get("rpy", "0 0 0").split()]
    matrix = trimesh.transformations.euler_matrix(*rpy, axes="sxyz")
    matrix[:3, 3] = xyz
    return matrix


def link_poses(root) -> dict[str, np.ndarray]:
    """Each link's frame in the robot's, every joint at zero: the product of the joint
    origins from the root link down."""
    parent = {j.find("child").get("link"): (j.find("parent").get("link"), origin(j))
              for j in root.iter("joint") if j.find("child") is not None}
    poses: dict[str, np.ndarray] = {}

    def pose(link: str) -> np.ndarray:
        if link not in poses:
            above, joint = parent.get(link, (None, np.eye(4)))
            poses[link] = joint if above is None else pose(above) @ joint
        return poses[link]

    for link in root.iter("link"):
        pose(link.get("name"))
    return poses


def geometry(element, urdf: Path):
    """The trimesh of a ``<visual>`` or ``<collision>``, in its link's frame."""
    shape = element.find("geometry")[0]
    if shape.tag == "mesh":
        scale = [float(v) for v in shape.get("scale", "1 1 1").split()]
        path = resolve_reference(shape.get("filename"), urdf.parent, urdf)
        mesh = load_scaled_mesh(path, scale)
    elif shape.tag == "box":
        mesh = trimesh.creation.box([float(v) for v in shape.get("size").split()])
    elif shape.tag == "cylinder":
        mesh = trimesh.creation.cylinder(float(shape.get("radius")),
                                         float(shape.get("length")), sections=32)
    elif shape.tag == "sphere":
        mesh = trimesh.creation.icosphere(2, float(shape.get("radius")))
    else:
        raise ValueError(f"no picture for <{shape.tag}> geometry")
    return mesh.apply_transform(origin(element))


def robot_meshes(urdf: Path) -> tuple[list, list]:
    """(visual meshes, collider meshes) of a URDF, placed at the joint-zero pose."""
    root = ET.parse(urdf).getroot()
    poses = link_poses(root)
    found: dict[str, list] = {"visual": [], "collision": []}
    for link in root.iter("link"):
        for role, meshes in found.items():
            for element in link.findall(role):
                meshes.append(geometry(element, urdf).apply_transform(poses[link.get("name")]))
    return found["visual"], found["collision"]


def picture(visuals: list, colliders: list, size: int, azimuth: float,
            elevation: float) -> Image.Image:
    """Two panels: the visual meshes; the colliders over them."""
    view = view_matrix(azimuth, elevation)
    points = np.concatenate([m.vertices for m in visuals + colliders]) @ view.T
    box = (points.min(axis=0), points.max(axis=0))
    left = render(visuals, [GREY] * len(visuals), size, view, box)
    colours = [tuple(int(c[k:k + 2], 16) for k in (1, 3, 5))
               for c in part_colors(len(colliders))]
    hulls = render(colliders, colours, size, view, box)
    covered = (np.asarray(hulls) != 255).any(axis=2)[..., None]
    over = np.where(covered, (1 - OPACITY) * np.asarray(left) + OPACITY * np.asarray(hulls),
                    np.asarray(left))
    # Both panels cut to the columns and rows anything is drawn in (a tall robot leaves
    # wide white margins in a square panel), with a margin.
    drawn = np.nonzero(covered[..., 0] | (np.asarray(left) != 255).any(axis=2))
    low = np.maximum(np.min(drawn, axis=1) - MARGIN, 0)
    high = np.minimum(np.max(drawn, axis=1) + MARGIN + 1, size)
    crop = (low[1], low[0], high[1], high[0])
    width, height = high[1] - low[1], high[0] - low[0]
    both = Image.new("RGB", (2 * width, height), "white")
    both.paste(left.crop(crop), (0, 0))
    both.paste(Image.fromarray(over.astype(np.uint8)).crop(crop), (width, 0))
    return both


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("urdf", type=Path, help="a URDF written by convexdecomp robot")
    parser.add_argument("out", type=Path)
    parser.add_argument("--size", type=int, default=400, help="pixels of a panel's side")
    parser.add_argument("--azimuth", type=float, default=35.0)
    parser.add_argument("--elevation", type=float, default=20.0)
    args = parser.parse_args(argv)
    visuals, colliders = robot_meshes(args.urdf)
    image = picture(visuals, colliders, args.size, args.azimuth, args.elevation)
    image.save(args.out, optimize=True)
    print(f"{args.out}: {len(visuals)} visual meshes, {len(colliders)} colliders")


if __name__ == "__main__":
    main()
