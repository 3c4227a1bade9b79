"""The batch loop: :func:`run_batch` owns the output folder: workers (a process pool, or
Dask) turn input bytes into output bytes (:mod:`.jobs`); this process writes each output
atomically, appends the manifest line, and shows progress. A second run with the same
inputs and parameters skips what is done, so a killed run resumes where it stopped.
"""

from __future__ import annotations

import inspect
from collections import deque
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, TextIO

from ..errors import ParameterError
from ..io.files import PARTIAL_MARK, atomic_write_bytes
from ..options import check_options
from ..version import __version__
from .executors import WorkerLost, open_executor
from .formats import FORMATS, output_name
from .inputs import BatchInput, collect_inputs, sha256_of
from .jobs import option_names, run_job
from .manifest import DONE, FAILED, TIMEOUT, Manifest
from .progress import Progress

__all__ = ["run_batch", "BatchSummary"]

MANIFEST = "manifest.jsonl"


@dataclass
class BatchSummary:
    """What a batch did; ``ok`` is False when any input failed or timed out."""

    total: int
    counts: dict[str, int]
    skipped: int
    failures: list[tuple[str, str]] = field(default_factory=list)  # (input, error)
    table: str = ""
    peak_mb: float = 0.0  # the largest peak resident memory of a worker

    @property
    def ok(self) -> bool:
        return not self.failures


def run_batch(
    inputs: list[str],
    out: str | Path,
    *,
    options: dict[str, Any] | None = None,
    formats: tuple[str, ...] = ("json",),
    workers: int | None = None,
    scheduler: str | None = None,
    timeout: float | None = None,
    force: bool = False,
    stream: TextIO | None = None,
) -> BatchSummary:
    """Decompose every input into `out`, skipping what an earlier run already finished.

    Parameters
    ----------
    inputs : list of str
        Files, folders (searched recursively for images and vector files) or glob patterns.
    out : path
        Output folder. Each input's outputs keep its relative path; ``manifest.jsonl``
        records every input's status.
    options : dict
        Keyword arguments of :func:`convexdecomp.decompose` (epsilon, directions, ...).
    formats : tuple of str
        Among ``FORMATS`` (:mod:`convexdecomp.batch.formats`); each input is written in
        those its kind has (2D or 3D), so one batch can take a folder of both.
    workers : int, optional
        Worker processes (default: the number of cores); with ``scheduler="local"`` the
        LocalCluster's workers.
    scheduler : str, optional
        ``"local"`` for a Dask LocalCluster, or a Dask scheduler address
        (``tcp://host:8786``). Default: a local process pool.
    timeout : float, optional
        Seconds allowed to each input; past it the input is recorded as timed out.
    force : bool
        Overwrite output files the manifest does not know (files of the user's).
    stream : text stream
        Where progress goes (default stderr).

    Returns
    -------
    BatchSummary

    Examples
    --------
    >>> import io, tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> (folder / "in").mkdir()
    >>> _ = (folder / "in" / "square.wkt").write_text("POLYGON ((0 0, 1 0, 1 1, 0 1, 0 0))")
    >>> summary = run_batch([str(folder / "in")], folder / "out", workers=1,
    ...                     stream=io.StringIO())
    >>> summary.counts["done"], (folder / "out" / "square.json").is_file()
    (1, True)
    """
    options = _full_options(options or {})
    checked = inspect.signature(check_options).parameters
    check_options(**{k: v for k, v in options.items() if k in checked}, timeout=timeout)
    formats = tuple(dict.fromkeys(f.lower().lstrip(".") for f in formats))
    unknown = [f for f in formats if f not in FORMATS]
    if unknown or not formats:
        raise ParameterError(f"format {', '.join(unknown) or '(none)'} is not known; choose "
                             f"from {', '.join(FORMATS)}")
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"--out {str(out)!r} is a file; give a folder")
    out.mkdir(parents=True, exist_ok=True)
    _remove_partials(out)
    manifest = Manifest(out / MANIFEST)
    items = collect_inputs(inputs, exclude=lambda path: _is_output(path, out, manifest))
    params = {"options": options, "formats": list(formats)}

    todo, skipped, conflicts = [], 0, []
    for item in items:
        try:
            data = item.path.read_bytes()
        except OSError as exc:
            todo.append(_Job(item, error=f"cannot read the file: {exc.strerror or exc}"))
            continue
        sha = sha256_of(data)
        if manifest.finished(item.key, sha, params, out) is not None:
            skipped += 1
            continue
        for fmt in formats:
            name = output_name(item.key, fmt)
            if (out / name).exists() and not manifest.owns(name):
                conflicts.append(name)
        todo.append(_Job(item, data, sha))
    if conflicts and not force:
        raise ParameterError(
            f"{len(conflicts)} output file(s) in {str(out)!r} exist but no earlier batch "
            f"wrote them (e.g. {conflicts[0]}); pass --force to overwrite them")

    progress = Progress(len(items), skipped, stream=stream)
    failures: list[tuple[str, str]] = []
    executor = open_executor(workers, scheduler)
    try:
        with manifest:
            for item, record, attempts in _run(executor, todo, options, formats, timeout):
                entry = _record(item, record, attempts, params, out)
                manifest.append(entry)
                if entry["status"] != DONE:
                    failures.append((str(item.path), entry["error"]))
                progress.finished(entry["status"], entry.get("parts"), entry["seconds"],
                                  entry.get("peak_mb"))
    except BaseException:
        executor.close(cancel=True)
        progress.close()
        raise
    executor.close()
    progress.close()
    counts = {status: progress.counts[status] for status in (DONE, FAILED, TIMEOUT)}
    return BatchSummary(len(items), counts, skipped, failures, progress.summary(),
                        progress.peak_mb)


