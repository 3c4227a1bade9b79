"""A robot file read into its XML tree and a short list of mesh references.

The XML is parsed with the standard library, comments kept
(``TreeBuilder(insert_comments=True)``), so that the writer changes only the elements
that must change and every other element (joints, inertials, transmissions, sensors,
plugins, actuators, comments) goes out as it came in. A robot library would rebuild the
file from its own object model and drop what it does not model; MuJoCo's ``MjSpec``
would resolve defaults and includes and write them back flattened. MuJoCo and pybullet
load the output in the tests and the benchmark, as the check that it is right.

URDF: every ``<link>``'s ``<visual>`` and ``<collision>`` elements with a
``<geometry><mesh filename scale>``. MJCF: every body's (and the worldbody's) geoms of
type ``mesh``, their ``<mesh>`` asset's ``file`` under ``compiler meshdir`` (or
``assetdir``) and ``scale``, with attributes taken from the geom, else its class (its own
``class``, else the nearest ``childclass`` above it, else ``main``), defaults nested as
MuJoCo nests them; ``<include file>`` elements are replaced by the included file's
elements. A geom collides unless both its ``contype`` and ``conaffinity`` are 0.
"""

from __future__ import annotations

import copy
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import RobotError
from .paths import resolve_reference

__all__ = ["MeshRef", "RobotModel", "read_robot", "parse_xml", "SOURCES"]

#: Which meshes are decomposed: the collision elements (default) or the visual ones.
SOURCES = ("collision", "visual")


@dataclass(eq=False)
class MeshRef:
    """One mesh element of the robot: where it is, what it names, how it is scaled."""

    link: str                 # URDF link or MJCF body name
    element: ET.Element       # URDF <collision>/<visual>; MJCF <geom>
    reference: str            # the file as the robot file writes it
    path: Path                # resolved, absolute
    scale: tuple[float, float, float]
    role: str                 # "collision" or "visual"
    mesh_name: str | None = None  # MJCF: the <mesh> asset's name


@dataclass(eq=False)
class RobotModel:
    """A parsed robot: its tree, its links and the meshes to decompose.

    ``files`` lists every ``(element, attribute, resolved path)`` naming a file that the
    writer must point at from the output's folder (URDF: every mesh and texture).
    """

    kind: str                 # "urdf" or "mjcf"
    path: Path
    root: ET.Element
    links: list[str]
    meshes: list[MeshRef]
    files: list[tuple[ET.Element, str, Path]] = field(default_factory=list)
    #: MJCF: the folders mesh and texture files are relative to (absolute).
    meshdir: Path | None = None
    texturedir: Path | None = None


def parse_xml(path: Path, what: str = "robot file") -> ET.Element:
    """The root of `path`, comments kept; a RobotError naming the file if it is broken."""
    try:
        # Namespace prefixes (xacro:, gazebo's) are written back as the file spells them,
        # not as ns0:, ns1: (ElementTree's registry is global: the same prefix, the same URI).
        for _, (prefix, uri) in ET.iterparse(path, events=("start-ns",)):
            if prefix and not prefix.startswith("ns"):
                ET.register_namespace(prefix, uri)
        parser = ET.XMLParser(target=ET.TreeBuilder(insert_comments=True))
        return ET.parse(path, parser=parser).getroot()
    except ET.ParseError as exc:
        raise RobotError(f"{what} {str(path)!r} is not valid XML ({exc}); fix the file"
                         ) from None
    except OSError as exc:
        raise RobotError(f"cannot read {what} {str(path)!r} ({exc.strerror or exc})") from None


