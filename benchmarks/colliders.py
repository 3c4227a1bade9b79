"""Colliders in a simulator: this project's hulls and ``auto`` colliders beside CoACD's
and V-HACD's hulls, dropped onto a plane in MuJoCo, in one run (issue 30).

For every mesh of the meshes set (cleaned once by convexdecomp.solid.voxels.load_mesh):
three decompositions give this project's hulls (the default), its ``disjoint=True``
hulls (with their hull count, time and exact pairwise overlap beside the default's) and
its ``colliders="auto"`` colliders (written by the library's own MJCF export, as a user
gets them: simplified hulls, rounded coordinates); CoACD and V-HACD are run as in
benchmarks/meshes.py (``--peers DIR`` keeps their hulls, so that a long peer run can be
made ahead with ``--peers-only``). Each collider set becomes one MJCF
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
from convexdecomp.solid.disjoint import pairwise_overlap
from convexdecomp.solid.exports import write_solid_output
from convexdecomp.solid.mass import mesh_mass_properties, mjcf_inertial
from convexdecomp.solid.measure import collision_hausdorff
from convexdecomp.solid.text import obj_lines
from convexdecomp.solid.voxels import load_mesh

SETS = ("ours", "disjoint", "auto", "coacd", "vhacd")
DENSITY = 1000.0


def _peer(tool: str, mesh, threshold: float, cache: Path | None = None, name: str = ""):
    """A peer's hulls and seconds; with `cache`, kept there (one .npz a mesh and tool)
    so that a long peer run can be made once, ahead, and every set still timed in
    MuJoCo in the same run."""
    import trimesh
    from meshes import run_coacd, run_vhacd  # benchmarks/meshes.py, beside this file

    stored = None
    if cache is not None:
        stored = cache / tool / (name.replace("/", "__") + f"-{threshold:g}.npz")
        if stored.exists():
            saved = np.load(stored)
            count = int(saved["count"])
            return ([trimesh.Trimesh(saved[f"v{k}"], saved[f"f{k}"]) for k in range(count)],
                    float(saved["seconds"]))
    hulls, seconds = (run_coacd if tool == "coacd" else run_vhacd)(mesh, threshold)
    if stored is not None:
        stored.parent.mkdir(parents=True, exist_ok=True)
        arrays = {f"{x}{k}": getattr(h, "vertices" if x == "v" else "faces")
                  for k, h in enumerate(hulls) for x in "vf"}
        np.savez(stored, count=len(hulls), seconds=seconds, **arrays)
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


def floor_model(xml: Path, mesh):
    """The MuJoCo model of the MJCF body `xml` above a plane, its lowest point 5 % of the
    mesh's size over it (also benchmarks/resting.py's)."""
    import mujoco

    spec = mujoco.MjSpec.from_file(str(xml))
    floor = spec.worldbody.add_geom()
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [0, 0, 1]
    size = float(np.ptp(mesh.vertices, axis=0).max())
    spec.bodies[1].pos = [0, 0, 0.05 * size - float(mesh.bounds[0, 2])]
    return spec.compile()


def _drop(xml: Path, mesh, steps: int, repeats: int = 3) -> float:
    """Seconds for `steps` MuJoCo steps of the body dropped on a plane (best of
    `repeats`, each from the same start)."""
    import mujoco

    model = floor_model(xml, mesh)
    best = np.inf
    for _ in range(repeats):
        state = mujoco.MjData(model)
        start = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(model, state)
        best = min(best, time.perf_counter() - start)
    return best


def _auto_body(result, folder: Path) -> tuple[Path, int]:
    """The library's own MJCF of the auto colliders (no visual mesh) and its bytes."""
    files = write_solid_output(result, folder / "auto.xml")
    return files[0], sum(f.stat().st_size for f in files)


