"""Worker threads for the 3D engine's independent measures (plane tries, hull checks,
hull joins): their loops (the compiled measure, Qhull, numpy) release the interpreter
lock, so a second core runs a second try.

Every use collects results in the order of its inputs, and each task is a function of
its input alone, so the answer does not depend on the number of threads or on timing.

Examples
--------
>>> thread_map(lambda x: x * x, [1, 2, 3])
[1, 4, 9]
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

__all__ = ["THREADS", "share_cores", "thread_map", "workers"]

T = TypeVar("T")
R = TypeVar("R")

#: Worker threads (the cores this process may use, at most 4); 1 runs every task on the
#: calling thread.
THREADS = min(4, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
              else os.cpu_count() or 1)

_POOL: ThreadPoolExecutor | None = None


def workers() -> ThreadPoolExecutor:
    """The shared thread pool, made on first use (a forked child, whose copy has no
    threads, makes its own)."""
    global _POOL
    if _POOL is None:
        _POOL = ThreadPoolExecutor(THREADS, thread_name_prefix="convexdecomp")
    return _POOL


def thread_map(function: Callable[[T], R], items: Iterable[T]) -> list[R]:
    """``list(map(function, items))``, on the worker threads when there are several."""
    items = list(items)
    if THREADS <= 1 or len(items) <= 1:
        return [function(item) for item in items]
    return list(workers().map(function, items))


def share_cores(processes: int) -> None:
    """In one of `processes` worker processes of a batch: its share of the cores, so
    that the processes' threads do not outnumber them."""
    global THREADS
    THREADS = max(1, THREADS // max(1, processes))


def _forget_pool() -> None:
    global _POOL
    _POOL = None


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_pool)
