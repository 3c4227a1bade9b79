"""Big and broken inputs: wall time, peak memory and outcome of the command line on each.

Every case runs ``convexdecomp decompose`` in its own process (so that its peak resident
memory is its own), on inputs written to a temporary folder:

- broken: a GeoJSON polygon with a NaN coordinate, a mesh with a NaN vertex, a
  20000 x 12000 image (its header: refused before decoding);
- big: a smooth star with 200,000 vertices, an 11-fold star with 250,000 (written as
  JSON, GeoJSON and SVG), a 300^3 all-true grid, 1,000,000 points in a ball, a 6000 x 6000
  disk with a notch, and (with ``--mesh``) a mesh subdivided to about 3.3 million
  triangles at ``--epsilon-coacd 0.05``.

For the 2D cases a second line splits the wall time into reading (``load_shape``: the
file parsed and checked), the decomposition (the rest of ``decompose``), writing (the
``-o`` output) and the rest (the interpreter's start-up, imports, exit). ``--runs N``
runs each case N times and reports the medians.

    python benchmarks/big_inputs.py [--mesh meshes:vhacd/teddy.obj]
                                    [--only NAME ...] [--keep DIR] [--runs N] [--src DIR]

``--src DIR`` imports convexdecomp from DIR instead of the installed package, to compare
with another revision (``git archive COMMIT src | tar -x -C /tmp/old``, the compiled
``_core`` module copied into ``/tmp/old/src/convexdecomp/``, then ``--src /tmp/old/src``);
the children then run with ``python -S`` and DIR ahead of this interpreter's
site-packages, as in ``benchmarks/startup.py``.
"""

from __future__ import annotations

import argparse
import json
import os
import site
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from convexdecomp.data import resolve

#: Run inside each child: the command line, then its own peak memory and the seconds of
#: its 2D stages (reading, the whole decompose, writing) on the last line.
CHILD = """
import json, sys, time
import convexdecomp.api, convexdecomp.cli, convexdecomp.planar.api
from convexdecomp.memory import peak_memory_mb
seconds = {"read": 0.0, "decompose": 0.0, "write": 0.0}
def timed(stage, function):
    def run(*args, **kwargs):
        start = time.perf_counter()
        try:
            return function(*args, **kwargs)
        finally:
            seconds[stage] += time.perf_counter() - start
    return run
for module, name, stage in ((convexdecomp.planar.api, "load_shape", "read"),
                            (convexdecomp.api, "decompose", "decompose"),
                            (convexdecomp.cli, "write_output", "write")):
    setattr(module, name, timed(stage, getattr(module, name)))
code = convexdecomp.cli.main(sys.argv[1:])
print(json.dumps({"code": code, "peak_mb": peak_memory_mb(), "seconds": seconds}))
"""

#: name -> (file, extra options, target seconds, target peak MB[, output suffix])
TARGETS = {
    "nan-polygon": ("nan.geojson", [], 1.0, None),
    "nan-mesh": ("nan.obj", [], 1.0, None),
    "huge-image": ("huge.png", [], 1.0, None),
    "star-200k": ("star.geojson", [], 2.0, 1000),
    "star11-250k": ("star11.geojson", [], 2.0, 1000),
    "star11-250k.geojson": ("star11.geojson", [], 2.0, 1000, ".geojson"),
    "star11-250k.svg": ("star11.geojson", [], 2.0, 1000, ".svg"),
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
    for name, file, vertices, lobes in (("star-200k", "star.geojson", 200_000, 5),
                                        ("star11-250k", "star11.geojson", 250_000, 11)):
        if wanted(name):
            t = np.linspace(0, 2 * np.pi, vertices, endpoint=False)
            r = 1 + 0.3 * np.cos(lobes * t)
            ring = np.column_stack([r * np.cos(t), r * np.sin(t)])
            (folder / file).write_text(json.dumps(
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


def run_case(folder: Path, name: str, src: str | None = None) -> dict:
    file, options, target_s, target_mb, *suffix = TARGETS[name]
    out = folder / f"{name.split('.')[0]}.out{suffix[0] if suffix else '.json'}"
    flags, env = [], None
    if src is not None:
        flags = ["-S"]
        env = {**os.environ, "PYTHONPATH": os.pathsep.join([src, *site.getsitepackages()])}
    command = [sys.executable, *flags, "-c", CHILD, "decompose", str(folder / file), "-o",
               str(out), "--force", *options]
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, timeout=600, env=env)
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
    stages = child.get("seconds", {})
    if stages.get("decompose"):  # a 2D run: reading is inside decompose, writing after it
        stages["decompose"] -= stages["read"]
        stages["rest"] = wall - sum(stages.values())
    else:
        stages = {}
    return {"case": name, "code": child.get("code", done.returncode), "wall_s": wall,
            "peak_mb": child.get("peak_mb", float("nan")), "outcome": outcome,
            "traceback": "Traceback" in done.stderr, "target_s": target_s,
            "target_mb": target_mb, "meets": ok, "stages": stages}


def median_row(rows: list[dict]) -> dict:
    """The first run's row with the medians of the runs' wall times, peaks and stages."""
    row = dict(rows[0])
    row["wall_s"] = statistics.median(r["wall_s"] for r in rows)
    row["peak_mb"] = statistics.median(r["peak_mb"] for r in rows)
    row["stages"] = {k: statistics.median(r["stages"].get(k, 0.0) for r in rows)
                     for k in rows[0]["stages"]}
    row["meets"] = (row["target_s"] is None or row["wall_s"] <= row["target_s"]) and (
        row["target_mb"] is None or row["peak_mb"] <= row["target_mb"])
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mesh", default=None,
                        help="a mesh to subdivide to ~3M triangles: a file, or a name such "
                        "as meshes:vhacd/teddy.obj (fetched by convexdecomp.data)")
    parser.add_argument("--only", nargs="*", default=None, help="cases whose name has these")
    parser.add_argument("--keep", type=Path, default=None, help="write the inputs here")
    parser.add_argument("--runs", type=int, default=1,
                        help="runs per case; the medians are printed (default 1)")
    parser.add_argument("--src", default=None,
                        help="import convexdecomp from this folder (another revision)")
    args = parser.parse_args()
    names = [n for n in TARGETS if (not args.only or any(o in n for o in args.only))
             and (n != "mesh-3M" or args.mesh is not None)]
    with tempfile.TemporaryDirectory() as scratch:
        folder = args.keep or Path(scratch)
        folder.mkdir(parents=True, exist_ok=True)
        mesh = Path(resolve(args.mesh)) if args.mesh else None
        write_inputs(folder, mesh, args.only)
        print(f"{'case':<20}{'exit':>5}{'wall s':>8}{'peak MB':>9}{'target':>16}  outcome")
        for name in names:
            row = median_row([run_case(folder, name, args.src) for _ in range(args.runs)])
            target = (f"{row['target_s']:g} s" if row["target_s"] else "-") + (
                f", {row['target_mb']:g} MB" if row["target_mb"] else "")
            flag = "" if row["meets"] else "  (missed)"
            trace = "  TRACEBACK" if row["traceback"] else ""
            print(f"{name:<20}{row['code']:>5}{row['wall_s']:>8.2f}{row['peak_mb']:>9.0f}"
                  f"{target:>16}  {row['outcome'][:90]}{flag}{trace}", flush=True)
            if row["stages"]:
                print(" " * 20 + "  ".join(f"{k} {v:.2f} s" for k, v in row["stages"].items()),
                      flush=True)
        if args.runs > 1:
            print(f"(medians of {args.runs} runs)")


if __name__ == "__main__":
    main()
