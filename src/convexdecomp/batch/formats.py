"""The output formats of a batch, by kind of input, and the file names they get.

A 2D input (image, polygon) can be written as json, geojson, svg, png and labels (the
16-bit label image); a 3D or n-D input (mesh, grid, point set) as json, obj, glb, npy
(label grid), urdf, xml (MJCF) and hulls (a folder of one OBJ per hull). A batch over a
folder that mixes both writes, for each input, the asked-for formats its kind has.
Names are the input's key plus a suffix; the 3D ones never end like an input (a mesh
``part.obj`` gets ``part.hulls.obj``), so ``--out`` may be the input folder.
"""

from __future__ import annotations

__all__ = ["PLANAR_FORMATS", "SOLID_FORMATS", "FORMATS", "SUFFIX", "output_name"]

PLANAR_FORMATS = ("json", "geojson", "svg", "png", "labels")
SOLID_FORMATS = ("json", "obj", "glb", "npy", "urdf", "xml", "hulls")
#: Every format a batch takes.
FORMATS = tuple(dict.fromkeys(PLANAR_FORMATS + SOLID_FORMATS))
#: What follows the input's key in the output's name (URDF and MJCF files also get a
#: folder ``KEY_meshes/`` beside them; ``hulls`` is a folder).
SUFFIX = {"json": ".json", "geojson": ".geojson", "svg": ".svg", "png": ".png",
          "labels": ".labels.png", "obj": ".hulls.obj", "glb": ".hulls.glb",
          "npy": ".labels.npy", "urdf": ".urdf", "xml": ".xml", "hulls": ".hulls/"}


def output_name(key: str, fmt: str) -> str:
    """Relative output path of input `key` in format `fmt` ("json", "svg", ..., "labels").

    Examples
    --------
    >>> output_name("camel/camel-1", "svg"), output_name("camel/camel-1", "labels")
    ('camel/camel-1.svg', 'camel/camel-1.labels.png')
    >>> output_name("parts/bracket", "obj")
    'parts/bracket.hulls.obj'
    """
    return key + SUFFIX[fmt]
