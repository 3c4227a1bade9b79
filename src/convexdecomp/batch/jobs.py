"""The work of one input, as a pure function of bytes: what a pool or Dask worker runs.

The worker gets the input's bytes and returns the outputs' bytes, so it needs no access to
the client's disk (a Dask cluster need not share a file system with it); writing and the
manifest stay with the one process that owns the output folder.
"""

from __future__ import annotations

import inspect
import shutil
import tempfile
import time
import traceback
from pathlib import Path
from typing import Any

from ..errors import ConvexDecompError, DecompositionTimeout, ParameterError
from ..io.readers import is_solid_input
from .formats import PLANAR_FORMATS, SOLID_FORMATS, SUFFIX
from .manifest import DONE, FAILED, TIMEOUT

__all__ = ["run_job", "option_names"]


def option_names() -> dict[str, Any]:
    """Every option a batch passes on, with its default: those of
    :func:`~convexdecomp.planar.api.decompose_planar` and of
    :func:`~convexdecomp.decompose_solid`, and ``max_hull_vertices``."""
    from ..planar.api import decompose_planar
    from ..solid.api import decompose_solid

    names: dict[str, Any] = {}
    for function in (decompose_planar, decompose_solid):
        for name, parameter in inspect.signature(function).parameters.items():
            if parameter.kind is parameter.KEYWORD_ONLY and name != "timeout":
                names.setdefault(name, parameter.default)
    names["max_hull_vertices"] = None
    return names


def run_job(name: str, data: bytes, options: dict[str, Any], formats: tuple[str, ...],
            timeout: float | None = None) -> dict[str, Any]:
    """Decompose one input given as bytes; never raises.

    Parameters
    ----------
    name : str
        The input's file name (its suffix tells the format, and the engine).
    data : bytes
        The file's content.
    options : dict
        Options of either engine (:func:`option_names`); each input takes those of its
        own.
    formats : tuple of str
        Output formats, names as ``batch -f`` takes them, e.g. ``("json", "svg", "obj")``;
        each input is written in those its kind has.
    timeout : float, optional
        Seconds allowed to the decomposition.

    Returns
    -------
    dict
        ``status`` (done, failed or timeout), ``error`` (one line or None), ``outputs``
        (what follows the input's key in each output file's name -> bytes), ``parts``,
        ``seconds``, ``peak_mb`` (the worker process's peak resident memory so far).

    Examples
    --------
    >>> out = run_job("square.wkt", b"POLYGON ((0 0, 1 0, 1 1, 0 1, 0 0))", {}, ("json",))
    >>> out["status"], out["parts"], sorted(out["outputs"])
    ('done', 1, ['.json'])
    >>> run_job("empty.png", b"", {}, ("json",))["status"]
    'failed'
    """
    from ..memory import peak_memory_mb

    start = time.perf_counter()
    record: dict[str, Any] = {"status": DONE, "error": None, "outputs": {}, "parts": None}
    folder = Path(tempfile.mkdtemp(prefix="convexdecomp-job-"))
    path = folder / Path(name).name

    def message(exc: Exception) -> str:  # name the input, not the worker's temporary copy
        return str(exc).replace(str(path), name).splitlines()[0] if str(exc) else ""

    try:
        path.write_bytes(data)
        if is_solid_input(path):
            record["outputs"], record["parts"] = _solid(path, options, formats, timeout)
        else:
            record["outputs"], record["parts"] = _planar(path, options, formats, timeout)
    except DecompositionTimeout as exc:
        record.update(status=TIMEOUT, error=message(exc))
    except ConvexDecompError as exc:
        record.update(status=FAILED, error=message(exc))
    except Exception as exc:  # a bug or a library failure: record it, keep the batch going
        where = traceback.extract_tb(exc.__traceback__)[-1]
        record.update(status=FAILED, error=f"internal error {type(exc).__name__}: "
                      f"{message(exc)} (at {Path(where.filename).name}:{where.lineno}; "
                      "please report it)")
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    record["seconds"] = time.perf_counter() - start
    record["peak_mb"] = peak_memory_mb()  # the worker's high-water mark so far
    return record


def _own(options: dict[str, Any], function) -> dict[str, Any]:
    """The options `function` takes, at the values given."""
    taken = inspect.signature(function).parameters
    return {k: v for k, v in options.items() if k in taken and k != "timeout"}


def _formats_of(formats, kind_formats, kind: str) -> list[str]:
    mine = [f for f in formats if f in kind_formats]
    if not mine:
        raise ParameterError(f"none of the formats {', '.join(formats)} is one a {kind} "
                             f"input has; add one of {', '.join(kind_formats)} (-f)")
    return mine


def _planar(path: Path, options, formats, timeout):
    from ..io.writers import render
    from ..planar.api import decompose_planar

    mine = _formats_of(formats, PLANAR_FORMATS, "2D")
    result = decompose_planar(path, timeout=timeout, **_own(options, decompose_planar))
    # render() names formats by suffix (".json"), and the label image "labels"
    outputs = {SUFFIX[fmt]: render(result, fmt if fmt == "labels" else f".{fmt}")
               for fmt in mine}
    return outputs, len(result.parts)


def _solid(path: Path, options, formats, timeout):
    """A mesh, grid or point set: its files are written by the 3D exporter into a scratch
    folder under the input's own name (URDF and MJCF refer to their mesh folder by it),
    then read back as bytes."""
    from ..io.readers import MESH_SUFFIXES
    from ..solid.api import decompose_solid
    from ..solid.exports import write_solid_output
    from ..solid.hull_simplify import simplify_hull
    from ..solid.voxels import load_mesh

    mine = _formats_of(formats, SOLID_FORMATS, "3D")
    mesh = load_mesh(path) if path.suffix.lower() in MESH_SUFFIXES else None
    result = decompose_solid(path if mesh is None else mesh, timeout=timeout,
                             **_own(options, decompose_solid))
    if options.get("max_hull_vertices") is not None:
        result = result.with_hulls([simplify_hull(h, options["max_hull_vertices"])
                                    for h in result.hulls])
    scratch = path.parent / "out"
    scratch.mkdir()
    stem = path.stem
    for fmt in mine:
        target = scratch / (stem + SUFFIX[fmt])
        write_solid_output(result, str(target) + ("/" if fmt == "hulls" else ""),
                           visual=mesh, force=True)
    outputs = {}
    for file in sorted(p for p in scratch.rglob("*") if p.is_file()):
        outputs[file.relative_to(scratch).as_posix()[len(stem):]] = file.read_bytes()
    return outputs, result.n_parts
