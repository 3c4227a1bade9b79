"""The data registry's sources, and the maintainer's command that writes ``registry.txt``.

Every file of a set is a byte-identical copy of a file in a public repository at a pinned
commit; a :data:`SOURCES` row maps a folder of the set (``local``) to that repository's
folder (``remote``: ``OWNER/REPO/COMMIT/PATH/``). ``registry.txt`` holds one ``@ SET LOCAL
REMOTE`` line per row, then one ``NAME DIGEST`` line per file: the file is ``LOCAL + NAME``
in the set and ``REMOTE + NAME`` upstream, and DIGEST is its SHA-256 in URL-safe base64
without padding (43 characters instead of 64 hex digits: the registry ships in the
package). ``-`` stands for an empty LOCAL, and a REMOTE of ``-`` marks files shipped in the
package (:data:`BUNDLED`) rather than downloaded.

To rebuild it from local copies of the sets (one sub-folder per set, laid out as
:func:`convexdecomp.data.fetch` lays them out)::

    python -m convexdecomp.data.registry FOLDER [EXTRA_FOLDER ...]

Files missing from FOLDER are looked for in the EXTRA folders (same layout).
"""

from __future__ import annotations

import base64
import hashlib
import sys
from pathlib import Path

__all__ = ["SOURCES", "BUNDLED", "digest", "hex_digest", "write_registry"]

_TRIMESH = "mikedh/trimesh/a513c0e2cfa6dfbd3121a6dfd8ceb002b9ef55d8/models/"
_VHACD = "kmammou/v-hacd/f900e42361491f525262d4825e758845e4969897/app/meshes/"
_COACD = "SarahWeiii/CoACD/c5f4b8368b47c4f10023b1b09a1cbea98e4c1249/examples/"
_MPEG7 = "reddevil0623/MPEG-7_analysis/953b2b3c917d80ba77bf3e92f84363031f4194ab/"
_SITE = "2dshapesstructure/2dshapesstructure.github.io/be912d0493060e65a76002096ecce5700437cdc6/"
_PROCESSING = "2dshapesstructure/dataset-processing/36fbb80f231a8a564a730b8ad7d2787491b2a696/"

#: (set, local folder, remote folder, files): which files of each upstream folder are in
#: the set. Only what the benchmarks read is registered: the shape-structure set leaves out
#: the spectral modes and the 2020 study; ``dataset.mat`` gives each annotation's
#: participant, ``QualityScores.mat`` their quality score.
SOURCES: tuple[tuple[str, str, str, str], ...] = (
    ("mpeg7", "", _MPEG7, "*.gif"),
    ("shape-structure", "JSON/Shapes/", _SITE + "JSON/Shapes/", "*.json"),
    ("shape-structure", "JSON/Annotations/", _SITE + "JSON/Annotations/", "*.json"),
    ("shape-structure", "JSON/Majority/", _SITE + "JSON/Majority/", "*.json"),
    ("shape-structure", "", _PROCESSING, "*.mat"),
    ("meshes", "trimesh/", _TRIMESH, "*"),
    ("meshes", "vhacd/", _VHACD, "*"),
    ("meshes", "coacd/", _COACD, "*"),
    ("polygons", "", "-", "*"),
)
#: Sets shipped inside the package (converted to GeoJSON, so no upstream file is theirs).
BUNDLED = ("polygons",)


def digest(path: Path) -> str:
    """SHA-256 of a file in URL-safe base64 without padding, as ``registry.txt`` writes it.

    Examples
    --------
    >>> import tempfile
    >>> f = Path(tempfile.mkdtemp()) / "empty"
    >>> _ = f.write_bytes(b"")
    >>> digest(f)
    '47DEQpj8HBSa-_TImW-5JCeuQeRkm5NMpJWZG3hSuFU'
    """
    raw = hashlib.sha256(Path(path).read_bytes()).digest()
    return base64.urlsafe_b64encode(raw).decode().rstrip("=")


def hex_digest(encoded: str) -> str:
    """The hexadecimal SHA-256 (what pooch checks) of a registry digest.

    Examples
    --------
    >>> hex_digest('47DEQpj8HBSa-_TImW-5JCeuQeRkm5NMpJWZG3hSuFU')[:16]
    'e3b0c44298fc1c14'
    """
    return base64.urlsafe_b64decode(encoded + "=").hex()


def write_registry(folders: list[Path], out: Path) -> int:
    """Write ``registry.txt`` for the copies under the first of `folders` (later ones fill
    in files the first lacks); returns the number of files registered."""
    lines = ["# convexdecomp data registry: see convexdecomp/data/registry.py for the format"]
    count = 0
    for name, local, remote, pattern in SOURCES:
        first = folders[0] / name / local
        if not first.is_dir():
            raise SystemExit(f"no folder {first}")
        found: dict[str, Path] = {}
        for folder in reversed(folders):  # the first folder's copy wins
            base = folder / name / local
            for p in sorted(base.glob(pattern)) if base.is_dir() else []:
                if p.is_file() and p.name != "SOURCE.md":
                    found[p.name] = p
        lines.append(f"@ {name} {local or '-'} {remote}")
        lines += [f"{n} {digest(p)}" for n, p in sorted(found.items())]
        count += len(found)
    out.write_text("\n".join(lines) + "\n")
    return count


if __name__ == "__main__":
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    target = Path(__file__).with_name("registry.txt")
    n = write_registry([Path(a) for a in sys.argv[1:]], target)
    print(f"{n} files in {target}")  # noqa: T201
