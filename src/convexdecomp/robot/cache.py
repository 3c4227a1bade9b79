"""A content-addressed cache of decomposed meshes, on disk.

The key is a hash of the mesh file's bytes, its scale, the decomposition options and
the library's version, never of its path: a mesh renamed or moved, or shared by two
robots, is found again; a mesh whose bytes or options changed is decomposed anew. An
entry is one JSON file (the colliders' exact numbers, so a cached run writes the very
bytes a fresh one does), written atomically, so a killed run leaves no torn entry.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

from ..io.files import atomic_write_bytes
from ..version import __version__

__all__ = ["CACHE_VARIABLE", "default_cache_folder", "mesh_key", "load_entry", "store_entry"]

#: Environment variable that moves the cache (``--cache DIR`` moves it for one run).
CACHE_VARIABLE = "CONVEXDECOMP_ROBOT_CACHE"


def default_cache_folder() -> Path:
    """``$CONVEXDECOMP_ROBOT_CACHE``, else ``$XDG_CACHE_HOME/convexdecomp/robot``, else
    ``~/.cache/convexdecomp/robot``.

    Examples
    --------
    >>> os.environ[CACHE_VARIABLE] = "/tmp/robot-cache"
    >>> default_cache_folder()
    PosixPath('/tmp/robot-cache')
    >>> del os.environ[CACHE_VARIABLE]
    """
    if os.environ.get(CACHE_VARIABLE):
        return Path(os.environ[CACHE_VARIABLE]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "convexdecomp" / "robot"


def mesh_key(digest: str, scale, options: dict[str, Any]) -> str:
    """The cache key of a mesh (`digest`: SHA-256 of its bytes) at `scale` with `options`.

    Examples
    --------
    >>> a = mesh_key("ab" * 32, (1, 1, 1), {"epsilon": 0.06})
    >>> a == mesh_key("ab" * 32, (1.0, 1.0, 1.0), {"epsilon": 0.06}), len(a)
    (True, 64)
    >>> a == mesh_key("ab" * 32, (1, 1, 2), {"epsilon": 0.06})
    False
    """
    text = json.dumps({"mesh": digest, "scale": [float(s) for s in scale],
                       "options": options, "version": __version__}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def _entry(folder: Path, key: str) -> Path:
    return Path(folder) / key[:2] / f"{key}.json"


def load_entry(folder: Path, key: str) -> dict[str, Any] | None:
    """The stored outcome for `key`, or None (absent, or unreadable: then it is redone)."""
    try:
        return json.loads(_entry(folder, key).read_bytes())
    except (OSError, ValueError):
        return None


def store_entry(folder: Path, key: str, outcome: dict[str, Any]) -> None:
    """Store `outcome` under `key` (a cache that cannot be written is skipped, not fatal:
    the run's output does not depend on it)."""
    try:
        atomic_write_bytes(_entry(folder, key), json.dumps(outcome).encode())
    except OSError:
        pass
