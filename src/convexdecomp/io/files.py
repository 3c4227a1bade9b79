"""Files written safely, for every writer: atomically, never over a user's file without
`force`, and values made plain for JSON. Nothing here knows a result or a file format."""

from __future__ import annotations

import os
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ..errors import ParameterError

__all__ = ["atomic_write_bytes", "refuse_existing", "plain", "PARTIAL_MARK"]

#: Temporary files are named ``.NAME.partial-XXXX``: whatever a killed run leaves is
#: recognisable (and removed by ``batch`` on its next start).
PARTIAL_MARK = ".partial-"


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write `data` to a temporary file beside `path`, then rename it into place.

    A reader never sees a half-written file at `path`: it holds the old content or the new.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.parent / f".{path.name}{PARTIAL_MARK}{os.urandom(6).hex()}"
    # os.open with 0o666 applies the umask, as any new file would (mkstemp's are 0o600).
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def plain(value):
    """`value` with numpy scalars and arrays, tuples and mappings turned into plain Python
    (what ``json.dumps`` takes).

    Examples
    --------
    >>> plain({"a": np.float64(1.5), "b": (np.arange(2),)})
    {'a': 1.5, 'b': [[0, 1]]}
    """
    if isinstance(value, dict | MappingProxyType):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


def refuse_existing(path: str | Path, force: bool) -> None:
    """Nothing a user has is overwritten without asking: raise if `path` exists and
    `force` is not given."""
    if Path(path).exists() and not force:
        raise ParameterError(f"{str(path)!r} already exists; pass force=True to overwrite it")
