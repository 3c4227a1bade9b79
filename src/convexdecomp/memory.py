"""A memory budget, checked before the large arrays whose size is known in advance.

A voxel grid, a cell graph, a distance transform or a matrix of pairs against chords has
a size that follows from numbers known before it is allocated. Checking that size
against a budget turns "the machine swaps, then the run is killed" into a one-line error
that names the array and the option that changes it. The budget holds for the
decomposition run inside :func:`memory_budget` (a context variable, so concurrent runs
in threads and worker processes each have their own).

Examples
--------
>>> with memory_budget(10**6):
...     try:
...         check_memory(10**9, "a grid of 1000^3 bytes", "raise epsilon")
...     except MemoryBudgetError as error:
...         print(error)  # doctest: +NORMALIZE_WHITESPACE
a grid of 1000^3 bytes needs about 1.0 GB, more than the memory budget of 1.0 MB; raise
epsilon, or raise the budget (--max-memory, max_memory=)
"""

from __future__ import annotations

import os
import re
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path

from .errors import ConvexDecompError, ParameterError

__all__ = ["MemoryBudgetError", "memory_budget", "check_memory", "current_budget",
           "default_budget",
           "parse_memory", "peak_memory_mb", "format_bytes", "DEFAULT_FRACTION"]

#: Share of the machine's physical memory a run may plan to use by default.
DEFAULT_FRACTION = 0.5

_budget: ContextVar[int | None] = ContextVar("convexdecomp_memory_budget", default=None)


class MemoryBudgetError(ConvexDecompError, MemoryError):
    """An array the run needs is larger than the memory budget."""


def machine_memory() -> int:
    """Physical memory of this machine in bytes (8 GB where the system does not say)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return 8 * 1024**3


def default_budget() -> int:
    """The budget when none is given: half of the machine's physical memory."""
    return int(DEFAULT_FRACTION * machine_memory())


@contextmanager
def memory_budget(limit: int | None = None) -> Iterator[int]:
    """Run the body under a budget of `limit` bytes (default :func:`default_budget`)."""
    limit = default_budget() if limit is None else int(limit)
    token = _budget.set(limit)
    try:
        yield limit
    finally:
        _budget.reset(token)


def current_budget() -> int:
    """The budget in force: the innermost :func:`memory_budget`, else the default."""
    limit = _budget.get()
    return default_budget() if limit is None else limit


def check_memory(nbytes: float, what: str, remedy: str) -> None:
    """Raise :class:`MemoryBudgetError` if `nbytes` exceed the current budget.

    Parameters
    ----------
    nbytes : float
        Planned size of the allocation.
    what : str
        The array, as the user can recognise it ("the voxel grid (800 x 800 x 800)").
    remedy : str
        What lowers it ("raise epsilon or lower --resolution").
    """
    limit = current_budget()
    if nbytes > limit:
        raise MemoryBudgetError(
            f"{what} needs about {format_bytes(nbytes)}, more than the memory budget of "
            f"{format_bytes(limit)}; {remedy}, or raise the budget (--max-memory, "
            "max_memory=)")


def format_bytes(nbytes: float) -> str:
    """``1.5 GB``, ``320.0 MB``: decimal units, one decimal.

    Examples
    --------
    >>> format_bytes(3.2e9), format_bytes(12e6)
    ('3.2 GB', '12.0 MB')
    """
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if nbytes >= size:
            return f"{nbytes / size:.1f} {unit}"
    return f"{int(nbytes)} B"


def parse_memory(text: str | int | float) -> int:
    """Bytes from ``"4G"``, ``"512MB"``, ``"2.5 GB"`` or a plain number of bytes.

    Examples
    --------
    >>> parse_memory("4G"), parse_memory("512 MB"), parse_memory(1000)
    (4000000000, 512000000, 1000)
    """
    if isinstance(text, int | float) and not isinstance(text, bool):
        value = float(text)
    else:
        match = re.fullmatch(r"\s*([0-9]*\.?[0-9]+)\s*([kKmMgGtT]?)[bB]?\s*", str(text))
        if not match:
            raise ParameterError(f"max_memory {text!r} is not a size; write it as 4G, "
                                 "512M or a number of bytes")
        scale = {"": 1, "k": 1e3, "m": 1e6, "g": 1e9, "t": 1e12}[match.group(2).lower()]
        value = float(match.group(1)) * scale
    if not value > 0:
        raise ParameterError(f"max_memory must be positive, got {text!r}")
    return int(value)


def peak_memory_mb() -> float:
    """Peak resident memory of this process so far, in MB (the high-water mark: it
    includes what ran before in the same process).

    Linux's ``VmHWM`` where there is one (getrusage's figure there survives ``exec``, so
    a child started from a big parent would report the parent's), else getrusage.
    """
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return round(int(line.split()[1]) * 1024 / 1e6, 1)
    except OSError:
        pass
    try:
        import resource
    except ImportError:  # Windows
        return float("nan")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # bytes on macOS, KiB else
    return round(peak * (1 if sys.platform == "darwin" else 1024) / 1e6, 1)
