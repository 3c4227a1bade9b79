"""decompose_robot(): a URDF or MJCF robot in, the same robot with convex colliders out.

The order is what makes it safe: read the robot and resolve and read every mesh it names
(any failure stops here, before anything is written); decompose each distinct mesh once
(by the hash of its bytes, scale and the options), from the cache where it is there, on
a process pool otherwise; plan every output file; only then write them, hull files first
and the robot file last.
"""

from __future__ import annotations

import hashlib
import os
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ConvexDecompError, ParameterError, RobotError
from .cache import default_cache_folder, load_entry, mesh_key, store_entry
from .jobs import decompose_mesh
from .model import SOURCES, MeshRef, RobotModel, read_robot
from .writer import plan_output

__all__ = ["decompose_robot", "RobotReport", "LinkReport"]

#: Output suffix each input kind must have.
SUFFIXES = {"urdf": ".urdf", "mjcf": ".xml"}


@dataclass(frozen=True)
class LinkReport:
    """One decomposed mesh element of one link (a link with two meshes has two rows)."""

    link: str
    mesh: str               # the file as the robot file names it
    triangles: int
    hulls: int              # colliders written (0: the original element was kept)
    seconds: float          # this run's time for it (0 for a mesh another link shared)
    cached: bool            # taken from the cache
    shared: bool = False    # the same mesh (bytes, scale) was decomposed for another link
    warning: str | None = None


@dataclass(frozen=True)
class RobotReport:
    """What :func:`decompose_robot` did: one row per mesh element, and the files."""

    input: Path
    output: Path
    kind: str
    links: int
    rows: tuple[LinkReport, ...]
    files: tuple[Path, ...]
    seconds: float

    @property
    def meshes(self) -> int:
        """Distinct meshes decomposed or taken from the cache."""
        return sum(not r.shared for r in self.rows)

    @property
    def hulls(self) -> int:
        return sum(r.hulls for r in self.rows)

    @property
    def cache_hits(self) -> int:
        return sum(r.cached for r in self.rows if not r.shared)

    @property
    def warnings(self) -> list[str]:
        return [f"{r.link}: {r.mesh}: {r.warning}" for r in self.rows if r.warning]

    def table(self, width: int = 40) -> str:
        """Per element rows, then the totals: links, meshes, hulls, seconds, cache hits."""
        header = f"{'link':<24} {'mesh':<{width}} {'tris':>7} {'hulls':>5} {'s':>7}  note"
        lines = [header]
        for r in self.rows:
            note = "cached" if r.cached else "shared" if r.shared else ""
            if r.warning:
                note = (note + " " if note else "") + "warning"
            mesh = r.mesh if len(r.mesh) <= width else "..." + r.mesh[-width + 3:]
            lines.append(f"{r.link[:24]:<24} {mesh:<{width}} {r.triangles:>7} {r.hulls:>5} "
                         f"{r.seconds:>7.2f}  {note}".rstrip())
        lines.append(f"{self.links} links, {self.meshes} meshes, {self.hulls} colliders, "
                     f"{self.seconds:.2f} s, {self.cache_hits} cache hits; wrote "
                     f"{self.output}")
        return "\n".join(lines)


def _options(epsilon, epsilon_abs, epsilon_coacd, resolution, max_hulls, colliders,
             max_hull_vertices) -> dict[str, Any]:
    from ..options import check_colliders

    given = [v for v in (epsilon, epsilon_abs, epsilon_coacd) if v is not None]
    if len(given) > 1:
        raise ParameterError("give one of epsilon, epsilon_abs and epsilon_coacd")
    check_colliders(colliders)
    if max_hull_vertices is not None and max_hull_vertices < 8:
        raise ParameterError(f"max_hull_vertices must be at least 8, got {max_hull_vertices}")
    return {"epsilon": epsilon, "epsilon_abs": epsilon_abs, "epsilon_coacd": epsilon_coacd,
            "resolution": resolution, "max_hulls": max_hulls, "colliders": colliders}


