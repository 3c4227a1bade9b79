"""Many inputs in one run: ``convexdecomp batch`` and :func:`run_batch`.

The loop owns the output folder: workers (a process pool, or Dask) turn input bytes into
output bytes (:mod:`.jobs`); this process writes each output atomically, appends the
manifest line, and shows progress. A second run with the same inputs and parameters skips
what is done, so a killed run resumes where it stopped.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import lazy_names
from .formats import FORMATS, output_name

__all__ = ["run_batch", "BatchSummary", "FORMATS", "output_name"]

# Start-up budget: the command line reads FORMATS to build its parser; the loop (process
# pools, Dask, the manifest) is imported on first use (PEP 562), as the package's names are.
_LAZY = {"run_batch": ".run", "BatchSummary": ".run"}

if TYPE_CHECKING:
    from .run import BatchSummary, run_batch


__getattr__, __dir__ = lazy_names(__name__, _LAZY, __all__)
