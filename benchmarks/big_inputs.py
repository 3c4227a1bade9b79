"""Big and broken inputs: wall time, peak memory and outcome of the command line on each.

Every case runs ``convexdecomp decompose`` in its own process (so that its peak resident
memory is its own), on inputs written to a temporary folder:

- broken: a GeoJSON polygon with a NaN coordinate, a mesh with a NaN vertex, a
  20000 x 12000 image (its header: refused before decoding);
- big: a smooth star with 200,000 vertices, a 300^3 all-true grid, 1,000,000 points in a
  ball, a 6000 x 6000 disk with a notch, and (with ``--mesh``) a mesh subdivided
  to about 3.3 million triangles at ``--epsilon-coacd 0.05``.

    python benchmarks/big_inputs.py [--mesh meshes:vhacd/teddy.obj]
                                    [--only NAME ...] [--keep DIR]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from convexdecomp.data import resolve

#: Run inside each child: the command line, then its own peak memory on the last line.
CHILD = """
import json, sys
from convexdecomp.cli import main
from convexdecomp.memory import peak_memory_mb
code = main(sys.argv[1:])
print(json.dumps({"code": code, "peak_mb": peak_memory_mb()}))
"""

#: name -> (file, extra options, target seconds, target peak MB)
TARGETS = {
    "nan-polygon": ("nan.geojson", [], 1.0, None),
    "nan-mesh": ("nan.obj", [], 1.0, None),
    "huge-image": ("huge.png", [], 1.0, None),
    "star-200k": ("star.geojson", [], 2.0, 1000),
    "grid-300^3": ("cube.npy", [], 5.0, 2000),
    "ball-1M-points": ("ball.npy", [], 5.0, 2000),
    "disk-6000^2": ("disk.png", [], None, None),
    "mesh-3M": ("mesh3m.ply", ["--epsilon-coacd", "0.05"], 20.0, 2000),
}


def write_inputs(folder: Path, mesh: Path | None, only) -> None:
    """The inputs of the table (the slow-to-make ones only when asked for)."""
    from PIL import Image

    def wanted(name):
        return not only or any(o in name for o in only)

    ring = [[0, 0], [1, 0], [float("nan"), 1], [0, 1], [0, 0]]
    (folder / "nan.geojson").write_text(json.dumps({"type": "Polygon", "coordinates": [ring]}))
    (folder / "nan.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 0 1\n"
                                    "f 1 2 3\nf 1 2 4\nf 2 3 4\nf 1 3 4\n")
    if wanted("huge-image"):
        image = np.zeros((12000, 20000), np.uint8)
        image[3000:9000, 5000:15000] = 255
        Image.fromarray(image).save(folder / "huge.png")
    if wanted("star-200k"):
        t = np.linspace(0, 2 * np.pi, 200_000, endpoint=False)
        r = 1 + 0.3 * np.cos(5 * t)
        ring = np.column_stack([r * np.cos(t), r * np.sin(t)])
        (folder / "star.geojson").write_text(json.dumps(
            {"type": "Polygon", "coordinates": [ring.tolist() + [ring[0].tolist()]]}))
    if wanted("grid-300^3"):
        np.save(folder / "cube.npy", np.ones((300, 300, 300), bool))
    if wanted("ball-1M-points"):
        rng = np.random.default_rng(0)
        points = rng.normal(size=(1_000_000, 3))
        points *= rng.random((len(points), 1)) ** (1 / 3) / np.linalg.norm(
            points, axis=1)[:, None]
        np.save(folder / "ball.npy", points)
    if wanted("disk-6000^2"):
        yy, xx = np.mgrid[:6000, :6000]
        disk = (yy - 3000) ** 2 + (xx - 3000) ** 2 < 2900**2
        disk[2900:3100, 3000:] = False
        Image.fromarray((disk * 255).astype(np.uint8)).save(folder / "disk.png")
    if mesh is not None and wanted("mesh-3M"):
        import trimesh

        loaded = trimesh.load(mesh, force="mesh")
        vertices, faces = loaded.vertices, loaded.faces
        while len(faces) < 3_000_000:
            vertices, faces = trimesh.remesh.subdivide(vertices, faces)
        trimesh.Trimesh(vertices, faces, process=False).export(folder / "mesh3m.ply")


def run_case(folder: Path, name: str) -> dict:
    file, options, target_s, target_mb = TARGETS[name]
    out = folder / f"{name}.json"
    command = [sys.executable, "-c", CHILD, "decompose", str(folder / file), "-o", str(out),
               "--force", *options]
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, timeout=600)
    wall = time.perf_counter() - start
    lines = done.stdout.strip().splitlines()
    child = json.loads(lines[-1]) if lines and lines[-1].startswith("{") else {}
    err = done.stderr.strip().splitlines()
    if child.get("code") == 0:
        outcome = lines[-2] if len(lines) > 1 else ""
        outcome = outcome.split(": ", 1)[-1].split(", cut")[0].split(", max concavity")[0]
    else:
        outcome = err[-1].replace("convexdecomp: error: ", "error: ") if err else "crashed"
    ok = (target_s is None or wall <= target_s) and (
        target_mb is None or child.get("peak_mb", 0) <= target_mb)
    return {"case": name, "code": child.get("code", done.returncode), "wall_s": wall,
            "peak_mb": child.get("peak_mb", float("nan")), "outcome": outcome,
            "traceback": "Traceback" in done.stderr, "target_s": target_s,
            "target_mb": target_mb, "meets": ok}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mesh", default=None,
                        help="a mesh to subdivide to ~3M triangles: a file, or a name such "
                        "as meshes:vhacd/teddy.obj (fetched by convexdecomp.data)")
    parser.add_argument("--only", nargs="*", default=None, help="cases whose name has these")
    parser.add_argument("--keep", type=Path, default=None, help="write the inputs here")
    args = parser.parse_args()
    names = [n for n in TARGETS if (not args.only or any(o in n for o in args.only))
             and (n != "mesh-3M" or args.mesh is not None)]
    with tempfile.TemporaryDirectory() as scratch:
        folder = args.keep or Path(scratch)
        folder.mkdir(parents=True, exist_ok=True)
        mesh = Path(resolve(args.mesh)) if args.mesh else None
        write_inputs(folder, mesh, args.only)
        print(f"{'case':<16}{'exit':>5}{'wall s':>8}{'peak MB':>9}{'target':>16}  outcome")
        for name in names:
            row = run_case(folder, name)
            target = (f"{row['target_s']:g} s" if row["target_s"] else "-") + (
                f", {row['target_mb']:g} MB" if row["target_mb"] else "")
            flag = "" if row["meets"] else "  (missed)"
            trace = "  TRACEBACK" if row["traceback"] else ""
            print(f"{name:<16}{row['code']:>5}{row['wall_s']:>8.2f}{row['peak_mb']:>9.0f}"
                  f"{target:>16}  {row['outcome'][:90]}{flag}{trace}", flush=True)


if __name__ == "__main__":
    main()
