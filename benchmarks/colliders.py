"""Colliders in a simulator: this project's hulls and ``auto`` colliders beside CoACD's
and V-HACD's hulls, dropped onto a plane in MuJoCo, in one run (issue 30).

For every mesh of the meshes set (cleaned once by convexdecomp.solid.voxels.load_mesh):
one decomposition with ``colliders="auto"`` gives this project's hulls and its colliders;
CoACD and V-HACD are run as in benchmarks/meshes.py. Each collider set becomes one MJCF
body (hulls as mesh geoms, primitives as MuJoCo's own geoms, written by the same code for
every tool, with the mesh's own mass and inertia so that only the collision geometry
differs), dropped from 5 % of its size above a plane; a fixed number of steps is timed
(the best of a few repeats, every tool in the same process). Also: the bytes of each
collider set (its MJCF and OBJ files as written) and the one-way Hausdorff of the
collision-aware measure (convexdecomp.solid.measure.collision_hausdorff).

    python benchmarks/colliders.py [--data DIR] [--threshold 0.05] [--only NAME ...]
                                   [--steps 1000] [--samples 20000] [--out rows.jsonl]
    python benchmarks/colliders.py --summarise rows.jsonl

Needs the bench extra (coacd, vhacdx) and mujoco.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from convexdecomp import data
from convexdecomp.io.readers import MESH_SUFFIXES
from convexdecomp.solid import decompose_solid
from convexdecomp.solid.collider_exports import mjcf_text
from convexdecomp.solid.mass import mesh_mass_properties, mjcf_inertial
from convexdecomp.solid.measure import collision_hausdorff
from convexdecomp.solid.result import obj_lines
from convexdecomp.solid.voxels import load_mesh

SETS = ("ours", "auto", "coacd", "vhacd")
DENSITY = 1000.0


def _peer(tool: str, mesh, threshold: float):
    from meshes import run_coacd, run_vhacd  # benchmarks/meshes.py, beside this file

    hulls, seconds = (run_coacd if tool == "coacd" else run_vhacd)(mesh, threshold)
    return hulls, seconds


def _body(mesh, colliders, hulls, folder: Path, name: str) -> tuple[Path, int]:
    """Write one MJCF body of the colliders (Collider or trimesh hull each) and their
    OBJ files; returns the MJCF path and the bytes of the whole set."""
    props = mesh_mass_properties(mesh)
    if props is None:  # an open mesh: the union of hulls' (the same for every set)
        import trimesh

        union = trimesh.util.concatenate(hulls)
        props = {"volume": abs(float(union.volume)),
                 "center_mass": union.center_mass.tolist(),
                 "inertia": union.moment_inertia.tolist()}
    inertial = mjcf_inertial(DENSITY * props["volume"], np.asarray(props["center_mass"]),
                             DENSITY * np.asarray(props["inertia"]))
    assets, geoms, files = [], [inertial], []
    common = 'contype="1" conaffinity="1"'
    for k, c in enumerate(colliders):
        if hasattr(c, "faces"):  # a hull
            if not _solid_hull(c):  # MuJoCo refuses a flat one (a peer's sliver)
                continue
            path = folder / f"{name}_{k}.obj"
            path.write_text("\n".join(obj_lines(c.vertices, c.faces, f"hull_{k}")) + "\n")
            files.append(path)
            assets.append(f'    <mesh name="m{k}" file="{path.name}"/>')
            geoms.append(f'      <geom type="mesh" mesh="m{k}" {common}/>')
        else:
            size = {"box": c.half_extents, "sphere": [c.radius],
                    "capsule": [c.radius, c.half_height],
                    "cylinder": [c.radius, c.half_height]}[c.kind]
            numbers = " ".join(f"{float(v):.17g}" for v in np.ravel(size))
            pos = " ".join(f"{float(v):.17g}" for v in c.centre)
            quat = " ".join(f"{float(v):.17g}" for v in c.quaternion())
            geoms.append(f'      <geom type="{c.kind}" size="{numbers}" pos="{pos}" '
                         f'quat="{quat}" {common}/>')
    xml = folder / f"{name}.xml"
    xml.write_text(mjcf_text(name, name, assets, geoms))
    return xml, xml.stat().st_size + sum(f.stat().st_size for f in files)


def _solid_hull(hull) -> bool:
    from scipy.spatial import ConvexHull, QhullError

    try:
        ConvexHull(np.asarray(hull.vertices))
    except (QhullError, ValueError):
        return False
    return True


def _drop(xml: Path, mesh, steps: int, repeats: int = 3) -> float:
    """Seconds for `steps` MuJoCo steps of the body dropped on a plane (best of
    `repeats`, each from the same start)."""
    import mujoco

    spec = mujoco.MjSpec.from_file(str(xml))
    floor = spec.worldbody.add_geom()
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [0, 0, 1]
    size = float(np.ptp(mesh.vertices, axis=0).max())
    spec.bodies[1].pos = [0, 0, 0.05 * size - float(mesh.bounds[0, 2])]
    model = spec.compile()
    best = np.inf
    for _ in range(repeats):
        state = mujoco.MjData(model)
        start = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(model, state)
        best = min(best, time.perf_counter() - start)
    return best


def measure(path: Path, threshold: float, steps: int, samples: int) -> list[dict]:
    mesh = load_mesh(path)
    name = f"{path.parent.name}/{path.name}"
    start = time.perf_counter()
    result = decompose_solid(mesh, epsilon_coacd=threshold, colliders="auto")
    ours_s = time.perf_counter() - start
    sets = {"ours": (list(result.hulls), list(result.hulls), ours_s),
            "auto": ([c if c.is_primitive else result.hulls[c.parts[0]]
                      for c in result.colliders],
                     [c.mesh() if c.is_primitive else result.hulls[c.parts[0]]
                      for c in result.colliders], ours_s)}
    for tool in ("coacd", "vhacd"):
        try:
            hulls, seconds = _peer(tool, mesh, threshold)
            sets[tool] = (hulls, hulls, seconds)
        except Exception as exc:  # a peer's crash is a result too
            sets[tool] = exc
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for tool in SETS:
            row = {"mesh": name, "set": tool}
            if isinstance(sets[tool], Exception):
                rows.append({**row, "error": repr(sets[tool])})
                continue
            colliders, meshes, seconds = sets[tool]
            xml, size = _body(mesh, colliders, meshes, Path(scratch), tool)
            score = collision_hausdorff(mesh, meshes, samples=samples)
            rows.append({**row, "colliders": len(colliders), "bytes": size,
                         "primitives": sum(not hasattr(c, "faces") for c in colliders),
                         "step_seconds": _drop(xml, mesh, steps), "steps": steps,
                         "seconds": seconds, **score})
    return rows


def _cell(r: dict | None) -> str:
    """One set's columns of a mesh's row."""
    if r is None or "error" in r:
        return f" | {'fail' if r else '-':>34s}"
    return (f" | {r['colliders']:7d} {r['primitives']:5d} {r['bytes'] / 1e3:5.0f} "
            f"{1e3 * r['step_seconds']:8.1f} {r['hausdorff']:6.3f}")


def summarise(rows: list[dict]) -> str:
    by = {(r["mesh"], r["set"]): r for r in rows}
    meshes = sorted({r["mesh"] for r in rows})
    head = f"{'mesh':28s}" + "".join(f" | {s:>5s} n  prim    kB  step ms  Hausd" for s in SETS)
    lines = [head, "-" * len(head)]
    total = {s: {"bytes": 0, "step": 0.0} for s in SETS}
    complete = []
    for m in meshes:
        lines.append(f"{m:28s}" + "".join(_cell(by.get((m, s))) for s in SETS))
        if all("error" not in by.get((m, s), {"error": 1}) for s in SETS):
            complete.append(m)
            for s in SETS:
                total[s]["bytes"] += by[(m, s)]["bytes"]
                total[s]["step"] += by[(m, s)]["step_seconds"]
    lines.append("-" * len(head))
    lines.append(f"{'total (' + str(len(complete)) + ' meshes)':28s}" + "".join(
        f" | {'':13s} {total[s]['bytes'] / 1e3:5.0f} {1e3 * total[s]['step']:8.1f} {'':6s}"
        for s in SETS))
    if complete:
        over = [(m, by[(m, "auto")]["hausdorff"] - by[(m, "coacd")]["hausdorff"])
                for m in complete]
        over = [(m, d) for m, d in over if d > 0.01]
        missed = ", ".join(f"{m} +{d:.3f}" for m, d in over)
        ratio = {k: total["auto"][k] / total["coacd"][k] for k in ("bytes", "step")}
        with_primitive = [m for m in complete if by[(m, "auto")]["primitives"]]
        lines.append(f"targets ({len(complete)} meshes with every set):")
        lines.append(f"  auto Hausdorff <= CoACD + 0.01: {len(complete) - len(over)}/"
                     f"{len(complete)}" + (f" (over: {missed})" if over else ""))
        lines.append(f"  auto bytes / CoACD's: {ratio['bytes']:.3f} (target <= 1/3)")
        lines.append(f"  auto MuJoCo step time / CoACD's: {ratio['step']:.3f} "
                     "(target <= 0.5)")
        lines.append("  meshes with a primitive: " + ", ".join(with_primitive))
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=None, help="folder of the meshes set")
    parser.add_argument("--threshold", type=float, default=0.05)
    parser.add_argument("--only", nargs="+", default=None, help="mesh file names to run")
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--samples", type=int, default=20_000)
    parser.add_argument("--out", default=None, help="append one JSON line per set here")
    parser.add_argument("--summarise", nargs="+", default=None, metavar="ROWS")
    args = parser.parse_args(argv)
    if args.summarise:
        print(summarise([row for f in args.summarise for row in _rows(Path(f))]))
        return
    rows = []
    for path in _meshes(args.data, args.only):
        for row in measure(path, args.threshold, args.steps, args.samples):
            rows.append(row)
            print(json.dumps(row), flush=True)
            if args.out:
                with open(args.out, "a") as out:
                    out.write(json.dumps(row) + "\n")
    print(summarise(rows))


def _rows(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def _meshes(folder: str | None, only: list[str] | None) -> list[Path]:
    """The set's mesh files (all, or those named in `only`)."""
    root = Path(folder) if folder else data.fetch("meshes")
    return sorted(p for p in root.rglob("*") if p.suffix.lower() in MESH_SUFFIXES
                  and (not only or p.name in only))


if __name__ == "__main__":
    main()