def _full_options(options: dict[str, Any]) -> dict[str, Any]:
    """`options` with every other option of the two engines at its default, so the same
    run asked for in two ways (API or CLI, default given or not) has the same parameters."""
    full = option_names()
    unknown = sorted(set(options) - set(full))
    if unknown:
        raise ParameterError(f"unknown option {unknown[0]!r}; a batch takes "
                             f"{', '.join(sorted(full))}")
    full.update(options)
    return full


@dataclass
class _Job:
    """One input to run: its bytes and their hash, or why it could not be read."""

    item: BatchInput
    data: bytes | None = None
    sha256: str | None = None
    error: str | None = None


def _run(executor, todo: list[_Job], options, formats, timeout, job=run_job):
    """Yield (item, record, attempts) as jobs finish; at most a few jobs wait per slot.

    When a worker dies, every job running beside it is lost too, and which one killed it
    is unknown. So the lost jobs are run again one at a time, alone: one that dies alone
    is the culprit and is recorded as failed; the others finish normally.
    """
    queue = []
    for work in todo:
        if work.error is not None:  # unreadable: nothing to send anywhere
            yield work.item, {"status": FAILED, "error": work.error, "outputs": {},
                              "seconds": 0.0}, 0
        else:
            queue.append(work)
    queue.reverse()  # pop() from the end keeps the sorted order
    suspects: deque[tuple[_Job, int]] = deque()
    pending: dict[Any, tuple[_Job, int, bool]] = {}
    window = 2 * executor.slots + 2

    def submit(work: _Job, attempts: int, alone: bool) -> None:
        future = executor.submit(job, work.item.path.name, work.data, options, formats,
                                 timeout)
        pending[future] = (work, attempts, alone)

    while queue or pending or suspects:
        if suspects:
            if not pending:
                work, attempts = suspects.popleft()
                submit(work, attempts + 1, True)
        else:
            while queue and len(pending) < window:
                submit(queue.pop(), 1, False)
        for future in executor.wait_any(pending):
            work, attempts, alone = pending.pop(future)
            try:
                record = executor.outcome(future)
            except WorkerLost as exc:
                if not alone:
                    suspects.append((work, attempts))
                    continue
                record = {"status": FAILED, "error": f"{exc}, also when run alone",
                          "outputs": {}, "seconds": 0.0}
            record["sha256"] = work.sha256
            yield work.item, record, attempts


def _record(item: BatchInput, record: dict, attempts: int, params: dict, out: Path) -> dict:
    """Write the outputs of one finished job, and return its manifest entry."""
    written = []
    for suffix, data in record.get("outputs", {}).items():
        name = item.key + suffix
        try:
            atomic_write_bytes(out / name, data)
        except OSError as exc:
            record = {**record, "status": FAILED,
                      "error": f"cannot write {name}: {exc.strerror or exc}"}
            break
        written.append(name)
    return {
        "key": item.key,
        "input": str(item.path),
        "sha256": record.get("sha256"),
        "params": params,
        "status": record["status"],
        "error": record.get("error"),
        "outputs": written if record["status"] == DONE else [],
        "parts": record.get("parts"),
        "seconds": round(float(record.get("seconds", 0.0)), 4),
        "peak_mb": record.get("peak_mb"),
        "attempts": attempts,
        "version": __version__,
        "finished_at": datetime.now(UTC).isoformat(timespec="seconds"),
    }


def _remove_partials(out: Path) -> None:
    """Delete temporary files a killed run left (``.NAME.partial-XXXX``, ours only)."""
    for path in out.rglob(f".*{PARTIAL_MARK}*"):
        if path.is_file():
            path.unlink(missing_ok=True)


def _is_output(path: Path, out: Path, manifest: Manifest) -> bool:
    """Whether `path` is the manifest or an output an earlier batch wrote into `out`
    (so that `--out` may be, or lie inside, an input folder)."""
    try:
        relative = path.resolve().relative_to(out.resolve()).as_posix()
    except ValueError:
        return False
    return relative == MANIFEST or manifest.owns(relative)
