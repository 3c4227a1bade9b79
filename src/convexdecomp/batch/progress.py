"""Progress of a batch: a live bar on a terminal, plain periodic lines otherwise, and the
final summary table."""

from __future__ import annotations

import statistics
import sys
import time
from collections import Counter
from typing import TextIO

from .manifest import DONE, FAILED, TIMEOUT

__all__ = ["Progress"]


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    hours, rest = divmod(seconds, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{hours}h{minutes:02d}m{secs:02d}s" if hours else f"{minutes}m{secs:02d}s"


class Progress:
    """Counts finished inputs and shows them.

    On a terminal the bar is tqdm's (rate and ETA); elsewhere (CI logs, files) a plain
    line is printed every `interval` seconds, so logs stay readable.

    Examples
    --------
    >>> import io
    >>> out = io.StringIO()
    >>> progress = Progress(total=2, skipped=1, stream=out, interval=0)
    >>> progress.finished("done", parts=3, seconds=0.5)
    >>> out.getvalue().split(",")[0]
    'batch: 2/2 (100 %)'
    """

    def __init__(self, total: int, skipped: int = 0, *, stream: TextIO | None = None,
                 interval: float = 10.0, unit: str = "shape"):
        self.total, self.skipped = total, skipped
        self.stream = stream if stream is not None else sys.stderr
        self.interval = interval
        self.counts: Counter[str] = Counter()
        self.parts: list[int] = []
        self.seconds: list[float] = []
        self.peak_mb = 0.0
        self.start = self._last_line = time.monotonic()
        self._bar = None
        if getattr(self.stream, "isatty", lambda: False)():
            from tqdm import tqdm

            self._bar = tqdm(total=total, initial=skipped, unit=unit, file=self.stream,
                             dynamic_ncols=True, smoothing=0.1)

    @property
    def count(self) -> int:
        return self.skipped + sum(self.counts.values())

    def finished(self, status: str, parts: int | None, seconds: float,
                 peak_mb: float | None = None) -> None:
        """Record one input's end (`peak_mb`: its worker's peak memory so far)."""
        self.counts[status] += 1
        if peak_mb is not None:
            self.peak_mb = max(self.peak_mb, float(peak_mb))
        self.seconds.append(seconds)
        if parts is not None:
            self.parts.append(parts)
        if self._bar is not None:
            self._bar.update(1)
            bad = self.counts[FAILED] + self.counts[TIMEOUT]
            if bad:
                self._bar.set_postfix(failed=bad, refresh=False)
            return
        now = time.monotonic()
        if now - self._last_line >= self.interval or self.count == self.total:
            self._last_line = now
            self.stream.write(self._line(now) + "\n")
            self.stream.flush()

    def _line(self, now: float) -> str:
        ran = sum(self.counts.values())
        elapsed = now - self.start
        rate = ran / elapsed if elapsed > 0 else 0.0
        left = self.total - self.count
        eta = _duration(left / rate) if rate > 0 else "?"
        bad = self.counts[FAILED] + self.counts[TIMEOUT]
        return (f"batch: {self.count}/{self.total} ({100 * self.count / max(self.total, 1):.0f}"
                f" %), {bad} failed, {rate:.2f} shapes/s, ETA {eta}")

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()

    def summary(self) -> str:
        """The final table: done, skipped, failed, timed out, parts, time per shape, the
        largest peak memory of a worker."""
        elapsed = time.monotonic() - self.start
        ran = sum(self.counts.values())
        rows = [
            ("inputs", f"{self.total}"),
            ("done", f"{self.counts[DONE]}"),
            ("skipped (already done)", f"{self.skipped}"),
            ("failed", f"{self.counts[FAILED]}"),
            ("timed out", f"{self.counts[TIMEOUT]}"),
            ("parts, mean", f"{statistics.fmean(self.parts):.2f}" if self.parts else "-"),
            ("seconds per shape, median", f"{statistics.median(self.seconds):.3f}"
             if self.seconds else "-"),
            ("peak memory of a worker, MB", f"{self.peak_mb:.0f}" if self.peak_mb else "-"),
            ("wall time", _duration(elapsed)),
            ("shapes per second", f"{ran / elapsed:.2f}" if elapsed > 0 and ran else "-"),
        ]
        width = max(len(name) for name, _ in rows)
        return "\n".join(f"{name:<{width}}  {value:>10}" for name, value in rows)
