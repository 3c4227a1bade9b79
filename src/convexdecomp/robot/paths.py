"""Mesh references of a robot file resolved as the robot's own users resolve them.

``package://NAME/rest`` is looked up, in this order, in the folders given with
``--package NAME=DIR`` (a user who names a folder means it), the ancestors of the robot
file (an ancestor called NAME or holding a ``package.xml`` whose ``<name>`` is NAME, or a
folder NAME beside one: a ROS workspace's ``src/``), then ``ROS_PACKAGE_PATH``.
``file://`` URIs and absolute paths are taken as they are, anything else relative to a
base folder (the URDF's folder, or the MJCF's ``meshdir``).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path
from urllib.parse import unquote, urlparse

from ..errors import RobotError

__all__ = ["resolve_reference", "package_folders", "parse_package_option"]


def parse_package_option(text: str) -> tuple[str, Path]:
    """``NAME=DIR`` from the command line.

    Examples
    --------
    >>> parse_package_option("my_robot=/opt/robots/my_robot")
    ('my_robot', PosixPath('/opt/robots/my_robot'))
    """
    name, sep, folder = text.partition("=")
    if not sep or not name or not folder:
        raise RobotError(f"--package {text!r}: give NAME=DIR, e.g. --package "
                         "my_robot_description=path/to/my_robot_description")
    return name, Path(folder).expanduser()


def _package_name(folder: Path) -> str | None:
    """The ``<name>`` of ``folder/package.xml``, if there is a readable one."""
    manifest = folder / "package.xml"
    if not manifest.is_file():
        return None
    try:
        name = ET.parse(manifest).getroot().findtext("name")
    except (ET.ParseError, OSError):
        return None
    return name.strip() if name else None


def package_folders(name: str, robot_file: Path,
                    packages: Mapping[str, Path] | None = None) -> list[Path]:
    """Every folder that may be package `name`, in the order they are tried.

    Examples
    --------
    >>> package_folders("nowhere_pkg", Path("/tmp/robot.urdf"), {"nowhere_pkg": Path("/x")})
    [PosixPath('/x')]
    """
    found: list[Path] = []
    if packages and name in packages:
        found.append(Path(packages[name]))
    for folder in Path(robot_file).resolve().parents:
        if folder.name == name or _package_name(folder) == name:
            found.append(folder)
        elif (folder / name).is_dir():
            found.append(folder / name)
    for entry in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
        if not entry:
            continue
        root = Path(entry).expanduser()
        if root.name == name or _package_name(root) == name:
            found.append(root)
        elif (root / name).is_dir():
            found.append(root / name)
    return list(dict.fromkeys(found))


def resolve_reference(reference: str, base: Path, robot_file: Path,
                      packages: Mapping[str, Path] | None = None) -> Path:
    """The file a mesh reference of `robot_file` names.

    Parameters
    ----------
    reference : str
        As written in the file: ``package://NAME/rest``, ``file:///abs``, an absolute
        path, or a path relative to `base`.
    base : Path
        The folder relative paths start from (the URDF's folder, the MJCF's meshdir).
    robot_file : Path
        The robot file, whose ancestors are searched for packages.
    packages : mapping, optional
        ``{NAME: folder}`` given by the user (``--package NAME=DIR``).

    Returns
    -------
    Path
        Absolute. It may not exist: the caller says which link wanted it.

    Raises
    ------
    RobotError
        A ``package://`` name found nowhere (the message says how to name its folder).

    Examples
    --------
    >>> resolve_reference("meshes/a.stl", Path("/r"), Path("/r/x.urdf"))
    PosixPath('/r/meshes/a.stl')
    >>> resolve_reference("file:///m/b.obj", Path("/r"), Path("/r/x.urdf"))
    PosixPath('/m/b.obj')
    """
    if reference.startswith("package://"):
        name, _, rest = reference[len("package://"):].partition("/")
        folders = package_folders(name, robot_file, packages)
        if not folders:
            raise RobotError(f"unknown package {name!r} in {reference!r}: no folder of that "
                             "name (or with a package.xml of that name) above the robot file "
                             "or in ROS_PACKAGE_PATH; pass --package "
                             f"{name}=DIR")
        for folder in folders:  # the first that has the file, else the first
            if (folder / rest).exists():
                return (folder / rest).resolve()
        return (folders[0] / rest).resolve()
    if reference.startswith("file://"):
        return Path(unquote(urlparse(reference).path)).resolve()
    path = Path(reference).expanduser()
    return (path if path.is_absolute() else Path(base) / path).resolve()
