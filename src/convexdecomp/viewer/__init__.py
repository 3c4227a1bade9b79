"""Pages to look at results in a browser, from ``file://`` with no network.

:func:`write_hull_viewer` writes a 3D result as ``hulls.glb`` (for other tools) and an
``index.html`` where the hulls can be turned and zoomed over the mesh, with a list of
the hulls (concavity, vertex count) whose boxes show or hide each. The viewer is
``hulls.js``, shipped with the package and copied beside the page; the scene is
``scene.js``, a script that sets one global (a page opened from disk may load scripts but
not fetch files).
"""

from __future__ import annotations

import colorsys
import html
import json
from importlib.resources import files
from pathlib import Path

import numpy as np

from ..io.files import atomic_write_bytes

__all__ = ["write_hull_viewer", "MAX_SHOWN_FACES"]

#: The input mesh is drawn when it has at most this many triangles (the hulls always).
MAX_SHOWN_FACES = 300_000


def write_hull_viewer(result, mesh, out: str | Path, *, title: str = "hulls") -> Path:
    """Write the viewer page of a 3D result into `out`; returns the page's path.

    Parameters
    ----------
    result : SolidDecomposition
        A 3D result (its hulls are trimesh meshes).
    mesh : trimesh.Trimesh or None
        The input mesh drawn under the hulls (None for grids and point sets: the cells'
        hull union stands in).
    out : path
        Output folder: index.html, hulls.js, scene.js, hulls.glb.

    Examples
    --------
    >>> import tempfile, trimesh
    >>> from convexdecomp import decompose
    >>> box = trimesh.creation.box()
    >>> page = write_hull_viewer(decompose(box), box, tempfile.mkdtemp())
    >>> sorted(p.name for p in page.parent.iterdir())
    ['hulls.glb', 'hulls.js', 'index.html', 'scene.js']
    """
    from ..solid.exports import write_solid_output

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if result.dim != 3:
        raise ValueError(f"the hull viewer shows 3D results; this one is {result.dim}D")
    hulls = []
    for i, hull in enumerate(result.hulls):
        hue = (i * 0.618034) % 1.0
        hulls.append({"vertices": np.round(hull.vertices, 6).tolist(),
                      "faces": np.asarray(hull.faces).tolist(),
                      "concavity": float(result.part_concavity[i]),
                      "color": [round(c, 3) for c in colorsys.hsv_to_rgb(hue, 0.65, 0.9)]})
    shown = mesh if mesh is not None and len(mesh.faces) <= MAX_SHOWN_FACES else None
    if shown is None:  # the hulls' union stands in for a mesh too big to draw
        import trimesh

        shown = trimesh.util.concatenate([h for h in result.hulls if len(h.faces)])
    scene = {"mesh": {"vertices": np.round(shown.vertices, 6).tolist(),
                      "faces": np.asarray(shown.faces).tolist()},
             "hulls": hulls, "epsilon": result.epsilon}
    atomic_write_bytes(out / "scene.js",
                       ("window.CONVEXDECOMP_SCENE = " + json.dumps(scene) + ";\n").encode())
    atomic_write_bytes(out / "hulls.js", (files(__package__) / "hulls.js").read_bytes())
    write_solid_output(result, out / "hulls.glb", force=True)
    note = ("" if mesh is None or shown is mesh else
            f" (the mesh, {len(mesh.faces):,} triangles, is too big to draw; grey: the hulls)")
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body{{font-family:sans-serif;margin:1.5em;display:flex;gap:1.5em;flex-wrap:wrap}}
canvas{{border:1px solid #ccc;cursor:grab}} #side{{max-width:420px;font-size:14px}}
.hull{{display:block;margin:2px 0}} .swatch{{display:inline-block;width:12px;height:12px;
margin:0 4px;border:1px solid #888}}</style></head><body>
<canvas id="view" width="720" height="560"></canvas>
<div id="side"><h1>{html.escape(title)}</h1>
<p>{len(result.hulls)} hulls at epsilon {result.epsilon:.4f} R, max concavity
{result.max_concavity:.4f} R{html.escape(note)}. <a href="hulls.glb">hulls.glb</a></p>
<p id="status">loading</p>
<label><input type="checkbox" id="show-mesh" checked> mesh</label>
<div id="hulls"></div></div>
<script src="scene.js"></script>
<script src="hulls.js"></script>
</body></html>
"""
    path = out / "index.html"
    atomic_write_bytes(path, page.encode())
    return path
