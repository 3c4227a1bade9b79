"""Seconds per robot link: every distinct collision mesh of the robots of
``benchmarks/robots.py`` under a triangle limit, decomposed one at a time in this process
(issue 39's targets: a convex link within 50 ms, a small one within 0.3 s).

    python benchmarks/links.py [--data DIR] [--robots NAME ...] [--max-triangles N]
                               [--epsilon-coacd E] [--repeat K] [--json FILE]
                               [--meshes FILE]
    python benchmarks/links.py --compare BEFORE.json AFTER.json

Each mesh is read and scaled as the robot layer reads it (``robot.jobs.load_scaled_mesh``)
and decomposed by ``decompose_solid`` with the robot layer's options (``epsilon_coacd``
0.05, hulls), on the process's threads; a mesh used by several links or robots is timed
once. ``--repeat`` takes the median of K runs per mesh. The table lists each mesh (robot,
link, triangles, hulls, seconds) and ends with the median and the largest; ``--json``
also writes the rows, so that two runs (two versions of the code) can be compared.
``--meshes FILE`` keeps the scaled meshes found (vertices, faces) in FILE on the first
run and reads them from it on the next, so that a version of the code installed without
the ``robot`` extra (pycollada, for the COLLADA meshes) times the same meshes.
``--compare`` prints two such runs side by side (hulls and seconds), with the median and
the largest of each, for all meshes and for those one hull came out of in both.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import statistics
import time
from pathlib import Path

from robots import ROBOTS, fetch


def distinct_meshes(data: Path, names: list[str], max_triangles: int) -> list[dict]:
    """One row per distinct (file, scale) of the robots' collision meshes with fewer
    than `max_triangles` triangles: robot, link, triangles, vertices, faces (scaled)."""
    from convexdecomp.robot.jobs import load_scaled_mesh
    from convexdecomp.robot.model import read_robot

    rows, seen = [], set()
    for name in names:
        model = read_robot(data / ROBOTS[name])
        for ref in model.meshes:
            key = (hashlib.sha256(ref.path.read_bytes()).hexdigest(), tuple(ref.scale))
            if key in seen:
                continue
            seen.add(key)
            try:
                mesh = load_scaled_mesh(ref.path, ref.scale)
            except ValueError:  # no triangles: the robot layer keeps its element
                continue
            if len(mesh.faces) < max_triangles:
                rows.append({"robot": name, "link": ref.link, "triangles": len(mesh.faces),
                             "vertices": mesh.vertices.tolist(),
                             "faces": mesh.faces.tolist()})
    return rows


def time_mesh(row: dict, epsilon_coacd: float, repeat: int) -> dict:
    """`row` with the hulls and the median seconds of `repeat` decompositions."""
    import trimesh

    from convexdecomp import decompose_solid

    mesh = trimesh.Trimesh(row["vertices"], row["faces"], process=False)
    seconds, hulls = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        try:
            result = decompose_solid(mesh, epsilon_coacd=epsilon_coacd)
            hulls = sum(h is not None for h in result.hulls)
        except Exception as exc:  # the robot layer keeps such a mesh's element
            hulls = f"{type(exc).__name__}"
        seconds.append(time.perf_counter() - start)
    return {"robot": row["robot"], "link": row["link"], "triangles": row["triangles"],
            "hulls": hulls, "seconds": statistics.median(seconds)}


def compare(before: list[dict], after: list[dict]) -> str:
    """Two runs' rows side by side, then the median and largest seconds of each."""
    lines = ["| robot | link | triangles | hulls before | hulls after | s before | s after |",
             "|---|---|---|---|---|---|---|"]
    for a, b in zip(before, after, strict=True):
        lines.append(f"| {a['robot']} | {a['link']} | {a['triangles']:,} | {a['hulls']} | "
                     f"{b['hulls']} | {a['seconds']:.3f} | {b['seconds']:.3f} |")
    one = [(a, b) for a, b in zip(before, after, strict=True)
           if a["hulls"] == 1 and b["hulls"] == 1]
    for name, pairs in (("all", list(zip(before, after, strict=True))),
                        ("one hull in both", one)):
        for k, label in ((0, "before"), (1, "after")):
            s = [p[k]["seconds"] for p in pairs]
            hulls = sum(p[k]["hulls"] for p in pairs if isinstance(p[k]["hulls"], int))
            lines.append(f"\n{name} ({len(s)} meshes), {label}: median {statistics.median(s):.3f}"
                         f" s, max {max(s):.2f} s, total {sum(s):.1f} s, {hulls} hulls")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path,
                        default=Path.home() / ".cache" / "convexdecomp" / "bench-robots")
    parser.add_argument("--robots", nargs="*", default=list(ROBOTS))
    parser.add_argument("--max-triangles", type=int, default=5000)
    parser.add_argument("--epsilon-coacd", type=float, default=0.05)
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--json", type=Path, help="also write the rows here")
    parser.add_argument("--meshes", type=Path, help="keep / read the meshes found here")
    parser.add_argument("--compare", nargs=2, type=Path, metavar=("BEFORE", "AFTER"),
                        help="print two --json runs side by side")
    args = parser.parse_args()
    if args.compare:
        print(compare(*(json.loads(p.read_text()) for p in args.compare)))
        return
    if args.meshes is not None and args.meshes.exists():
        rows = json.loads(args.meshes.read_text())
    else:
        fetch(args.data)
        rows = distinct_meshes(args.data, args.robots, args.max_triangles)
        if args.meshes is not None:
            args.meshes.write_text(json.dumps(rows))
    print("| robot | link | triangles | hulls | s |")
    print("|---|---|---|---|---|")
    timed = []
    for row in rows:
        row = time_mesh(row, args.epsilon_coacd, args.repeat)
        timed.append(row)
        print(f"| {row['robot']} | {row['link']} | {row['triangles']:,} | {row['hulls']} | "
              f"{row['seconds']:.3f} |", flush=True)
    seconds = [r["seconds"] for r in timed]
    if seconds:
        print(f"\n{len(seconds)} meshes: median {statistics.median(seconds):.3f} s, "
              f"max {max(seconds):.2f} s, total {sum(seconds):.1f} s")
    if args.json:
        args.json.write_text(json.dumps(timed, indent=1))


if __name__ == "__main__":
    os.environ.setdefault("PYTHONWARNINGS", "ignore")
    main()
