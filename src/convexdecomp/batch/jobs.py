"""The work of one input, as a pure function of bytes: what a pool or Dask worker runs.

The worker gets the input's bytes and returns the outputs' bytes, so it needs no access to
the client's disk (a Dask cluster need not share a file system with it); writing and the
manifest stay with the one process that owns the output folder.
"""

from __future__ import annotations

import shutil
import tempfile
import time
import traceback
from pathlib import Path
from typing import Any

from ..errors import ConvexDecompError, DecompositionTimeout
from .manifest import DONE, FAILED, TIMEOUT

__all__ = ["run_job"]


def run_job(name: str, data: bytes, options: dict[str, Any], formats: tuple[str, ...],
            timeout: float | None = None) -> dict[str, Any]:
    """Decompose one input given as bytes; never raises.

    Parameters
    ----------
    name : str
        The input's file name (its suffix tells the format).
    data : bytes
        The file's content.
    options : dict
        Keyword arguments of :func:`convexdecomp.decompose`.
    formats : tuple of str
        Output formats, names as ``batch -f`` takes them, e.g. ``("json", "svg", "labels")``.
    timeout : float, optional
        Seconds allowed to the decomposition.

    Returns
    -------
    dict
        ``status`` (done, failed or timeout), ``error`` (one line or None), ``outputs``
        (format name -> bytes), ``parts``, ``seconds``, ``peak_mb`` (the worker
        process's peak resident memory so far).

    Examples
    --------
    >>> out = run_job("square.wkt", b"POLYGON ((0 0, 1 0, 1 1, 0 1, 0 0))", {}, ("json",))
    >>> out["status"], out["parts"], sorted(out["outputs"])
    ('done', 1, ['json'])
    >>> run_job("empty.png", b"", {}, ("json",))["status"]
    'failed'
    """
    from ..api import decompose
    from ..io.writers import render
    from ..memory import peak_memory_mb

    start = time.perf_counter()
    record: dict[str, Any] = {"status": DONE, "error": None, "outputs": {}, "parts": None}
    folder = tempfile.mkdtemp(prefix="convexdecomp-job-")
    path = Path(folder) / Path(name).name

    def message(exc: Exception) -> str:  # name the input, not the worker's temporary copy
        return str(exc).replace(str(path), name).splitlines()[0] if str(exc) else ""

    try:
        path.write_bytes(data)
        result = decompose(path, timeout=timeout, **options)
        # render() names formats by suffix (".json"), and the label image "labels"
        record["outputs"] = {fmt: render(result, fmt if fmt == "labels" else f".{fmt}")
                             for fmt in formats}
        record["parts"] = len(result.parts)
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
