"""3D benchmark: convexdecomp against CoACD and V-HACD on the same meshes, in one run.

For every mesh of the meshes set (``convexdecomp data fetch meshes``; ``--set robosuite``
takes robosuite's 36 robot link, gripper and object meshes instead; cleaned once by
convexdecomp.solid.voxels.load_mesh and handed to all three tools), prints the number of
hulls, the most vertices of a hull, seconds (wall; the rows also have the CPU seconds of
all the run's threads, steadier on a shared machine), and a concavity figure computed the
same way for all three (convexdecomp.solid.measure.collision_hausdorff: how far the union of hulls
sticks out of the solid, and how far the mesh surface lies outside every hull, in CoACD's
units where the longest bounding-box side is 2) and the run's peak resident memory (MB;
each run in a fresh interpreter, so the figure is its own). Then totals, and the issue's
targets.

``--poses N`` runs every mesh in N fixed poses: as given, then turned by N - 1 rotations
drawn from seeds 1, 2, ... (``scipy.spatial.transform.Rotation.random``), each pose a row
of its own (``NAME @k``), and prints each mesh's counts over its poses and their spread
(most / fewest hulls) per tool. ``--threshold`` takes several values: every mesh at each,
and the meshes whose hull count rises with the threshold are listed per tool.

    python benchmarks/meshes.py [--set meshes] [--data DIR] [--threshold 0.05 [0.08 ...]]
                                [--poses 1]
                                [--tools ours coacd vhacd] [--only NAME ...]
                                [--samples 100000] [--out rows.jsonl]
    python benchmarks/meshes.py --summarise rows.jsonl [rows2.jsonl ...]

Needs the bench extra: pip install -e ".[bench]" (coacd, vhacdx).
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from itertools import product
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from convexdecomp import data
from convexdecomp.io.readers import MESH_SUFFIXES
from convexdecomp.memory import peak_memory_mb
from convexdecomp.solid import decompose_solid
from convexdecomp.solid.measure import collision_hausdorff
from convexdecomp.solid.voxels import load_mesh

TOOLS = ("ours", "coacd", "vhacd")


def run_ours(mesh, threshold: float):
    start = time.perf_counter()
    result = decompose_solid(mesh, epsilon_coacd=threshold)
    return list(result.hulls), time.perf_counter() - start


def run_coacd(mesh, threshold: float):
    import coacd
    import trimesh

    coacd.set_log_level("error")
    start = time.perf_counter()
    parts = coacd.run_coacd(coacd.Mesh(mesh.vertices, mesh.faces), threshold=threshold)
    seconds = time.perf_counter() - start
    return [trimesh.Trimesh(v, f) for v, f in parts], seconds


def run_vhacd(mesh, threshold: float):
    import trimesh
    import vhacdx

    start = time.perf_counter()
    parts = vhacdx.compute_vhacd(np.asarray(mesh.vertices, dtype=np.float64),
                                 np.asarray(mesh.faces, dtype=np.uint32))
    seconds = time.perf_counter() - start
    return [trimesh.Trimesh(v, f) for v, f in parts], seconds


RUNNERS = {"ours": run_ours, "coacd": run_coacd, "vhacd": run_vhacd}


#: Surface samples of the judge (at 20,000 it is noisy at about 0.005).
SAMPLES = 100_000


def pose_rotation(pose: int) -> np.ndarray:
    """The rotation of pose `pose`: none for 0, else a random one of seed `pose`."""
    from scipy.spatial.transform import Rotation

    return np.eye(3) if pose == 0 else Rotation.random(random_state=pose).as_matrix()


def measure(path: Path, tool: str, threshold: float, samples: int = SAMPLES,
            pose: int = 0) -> dict:
    mesh = load_mesh(path)
    name = f"{path.parent.name}/{path.name}"
    row = {"mesh": name + (f" @{pose}" if pose else ""), "tool": tool}
    if pose:
        mesh.vertices = mesh.vertices @ pose_rotation(pose).T
        row.update(pose=pose, base=name)
    cpu = time.process_time()
    try:
        hulls, seconds = RUNNERS[tool](mesh, threshold)
        cpu = time.process_time() - cpu  # all threads' CPU: steadier than wall time here
    except Exception as exc:  # a peer's crash is a result too
        return {**row, "error": f"{type(exc).__name__}: {exc}"}
    peak = peak_memory_mb()  # before the measure's own arrays
    score = collision_hausdorff(mesh, hulls, samples=samples)
    return {**row, "hulls": len(hulls), "samples": samples, "cpu_seconds": cpu,
            "max_vertices": max((len(h.vertices) for h in hulls), default=0),
            "seconds": seconds, "peak_mb": peak, **score}


def pose_spread(rows: list[dict]) -> str:
    """Per mesh and tool, the hull counts over the poses and most / fewest."""
    counts: dict = {}
    for r in rows:
        if "error" not in r:
            counts.setdefault((r.get("base", r["mesh"]), r["tool"]), {})[r.get("pose", 0)] = \
                r["hulls"]
    meshes = sorted({m for m, _ in counts})
    width = max([28, *map(len, meshes)])
    tools = [t for t in TOOLS if any(k[1] == t for k in counts)]
    lines = ["hulls over the poses (as given, then turned), and most / fewest:"]
    worst = {t: (0.0, "") for t in tools}
    for m in meshes:
        cells = []
        for t in tools:
            c = [n for _, n in sorted(counts.get((m, t), {}).items())]
            spread = max(c) / max(min(c), 1) if c else float("nan")
            if c and spread > worst[t][0]:
                worst[t] = (spread, m)
            cells.append(f" | {t} {'/'.join(map(str, c)):>18s} {spread:5.2f}")
        lines.append(f"{m:{width}s}" + "".join(cells))
    for t in tools:
        spreads = [max(v.values()) / max(min(v.values()), 1) for (m, tt), v in counts.items()
                   if tt == t]
        within = sum(s <= 1.15 for s in spreads)
        lines.append(f"  {t}: spread <= 1.15 on {within}/{len(spreads)} meshes, median "
                     f"{np.median(spreads):.2f}, most {worst[t][0]:.2f} ({worst[t][1]})")
    return "\n".join(lines)


def monotone(rows: list[dict]) -> str:
    """Per tool, the meshes whose hull count rises as the threshold grows."""
    counts: dict = {}
    for r in rows:
        if "error" not in r:
            counts.setdefault((r["mesh"], r["tool"]), {})[r["threshold"]] = r["hulls"]
    lines = ["hull counts by threshold (" + ", ".join(
        f"{t:g}" for t in sorted({r["threshold"] for r in rows if "threshold" in r})) + "):"]
    for tool in [t for t in TOOLS if any(k[1] == t for k in counts)]:
        rising = []
        for (m, t), by in sorted(counts.items()):
            c = [n for _, n in sorted(by.items())]
            if t == tool and any(b > a for a, b in zip(c, c[1:], strict=False)):
                rising.append(f"{m} {'/'.join(map(str, c))}")
        lines.append(f"  {tool}: rising on {len(rising)} of "
                     f"{sum(t == tool for _, t in counts)}" + ("".join(
                         f"\n    {x}" for x in rising)))
    return "\n".join(lines)


def summarise(rows: list[dict], threshold: float) -> str:
    thresholds = sorted({r.get("threshold", threshold) for r in rows})
    if len(thresholds) > 1:
        return "\n\n".join([monotone(rows)] + [
            f"threshold {t:g}:\n" + summarise([r for r in rows if r.get("threshold") == t], t)
            for t in thresholds])
    if any("pose" in r for r in rows):
        return _summarise(rows, threshold) + "\n" + pose_spread(rows)
    return _summarise(rows, threshold)


def _summarise(rows: list[dict], threshold: float) -> str:
    by = {(r["mesh"], r["tool"]): r for r in rows}
    meshes = sorted({r["mesh"] for r in rows})
    width = max([28, *map(len, meshes)])
    tools = [t for t in TOOLS if any(r["tool"] == t for r in rows)]
    head = f"{'mesh':{width}s}" + "".join(
        f" | {t:>6s} hulls  maxv      s  Hausd    MB" for t in tools)
    lines = [head, "-" * len(head)]
    totals = {t: {"hulls": 0, "seconds": 0.0, "fail": 0, "worst": 0.0} for t in tools}
    for m in meshes:
        cells = []
        for t in tools:
            r = by.get((m, t))
            if r is None or "error" in r:
                cells.append(f" | {'fail' if r else '-':>36s}")
                totals[t]["fail"] += r is not None
                continue
            cells.append(f" | {r['hulls']:12d} {r['max_vertices']:5d} {r['seconds']:6.1f} "
                         f"{r['hausdorff']:6.3f} {r.get('peak_mb', float('nan')):5.0f}")
            totals[t]["peak"] = max(totals[t].get("peak", 0.0), r.get("peak_mb", 0.0))
            totals[t]["hulls"] += r["hulls"]
            totals[t]["seconds"] += r["seconds"]
            totals[t]["worst"] = max(totals[t]["worst"], r["hausdorff"])
        lines.append(f"{m:{width}s}" + "".join(cells))
    lines.append("-" * len(head))
    lines.append(f"{'total':{width}s}" + "".join(
        f" | {totals[t]['hulls']:12d} {'':5s} {totals[t]['seconds']:6.0f} "
        f"{totals[t]['worst']:6.3f} {totals[t].get('peak', float('nan')):5.0f}"
        for t in tools))
    lines.append("fails: " + ", ".join(f"{t} {totals[t]['fail']}" for t in tools))
    if "ours" in tools and "coacd" in tools:
        both = [m for m in meshes if all("error" not in by.get((m, t), {"error": 1})
                                         for t in ("ours", "coacd"))]
        worse = [(m, by[(m, "ours")]["hausdorff"] - by[(m, "coacd")]["hausdorff"])
                 for m in both]
        over = [(m, d) for m, d in worse if d > 0.01]
        ratios = [(m, by[(m, "ours")]["hulls"] / max(by[(m, "coacd")]["hulls"], 1))
                  for m in both]
        many = [(m, r) for m, r in ratios if r > 1.25]
        hulls = sum(by[(m, "ours")]["hulls"] for m in both)
        coacd_hulls = sum(by[(m, "coacd")]["hulls"] for m in both)
        ours_s = sum(by[(m, "ours")]["seconds"] for m in both)
        coacd_s = sum(by[(m, "coacd")]["seconds"] for m in both)
        slowest = max(((m, by[(m, "ours")].get("cpu_seconds", by[(m, "ours")]["seconds"]))
                       for m in both), key=lambda t: t[1])
        lines += [
            f"targets at threshold {threshold} ({len(both)} meshes both finished):",
            f"  Hausdorff <= CoACD + 0.01 on every mesh: {len(both) - len(over)}/{len(both)}"
            + (" (over: " + ", ".join(f"{m} +{d:.3f}" for m, d in over) + ")" if over else ""),
            f"  total hulls {hulls} vs CoACD {coacd_hulls}: ratio {hulls / max(coacd_hulls, 1):.2f}"
            " (target <= 0.7)",
            f"  no mesh over 1.25 x CoACD's hulls: {len(both) - len(many)}/{len(both)}"
            + (" (over: " + ", ".join(f"{m} {r:.2f}" for m, r in many) + ")" if many else ""),
            f"  total time {ours_s:.0f} s vs CoACD {coacd_s:.0f} s: ratio "
            f"{ours_s / max(coacd_s, 1e-9):.3f}",
            "  slowest mesh: {} {:.0f} CPU s (target <= 30 s)".format(*slowest),
        ]
    if "ours" in tools and "vhacd" in tools:
        both = [m for m in meshes if all("error" not in by.get((m, t), {"error": 1})
                                         for t in ("ours", "vhacd"))]
        for key, unit in (("seconds", "wall s"), ("cpu_seconds", "CPU s")):
            ours_s, vhacd_s = (sum(by[(m, t)].get(key, 0.0) for m in both)
                               for t in ("ours", "vhacd"))
            lines.append(f"  total time {ours_s:.0f} {unit} vs V-HACD {vhacd_s:.0f}: ratio "
                         f"{ours_s / max(vhacd_s, 1e-9):.2f} (target <= 1)")
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", default="meshes", choices=("meshes", "robosuite"),
                        help="the data set, fetched once into the cache (default meshes)")
    parser.add_argument("--data", default=None,
                        help="folder of the set instead of the cache's (the rows keep "
                        "--set's name)")
    parser.add_argument("--threshold", type=float, nargs="+", default=[0.05])
    parser.add_argument("--poses", type=int, default=1,
                        help="poses per mesh: as given, then turned by seeded rotations")
    parser.add_argument("--tools", nargs="+", choices=TOOLS, default=list(TOOLS))
    parser.add_argument("--only", nargs="+", default=None, help="mesh file names to run")
    parser.add_argument("--samples", type=int, default=SAMPLES,
                        help="surface samples of the collision-aware Hausdorff judge")
    parser.add_argument("--out", default=None, help="append one JSON line per run here")
    parser.add_argument("--summarise", nargs="+", default=None, metavar="ROWS")
    args = parser.parse_args(argv)
    if args.summarise:
        rows = [json.loads(line) for f in args.summarise
                for line in Path(f).read_text().splitlines() if line.strip()]
        print(summarise(rows, args.threshold[0]))
        return
    folder = Path(args.data) if args.data else data.fetch(args.set)
    paths = sorted(p for p in folder.rglob("*") if p.suffix.lower() in MESH_SUFFIXES)
    if args.only:
        paths = [p for p in paths if p.name in args.only]
    rows = []
    # Each run in a fresh interpreter, so that its peak memory is its own.
    fresh = ProcessPoolExecutor(1, mp_context=get_context("spawn"), max_tasks_per_child=1)
    for path in paths:
        for pose, threshold, tool in product(range(args.poses), args.threshold, args.tools):
            row = fresh.submit(measure, path, tool, threshold, args.samples, pose).result()
            row["threshold"] = threshold
            row["set"] = args.set
            rows.append(row)
            print(json.dumps(row), flush=True)
            if args.out:
                with open(args.out, "a") as out:
                    out.write(json.dumps(row) + "\n")
    fresh.shutdown()
    print(summarise(rows, args.threshold[0]))


if __name__ == "__main__":
    main()