def measure(path: Path, threshold: float, steps: int, samples: int,
            cache: Path | None = None) -> list[dict]:
    mesh = load_mesh(path)
    name = f"{path.parent.name}/{path.name}"
    runs, seconds = {}, {}
    for key, options in (("ours", {}), ("disjoint", {"disjoint": True}),
                         ("auto", {"colliders": "auto"})):
        start = time.perf_counter()
        runs[key] = decompose_solid(mesh, epsilon_coacd=threshold, **options)
        seconds[key] = time.perf_counter() - start
    result = runs["auto"]
    sets = {key: (list(runs[key].hulls), list(runs[key].hulls), seconds[key])
            for key in ("ours", "disjoint")}
    sets["auto"] = ([c if c.is_primitive else result.hulls[c.parts[0]]
                     for c in result.colliders],
                    [c.mesh() if c.is_primitive else result.hulls[c.parts[0]]
                     for c in result.colliders], seconds["auto"])
    props = mesh_mass_properties(mesh)
    volume = (props["volume"] if props is not None and runs["ours"].metadata.get("watertight")
              else None)  # the overlap target is for watertight meshes
    for tool in ("coacd", "vhacd"):
        try:
            hulls, seconds = _peer(tool, mesh, threshold, cache, name)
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
            if tool == "auto":
                xml, size = _auto_body(result, Path(scratch))
            else:
                xml, size = _body(mesh, colliders, meshes, Path(scratch), tool)
            score = collision_hausdorff(mesh, meshes, samples=samples)
            extra = {}
            if tool == "auto":  # also as every other set is written: 17-digit OBJ files
                sub = Path(scratch) / "same_writer"
                sub.mkdir(exist_ok=True)
                extra["bytes_same_writer"] = _body(mesh, colliders, meshes, sub, tool)[1]
            if tool in ("ours", "disjoint"):  # exact pairwise overlap of the hulls
                overlap = sum(pairwise_overlap(meshes).values())
                extra = {"overlap_volume": overlap, "mesh_volume": volume,
                         "overlap_fraction": overlap / volume if volume else None}
            rows.append({**row, "colliders": len(colliders), "bytes": size,
                         "primitives": sum(not hasattr(c, "faces") for c in colliders),
                         "vertices": int(sum(len(c.vertices) for c in colliders
                                             if hasattr(c, "faces"))),  # hulls only
                         "step_seconds": _drop(xml, mesh, steps), "steps": steps,
                         "seconds": seconds, **score, **extra})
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
    head = f"{'mesh':28s}" + "".join(f" | {s[:5]:>5s} n  prim    kB  step ms  Hausd"
                                     for s in SETS)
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
        lines.append(f"  auto bytes / CoACD's: {ratio['bytes']:.3f} (target <= 1/3; ours as "
                     "the library writes them, CoACD's as 17-digit OBJ)")
        same = [by[(m, "auto")].get("bytes_same_writer") for m in complete]
        if all(v is not None for v in same):
            lines.append(f"  auto bytes / CoACD's, both 17-digit OBJ: "
                         f"{sum(same) / total['coacd']['bytes']:.3f}")
        lines.append(f"  auto MuJoCo step time / CoACD's: {ratio['step']:.3f} "
                     "(target <= 0.5)")
        lines.append("  meshes with a primitive: " + ", ".join(with_primitive))
    return "\n".join(lines + [""] + _disjoint_lines(by, meshes))


