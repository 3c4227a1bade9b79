"""The batch manifest: one JSON line per finished input, appended as results arrive.

Append-only and flushed to disk line by line, so a run killed at any moment leaves every
earlier line intact; a last line cut short by the kill is ignored when read back (and the
next append starts on a fresh line). The newest line of an input wins.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

__all__ = ["Manifest", "DONE", "FAILED", "TIMEOUT"]

DONE, FAILED, TIMEOUT = "done", "failed", "timeout"


class Manifest:
    """Read and append ``manifest.jsonl`` in a batch output folder.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> with Manifest(folder / "manifest.jsonl") as manifest:
    ...     manifest.append({"key": "a", "sha256": "0", "params": {}, "status": "done",
    ...                      "outputs": []})
    >>> Manifest(folder / "manifest.jsonl").finished("a", "0", {}, folder) is not None
    True
    """

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.entries: dict[str, dict[str, Any]] = {}
        self.unreadable_lines = 0
        text = self.path.read_text(encoding="utf-8", errors="replace") if (
            self.path.exists()) else ""
        # A kill mid-line leaves no final newline: the next append must start a fresh line.
        self._needs_newline = bool(text) and not text.endswith("\n")
        for line in text.splitlines():
            if not line.strip():
                continue
            try:
                entry = json.loads(line)
                self.entries[entry["key"]] = entry
            except (json.JSONDecodeError, KeyError, TypeError):
                self.unreadable_lines += 1  # cut short by a kill
        self._owned = {out for e in self.entries.values() for out in e.get("outputs", [])}
        self._handle = None

    def finished(self, key: str, sha256: str, params: dict, folder: Path) -> dict | None:
        """The entry that makes `key` already done, or None if it must be (re)done.

        Done means: status done, same content hash, same parameters, and every output it
        lists still present in `folder`.
        """
        entry = self.entries.get(key)
        if (entry is None or entry.get("status") != DONE or entry.get("sha256") != sha256
                or entry.get("params") != params):
            return None
        if not all((folder / out).is_file() for out in entry.get("outputs", [])):
            return None
        return entry

    def owns(self, relative_output: str) -> bool:
        """Whether some entry lists this output (so rewriting it loses nothing of the user's)."""
        return relative_output in self._owned

    def append(self, entry: dict[str, Any]) -> None:
        """Append one entry and push it to disk before returning."""
        if self._handle is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._handle = open(self.path, "a", encoding="utf-8")  # noqa: SIM115
            if self._needs_newline:
                self._handle.write("\n")
                self._needs_newline = False
        self._handle.write(json.dumps(entry, sort_keys=True) + "\n")
        self._handle.flush()
        os.fsync(self._handle.fileno())
        self.entries[entry["key"]] = entry
        self._owned.update(entry.get("outputs", []))

    def close(self) -> None:
        if self._handle is not None:
            self._handle.close()
            self._handle = None

    def __enter__(self) -> Manifest:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