def _check_output(model: RobotModel, out: Path, force: bool) -> None:
    want = SUFFIXES[model.kind]
    if out.suffix.lower() != want:
        raise ParameterError(f"output {str(out)!r}: a {model.kind.upper()} robot is written "
                             f"as {want}; name the output NAME{want}")
    source = model.path.parent
    if out.parent == source or source in out.parent.parents:
        raise ParameterError(f"output {str(out)!r} is inside the input robot's folder "
                             f"{str(source)!r}, which is never written; choose another folder")
    hulls = out.parent / "meshes"
    inputs = [ref.path for ref in model.meshes] + [path for _, _, path in model.files]
    if model.kind == "urdf" and any(hulls in path.parents for path in inputs):
        raise ParameterError(f"output {str(out)!r} would put its hull files in {str(hulls)!r}, "
                             "among the robot's own meshes, which are never written; choose "
                             "another folder")
    if not force:
        existing = [out] if out.exists() else []
        if model.kind == "urdf" and (out.parent / "meshes").exists():
            existing.append(out.parent / "meshes")
        if existing:
            raise ConvexDecompError(f"output {', '.join(map(str, existing))} already exists; "
                                    "pass --force to overwrite")


def decompose_robot(
    path: str | Path,
    out: str | Path,
    *,
    source: str = "collision",
    colliders: str = "hulls",
    epsilon: float | None = None,
    epsilon_abs: float | None = None,
    epsilon_coacd: float | None = None,
    resolution: int | None = None,
    max_hulls: int | None = None,
    max_hull_vertices: int | None = None,
    jobs: int | None = None,
    cache: str | Path | bool | None = None,
    packages: Mapping[str, str | Path] | None = None,
    force: bool = False,
    progress: Callable[[LinkReport, int, int], None] | None = None,
) -> RobotReport:
    """Decompose every collision (or visual) mesh of a URDF or MJCF robot into convex
    colliders, and write the robot with them.

    Parameters
    ----------
    path : path
        A URDF (``<robot>``) or MJCF (``<mujoco>``) file.
    out : path
        The output robot: ``.urdf`` for a URDF, ``.xml`` for an MJCF, outside the input's
        folder. URDF hull files go to ``meshes/LINK/`` beside it.
    source : {"collision", "visual"}
        Decompose the collision meshes (default), or the visual meshes (robots that ship
        visual meshes alone: the colliders are added beside the visuals).
    colliders : {"hulls", "auto", "primitives"}
        As in :func:`convexdecomp.decompose_solid`.
    epsilon, epsilon_abs, epsilon_coacd, resolution, max_hulls
        As in :func:`convexdecomp.decompose_solid`, for every mesh (in the robot's units,
        after each mesh's scale).
    max_hull_vertices : int, optional
        Simplify each hull to at most this many corners, conservatively.
    jobs : int, optional
        Worker processes (default: the cores); 1 runs in this process.
    cache : path, bool, optional
        The cache folder (default :func:`~convexdecomp.robot.cache.default_cache_folder`);
        False: no cache.
    packages : mapping, optional
        ``{NAME: folder}`` for ``package://NAME/...`` references.
    force : bool
        Overwrite an existing output.
    progress : callable, optional
        Called as ``progress(row, done, total)`` with each :class:`LinkReport` as its
        mesh is done (`done` of `total` rows).

    Returns
    -------
    RobotReport

    Raises
    ------
    RobotError
        Broken XML, a missing or unreadable mesh, an unknown package (nothing written).

    Examples
    --------
    >>> import tempfile, trimesh
    >>> folder = Path(tempfile.mkdtemp())
    >>> (folder / "in").mkdir()
    >>> _ = trimesh.creation.box((0.2, 0.1, 0.1)).export(folder / "in" / "box.stl")
    >>> _ = (folder / "in" / "r.urdf").write_text('<robot name="r"><link name="base">'
    ...     '<collision><geometry><mesh filename="box.stl"/></geometry></collision></link>'
    ...     '</robot>')
    >>> report = decompose_robot(folder / "in" / "r.urdf", folder / "out" / "r.urdf",
    ...                          jobs=1, cache=False)
    >>> [(r.link, r.hulls) for r in report.rows]
    [('base', 1)]
    """
    start = time.perf_counter()
    options = _options(epsilon, epsilon_abs, epsilon_coacd, resolution, max_hulls, colliders,
                       max_hull_vertices)
    if source not in SOURCES:
        raise ParameterError(f"source {source!r} is not valid, must be one of "
                             f"{', '.join(SOURCES)}")
    if jobs is not None and jobs < 1:
        raise ParameterError(f"jobs must be at least 1, got {jobs}")
    model = read_robot(path, source=source,
                       packages={k: Path(v) for k, v in (packages or {}).items()})
    out = Path(out).resolve()
    _check_output(model, out, force)
    folder = None if cache is False else (default_cache_folder() if cache in (None, True)
                                          else Path(cache))

    # One job per distinct (bytes, scale, options); every element using it shares it.
    keys: dict[MeshRef, str] = {}
    digests: dict[Path, str] = {}
    for ref in model.meshes:
        if ref.path not in digests:
            try:
                digests[ref.path] = hashlib.sha256(ref.path.read_bytes()).hexdigest()
            except OSError as exc:
                raise RobotError(f"link {ref.link!r}: mesh {ref.reference!r} cannot be read "
                                 f"({exc.strerror or exc})") from None
        keys[ref] = mesh_key(digests[ref.path], ref.scale,
                             {**options, "max_hull_vertices": max_hull_vertices})
    first = {}
    for ref in model.meshes:
        first.setdefault(keys[ref], ref)
    outcomes: dict[str, dict] = {}
    cached: set[str] = set()
    seconds: dict[str, float] = {}
    for key in first:
        if folder is not None:
            tic = time.perf_counter()
            entry = load_entry(folder, key)
            if entry is not None:
                outcomes[key] = entry
                cached.add(key)
                seconds[key] = time.perf_counter() - tic
    todo = [key for key in first if key not in outcomes]

    rows: dict[MeshRef, LinkReport] = {}

    def finish(key: str) -> None:
        outcome = outcomes[key]
        for ref in model.meshes:
            if keys[ref] != key or ref in rows:
                continue
            shared = ref is not first[key]
            rows[ref] = LinkReport(
                ref.link, ref.reference, int(outcome["triangles"]),
                len(outcome["colliders"]), 0.0 if shared else seconds[key],
                key in cached and not shared, shared, outcome.get("warning"))
            if progress is not None:
                progress(rows[ref], len(rows), len(model.meshes))

    for key in cached:
        finish(key)
    _run(todo, first, options, max_hull_vertices, jobs, outcomes, seconds, finish)
    for key in todo:
        if outcomes[key].get("error") is None and folder is not None:
            store_entry(folder, key, outcomes[key])
    for ref in model.meshes:  # unreadable meshes stop the robot before anything is written
        error = outcomes[keys[ref]].get("error")
        if error:
            raise RobotError(f"link {ref.link!r}: mesh {ref.reference!r} ({str(ref.path)!r}) "
                             f"{error}; fix or convert the file")
    inputs = {path for _, _, path in model.files} | {ref.path for ref in model.meshes}
    planned = plan_output(model, {ref: outcomes[keys[ref]] for ref in model.meshes}, out)
    clash = sorted(str(name) for name in planned if name.resolve() in inputs | {model.path})
    if clash:  # even with force: an input file is never overwritten
        raise ParameterError(f"output file {clash[0]} is one of the robot's own files; "
                             "choose another output folder")
    from ..io.files import atomic_write_bytes

    for name, data in planned.items():  # the robot file is the last key
        atomic_write_bytes(name, data)
    return RobotReport(model.path, out, model.kind, len(model.links),
                       tuple(rows[ref] for ref in model.meshes), tuple(planned),
                       time.perf_counter() - start)


def _run(todo: list[str], first: dict[str, MeshRef], options: dict, max_hull_vertices,
         jobs: int | None, outcomes: dict, seconds: dict, finish) -> None:
    """Decompose the `todo` meshes, in this process or on a pool; `finish(key)` as each
    ends (largest meshes first, so the pool's tail is short)."""
    order = sorted(todo, key=lambda k: -first[k].path.stat().st_size)
    workers = min(jobs or os.cpu_count() or 1, len(order))
    if workers <= 1:
        for key in order:
            ref = first[key]
            tic = time.perf_counter()
            outcomes[key] = decompose_mesh(str(ref.path), ref.scale, options, max_hull_vertices)
            seconds[key] = time.perf_counter() - tic
            finish(key)
        return
    from ..batch.executors import ProcessPool

    pool = ProcessPool(workers)
    try:
        futures = {pool.submit(decompose_mesh, str(first[k].path), first[k].scale, options,
                               max_hull_vertices): k for k in order}
        pending = set(futures)
        while pending:
            for future in pool.wait_any(pending):
                pending.discard(future)
                key = futures[future]
                outcomes[key] = pool.outcome(future)
                seconds[key] = outcomes[key]["seconds"]
                finish(key)
    finally:
        pool.close()