def read_robot(path: str | Path, *, source: str = "collision",
               packages: Mapping[str, Path] | None = None) -> RobotModel:
    """Read a URDF or MJCF file and the mesh elements `source` names.

    Every mesh reference is resolved and checked here, before anything is decomposed or
    written: a missing or unreadable file, or an unknown ``package://`` name, raises a
    :class:`~convexdecomp.errors.RobotError` naming the link and the file.

    Examples
    --------
    >>> import tempfile, trimesh
    >>> folder = Path(tempfile.mkdtemp())
    >>> _ = trimesh.creation.box().export(folder / "box.stl")
    >>> _ = (folder / "r.urdf").write_text('<robot name="r"><link name="base"><collision>'
    ...     '<geometry><mesh filename="box.stl"/></geometry></collision></link></robot>')
    >>> model = read_robot(folder / "r.urdf")
    >>> model.kind, model.links, [m.link for m in model.meshes]
    ('urdf', ['base'], ['base'])
    """
    if source not in SOURCES:
        raise RobotError(f"source {source!r} is not valid, must be one of {', '.join(SOURCES)}")
    path = Path(path).resolve()
    if not path.is_file():
        raise RobotError(f"robot file {str(path)!r} does not exist")
    root = parse_xml(path)
    if root.tag == "robot":
        model = _read_urdf(path, root, packages)
    elif root.tag == "mujoco":
        model = _read_mjcf(path, root)
    else:
        raise RobotError(f"{str(path)!r}: root element <{root.tag}> is neither URDF's <robot> "
                         "nor MJCF's <mujoco> (a .xacro file: run xacro first)")
    model.meshes = [m for m in model.meshes if m.role == source]
    return model


def _check_file(link: str, reference: str, path: Path) -> None:
    try:
        with open(path, "rb") as handle:
            handle.read(1)
    except OSError as exc:
        why = "does not exist" if isinstance(exc, FileNotFoundError) else \
            f"cannot be read ({exc.strerror or exc})"
        raise RobotError(f"link {link!r}: mesh {reference!r} ({str(path)!r}) {why}; fix the "
                         "path or the file") from None


def _scale(text: str | None, link: str) -> tuple[float, float, float]:
    if not text:
        return (1.0, 1.0, 1.0)
    try:
        values = [float(v) for v in text.split()]
    except ValueError:
        values = []
    if len(values) == 1:
        values *= 3
    if len(values) != 3:
        raise RobotError(f"link {link!r}: mesh scale {text!r} is not three numbers")
    return (values[0], values[1], values[2])


def _read_urdf(path: Path, root: ET.Element, packages) -> RobotModel:
    base = path.parent
    links, meshes, files = [], [], []
    for link in root.findall("link"):
        name = link.get("name", "")
        links.append(name)
        for role in SOURCES:
            for element in link.findall(role):
                mesh = element.find("geometry/mesh")
                if mesh is None or not mesh.get("filename"):
                    continue  # a primitive: kept as it is
                reference = mesh.get("filename")
                try:
                    resolved = resolve_reference(reference, base, path, packages)
                except RobotError as exc:
                    raise RobotError(f"link {name!r}: {exc}") from None
                _check_file(name, reference, resolved)
                files.append((mesh, "filename", resolved))
                meshes.append(MeshRef(name, element, reference, resolved,
                                      _scale(mesh.get("scale"), name), role))
    for texture in root.iter("texture"):  # materials' textures load from the output too
        reference = texture.get("filename")
        if reference:
            try:
                resolved = resolve_reference(reference, base, path, packages)
            except RobotError:
                continue  # not the meshes' business: left as written
            if resolved.exists():
                files.append((texture, "filename", resolved))
    return RobotModel("urdf", path, root, links, meshes, files)


def _expand_includes(root: ET.Element, main: Path, depth: int = 0) -> None:
    """Replace each ``<include file>`` by the included file's elements (its path relative
    to the main file's folder, as MuJoCo reads it), recursively."""
    if depth > 16:
        raise RobotError(f"{str(main)!r}: <include> nested more than 16 deep (a cycle?)")
    for parent in list(root.iter()):
        for position, child in reversed(list(enumerate(list(parent)))):
            if child.tag != "include":
                continue
            name = child.get("file", "")
            included = (main.parent / name).resolve()
            if not included.is_file():
                raise RobotError(f"{str(main)!r}: <include file={name!r}> does not exist "
                                 f"({str(included)!r})")
            sub = parse_xml(included, "included file")
            _expand_includes(sub, main, depth + 1)
            parent.remove(child)
            items = [ET.Comment(f" convexdecomp: included from {name} "), *list(sub)]
            for offset, item in enumerate(items):
                parent.insert(position + offset, item)


