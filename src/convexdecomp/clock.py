"""Wall time per stage of an engine run, and its cooperative deadline."""

from __future__ import annotations

import time
from collections.abc import Callable

from .errors import DecompositionTimeout

__all__ = ["Clock"]


class Clock:
    """Accumulates wall time per named stage, and stops the run past its deadline.

    Every stage ends with a lap, so checking the deadline here bounds the overrun by the
    longest single stage (one cover's solve, bounded by its node limit).
    """

    def __init__(self, deadline: float | None = None):
        self.totals: dict[str, float] = {}
        self.deadline = deadline
        self._last = time.perf_counter()

    def lap(self, name: str) -> None:
        now = time.perf_counter()
        self.totals[name] = self.totals.get(name, 0.0) + now - self._last
        self._last = now
        self.check(name)

    def check(self, stage: str) -> None:
        if self.deadline is not None and time.perf_counter() > self.deadline:
            raise DecompositionTimeout(
                f"stopped in the {stage!r} stage: the decomposition ran past its timeout")

    def checker(self, stage: str) -> Callable[[], None] | None:
        """The deadline check of `stage` for the compiled core to call between its steps,
        or None without a deadline (the core then calls nothing)."""
        if self.deadline is None:
            return None
        return lambda: self.check(stage)
