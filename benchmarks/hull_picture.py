"""Picture of a mesh beside its convex hulls (one colour per hull), for the README.

    python benchmarks/hull_picture.py MESH OUT.png [--epsilon-coacd 0.05] [--tool ours]

A flat-shaded painter's-algorithm render with Pillow (no OpenGL on a headless machine):
triangles sorted far to near, each filled with its colour dimmed by the angle to the light.
"""

from __future__ import annotations

import argparse

import numpy as np
from PIL import Image, ImageDraw

from convexdecomp.data import resolve
from convexdecomp.solid import decompose_solid
from convexdecomp.solid.voxels import load_mesh

PALETTE = np.array([(230, 159, 0), (86, 180, 233), (0, 158, 115), (240, 228, 66),
                    (0, 114, 178), (213, 94, 0), (204, 121, 167), (153, 153, 153)])


def view_matrix(azimuth: float = 35.0, elevation: float = 25.0) -> np.ndarray:
    a, e = np.radians(azimuth), np.radians(elevation)
    turn = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    tilt = np.array([[1, 0, 0], [0, np.cos(e), -np.sin(e)], [0, np.sin(e), np.cos(e)]])
    return tilt @ turn


def render(meshes, colours, size: int, view: np.ndarray, box) -> Image.Image:
    """Draw triangle meshes (x right, z up after `view`) into a size x size image."""
    image = Image.new("RGB", (size, size), "white")
    draw = ImageDraw.Draw(image)
    light = np.array([0.3, -0.5, 0.8])
    light /= np.linalg.norm(light)
    low, high = box
    scale = 0.9 * size / np.max(high - low)
    centre = (low + high) / 2
    triangles, shades = [], []
    for mesh, colour in zip(meshes, colours, strict=True):
        t = mesh.triangles @ view.T
        normals = mesh.face_normals @ view.T
        lit = 0.35 + 0.65 * np.clip(np.abs(normals @ light), 0, 1)
        triangles.append(t)
        shades.append(np.asarray(colour)[None] * lit[:, None])
    triangles, shades = np.concatenate(triangles), np.concatenate(shades)
    order = np.argsort(triangles[:, :, 1].mean(axis=1))[::-1]  # far (large y) first
    for k in order:
        xy = [(size / 2 + scale * (x - centre[0]), size / 2 - scale * (z - centre[2]))
              for x, _, z in triangles[k]]
        draw.polygon(xy, fill=tuple(int(c) for c in shades[k]))
    return image


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mesh")
    parser.add_argument("out")
    parser.add_argument("--epsilon-coacd", type=float, default=0.05)
    parser.add_argument("--size", type=int, default=420)
    args = parser.parse_args(argv)
    mesh = load_mesh(resolve(args.mesh))  # a file or a name, e.g. meshes:vhacd/teddy.obj
    result = decompose_solid(mesh, epsilon_coacd=args.epsilon_coacd)
    view = view_matrix()
    points = np.concatenate([mesh.vertices] + [h.vertices for h in result.hulls]) @ view.T
    box = (points.min(axis=0), points.max(axis=0))
    left = render([mesh], [(200, 200, 200)], args.size, view, box)
    right = render(list(result.hulls), [PALETTE[i % len(PALETTE)]
                                        for i in range(len(result.hulls))], args.size, view, box)
    picture = Image.new("RGB", (2 * args.size, args.size), "white")
    picture.paste(left, (0, 0))
    picture.paste(right, (args.size, 0))
    picture.save(args.out)
    print(f"{args.out}: {result.n_parts} hulls, {result.seconds:.1f} s")


if __name__ == "__main__":
    main()
