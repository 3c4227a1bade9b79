"""Which files a batch works on, and where each one's outputs go."""

from __future__ import annotations

import glob
import hashlib
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..io.readers import IMAGE_SUFFIXES, SOLID_SUFFIXES, VECTOR_SUFFIXES

__all__ = ["BatchInput", "collect_inputs", "sha256_of", "INPUT_SUFFIXES"]

#: Suffixes a folder is searched for (files named directly are taken whatever they end in,
#: so a wrong one is reported as a failed input rather than silently skipped).
INPUT_SUFFIXES = tuple(IMAGE_SUFFIXES) + tuple(VECTOR_SUFFIXES) + tuple(SOLID_SUFFIXES)


@dataclass(frozen=True)
class BatchInput:
    """One input file and its key: the relative path its outputs are written under."""

    path: Path
    key: str  # posix relative path without suffix, e.g. "camel/camel-1"


def collect_inputs(specs: list[str], exclude=None) -> list[BatchInput]:
    """Expand files, folders (recursed) and glob patterns into a sorted list of inputs.

    A folder's files keep their path relative to that folder; a file or a glob match keeps
    its path relative to the working directory when it lies below it, else its name.
    Paths for which ``exclude(path)`` is true are left out (a batch's own outputs).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> root = pathlib.Path(tempfile.mkdtemp())
    >>> for name in ["a/x.png", "a/b/y.gif", "a/notes.txt"]:
    ...     (root / name).parent.mkdir(parents=True, exist_ok=True)
    ...     _ = (root / name).write_bytes(b"")
    >>> [item.key for item in collect_inputs([str(root / "a")])]
    ['b/y', 'x']
    """
    found: dict[Path, BatchInput] = {}
    for spec in specs:
        path = Path(spec)
        if path.is_dir():
            files = sorted(p for p in path.rglob("*")
                           if p.is_file() and p.suffix.lower() in INPUT_SUFFIXES
                           and not p.name.startswith("."))
            items = [BatchInput(p, p.relative_to(path).with_suffix("").as_posix())
                     for p in files]
        elif path.is_file():
            items = [BatchInput(path, _relative_key(path))]
        else:
            matches = sorted(Path(m) for m in glob.glob(spec, recursive=True))
            matches = [m for m in matches if m.is_file()]
            if not matches:
                raise InputError(f"input {spec!r}: no such file or folder, and no file "
                                 "matches it as a pattern")
            items = [BatchInput(m, _relative_key(m)) for m in matches]
        for item in items:
            if exclude is None or not exclude(item.path):
                found.setdefault(item.path.resolve(), item)
    inputs = sorted(found.values(), key=lambda item: item.key)
    clashes: dict[str, list[str]] = {}
    for item in inputs:
        clashes.setdefault(item.key, []).append(str(item.path))
    clashes = {k: v for k, v in clashes.items() if len(v) > 1}
    if clashes:
        key, paths = next(iter(clashes.items()))
        raise InputError(f"inputs {' and '.join(paths)} would write the same outputs "
                         f"({key}.*); give their common folder instead, or rename one")
    return inputs


def _relative_key(path: Path) -> str:
    try:
        relative = path.resolve().relative_to(Path.cwd().resolve())
    except ValueError:
        relative = Path(path.name)
    return relative.with_suffix("").as_posix()


def sha256_of(data: bytes) -> str:
    """Hex SHA-256 of `data` (the manifest's content hash)."""
    return hashlib.sha256(data).hexdigest()