def _defaults(root: ET.Element) -> dict[str, dict[str, dict[str, str]]]:
    """class name -> element tag -> attributes, nested classes inheriting their parent's."""
    classes: dict[str, dict[str, dict[str, str]]] = {}

    def visit(default: ET.Element, inherited: dict[str, dict[str, str]]) -> None:
        own = copy.deepcopy(inherited)
        for child in default:
            if isinstance(child.tag, str) and child.tag != "default":
                own.setdefault(child.tag, {}).update(child.attrib)
        classes[default.get("class", "main")] = own
        for child in default.findall("default"):
            visit(child, own)

    for default in root.findall("default"):
        visit(default, {})
    return classes


def _compiler_dirs(root: ET.Element, path: Path) -> tuple[Path, Path, bool]:
    attributes: dict[str, str] = {}
    for compiler in root.findall("compiler"):
        attributes.update(compiler.attrib)
    base = path.parent
    assetdir = attributes.get("assetdir")
    meshdir = attributes.get("meshdir", assetdir)
    texturedir = attributes.get("texturedir", assetdir)
    strip = attributes.get("strippath", "false").lower() == "true"
    return ((base / meshdir).resolve() if meshdir else base,
            (base / texturedir).resolve() if texturedir else base, strip)


def _read_mjcf(path: Path, root: ET.Element) -> RobotModel:
    _expand_includes(root, path)
    meshdir, texturedir, strip = _compiler_dirs(root, path)
    classes = _defaults(root)
    assets: dict[str, tuple[str, tuple[float, float, float]]] = {}
    for mesh in root.iter("mesh"):
        if mesh.get("file") is None:
            continue  # inline vertices, or a <mesh> default
        reference = mesh.get("file")
        name = mesh.get("name") or Path(reference).stem
        scale = mesh.get("scale") or classes.get(mesh.get("class", "main"), {}).get(
            "mesh", {}).get("scale")
        assets[name] = (reference, _scale(scale, name))
    links: list[str] = []
    meshes: list[MeshRef] = []

    def visit(element: ET.Element, link: str, childclass: str) -> None:
        for child in element:
            if child.tag == "body":
                name = child.get("name") or f"body{len(links)}"
                links.append(name)
                visit(child, name, child.get("childclass", childclass))
            elif child.tag == "frame":
                visit(child, link, child.get("childclass", childclass))
            elif child.tag == "geom":
                _mjcf_geom(child, link, childclass)

    def _mjcf_geom(geom: ET.Element, link: str, childclass: str) -> None:
        default = classes.get(geom.get("class", childclass), {}).get("geom", {})

        def attr(key: str, fallback: str | None = None) -> str | None:
            return geom.get(key, default.get(key, fallback))

        mesh_name = attr("mesh")
        if attr("type", "mesh" if mesh_name else "sphere") != "mesh" or not mesh_name:
            return
        if mesh_name not in assets:
            return  # an inline-vertex mesh: nothing on disk to decompose
        reference, scale = assets[mesh_name]
        resolved = resolve_reference(Path(reference).name if strip else reference,
                                     meshdir, path)
        _check_file(link, reference, resolved)
        collides = int(attr("contype", "1")) != 0 or int(attr("conaffinity", "1")) != 0
        meshes.append(MeshRef(link, geom, reference, resolved, scale,
                              "collision" if collides else "visual", mesh_name))

    for world in root.findall("worldbody"):
        links.append("world")
        visit(world, "world", "main")
    return RobotModel("mjcf", path, root, links, meshes, meshdir=meshdir,
                      texturedir=texturedir)