def _disjoint_lines(by: dict, meshes: list[str]) -> list[str]:
    """The disjoint table: hulls, seconds and overlap (a fraction of the mesh's volume)
    of the default and of ``disjoint=True``, and the targets."""
    both = [m for m in meshes if "overlap_volume" in by.get((m, "ours"), {})
            and "overlap_volume" in by.get((m, "disjoint"), {})]
    if not both:
        return []
    lines = [f"{'mesh':28s} | hulls default disjoint | seconds default disjoint | "
             "overlap / volume default  disjoint"]
    lines.append("-" * len(lines[0]))
    missed, hulls, secs = [], [0, 0], [0.0, 0.0]
    for m in both:
        a, b = by[(m, "ours")], by[(m, "disjoint")]
        fa, fb = a["overlap_fraction"], b["overlap_fraction"]
        if fa is not None and fa > 1:  # a "volume" below the overlap: no closed solid
            fa = fb = a["overlap_fraction"] = b["overlap_fraction"] = None
        text = ("open mesh" if fa is None else f"{fa:9.2e} {fb:9.2e}")
        lines.append(f"{m:28s} | {a['colliders']:13d} {b['colliders']:8d} | "
                     f"{a['seconds']:15.1f} {b['seconds']:8.1f} | {text:>25s}")
        hulls[0] += a["colliders"]
        hulls[1] += b["colliders"]
        secs[0] += a["seconds"]
        secs[1] += b["seconds"]
        if fb is not None and fb > 1e-6:
            missed.append(f"{m} {fb:.1e}")
    watertight = sum(by[(m, "disjoint")]["overlap_fraction"] is not None for m in both)
    worst = max(by[(m, "disjoint")]["colliders"] / by[(m, "ours")]["colliders"] for m in both)
    lines.append("-" * len(lines[0]))
    lines.append(f"{'total (' + str(len(both)) + ' meshes)':28s} | {hulls[0]:13d} "
                 f"{hulls[1]:8d} | {secs[0]:15.1f} {secs[1]:8.1f} |")
    lines.append(f"  disjoint overlap <= 1e-6 of the volume: {watertight - len(missed)}/"
                 f"{watertight} watertight meshes" + (f" (over: {', '.join(missed)})"
                                                      if missed else ""))
    lines.append(f"  disjoint hulls / default: {hulls[1] / hulls[0]:.3f} in all, at most "
                 f"{worst:.3f} on one mesh (target <= 1.1)")
    lines.append(f"  disjoint seconds / default: {secs[1] / secs[0]:.3f}")
    return lines


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=None, help="folder of the meshes set")
    parser.add_argument("--threshold", type=float, default=0.05)
    parser.add_argument("--only", nargs="+", default=None, help="mesh file names to run")
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--samples", type=int, default=20_000)
    parser.add_argument("--out", default=None, help="append one JSON line per set here")
    parser.add_argument("--summarise", nargs="+", default=None, metavar="ROWS")
    parser.add_argument("--peers", default=None, metavar="DIR",
                        help="keep the peers' hulls here and reuse them")
    parser.add_argument("--peers-only", action="store_true",
                        help="only run the peers into --peers (ahead of a full run)")
    args = parser.parse_args(argv)
    if args.summarise:
        print(summarise([row for f in args.summarise for row in _rows(Path(f))]))
        return
    cache = Path(args.peers) if args.peers else None
    if args.peers_only:
        for path in _meshes(args.data, args.only):
            mesh, name = load_mesh(path), f"{path.parent.name}/{path.name}"
            for tool in ("coacd", "vhacd"):
                try:
                    _, seconds = _peer(tool, mesh, args.threshold, cache, name)
                    print(f"{name} {tool} {seconds:.1f} s", flush=True)
                except Exception as exc:  # measured again (and reported) in the full run
                    print(f"{name} {tool} failed: {exc!r}", flush=True)
        return
    rows = []
    for path in _meshes(args.data, args.only):
        for row in measure(path, args.threshold, args.steps, args.samples, cache):
            rows.append(emit(row, args.out))
    print(summarise(rows))


def emit(row: dict, out: str | None) -> dict:
    """Print a row as a JSON line, and append it to the file `out` names (if any)."""
    print(json.dumps(row), flush=True)
    if out:
        with open(out, "a") as file:
            file.write(json.dumps(row) + "\n")
    return row


def _rows(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def _meshes(folder: str | None, only: list[str] | None) -> list[Path]:
    """The set's mesh files (all, or those named in `only`)."""
    root = Path(folder) if folder else data.fetch("meshes")
    return sorted(p for p in root.rglob("*") if p.suffix.lower() in MESH_SUFFIXES
                  and (not only or p.name in only))


if __name__ == "__main__":
    main()
