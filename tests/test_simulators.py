"""3D exports loaded by the real engines: URDF in pybullet, MJCF in MuJoCo (issue 6)."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh
from shapely.geometry import Polygon

from convexdecomp.cli import main
from convexdecomp.solid import simplify_hull

U_BLOCK = [(0, 0), (1.2, 0), (1.2, 1.0), (0.9, 1.0), (0.9, 0.3), (0.3, 0.3), (0.3, 1.0),
           (0, 1.0)]  # metres


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """A U-shaped block 1.2 m wide, decomposed and written as URDF and MJCF."""
    folder = tmp_path_factory.mktemp("sim")
    block = trimesh.creation.extrude_polygon(Polygon(U_BLOCK), 0.4)  # z is up
    block.export(folder / "u.stl")
    status = main(["decompose", str(folder / "u.stl"), "--epsilon-abs", "0.05",
                   "--max-hull-vertices", "32", "-o", str(folder / "u.urdf"),
                   "-o", str(folder / "u.xml")])
    assert status == 0
    return folder, block


def hull_files(folder):
    return sorted((folder / "u_meshes").glob("hull_*.obj"))


def test_urdf_has_one_collision_per_hull_and_the_mesh_as_visual(exported):
    folder, _ = exported
    link = ET.parse(folder / "u.urdf").getroot().find("link")
    collisions = link.findall("collision")
    assert len(collisions) == len(hull_files(folder)) >= 3
    assert link.find("visual/geometry/mesh").get("filename") == "u_meshes/visual.obj"
    assert float(link.find("inertial/mass").get("value")) > 0
    for hull in hull_files(folder):
        mesh = trimesh.load(hull, force="mesh")
        assert mesh.is_convex and len(mesh.vertices) <= 32


def drop_height(block):
    return 0.5 - block.bounds[0, 2]  # lowest point starts 0.5 m above the ground


def test_urdf_body_dropped_in_pybullet_comes_to_rest_on_the_plane(exported):
    pybullet = pytest.importorskip("pybullet")
    folder, block = exported
    client = pybullet.connect(pybullet.DIRECT)
    try:
        pybullet.setGravity(0, 0, -9.81, physicsClientId=client)
        plane = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=client)
        pybullet.createMultiBody(0, plane, physicsClientId=client)
        body = pybullet.loadURDF(str(folder / "u.urdf"), basePosition=[0, 0, drop_height(block)],
                                 physicsClientId=client)
        for _ in range(1500):  # 6.25 s at 240 Hz
            pybullet.stepSimulation(physicsClientId=client)
        low, high = pybullet.getAABB(body, -1, physicsClientId=client)
        speed = np.linalg.norm(pybullet.getBaseVelocity(body, physicsClientId=client)[0])
    finally:
        pybullet.disconnect(client)
    assert abs(low[2]) < 0.01  # resting on the plane, within 1 cm (contact margin)
    assert speed < 1e-2
    assert high[2] - low[2] == pytest.approx(block.extents[2], abs=0.02)  # upright, whole


def test_mjcf_body_dropped_in_mujoco_comes_to_rest_on_the_floor(exported):
    mujoco = pytest.importorskip("mujoco")
    folder, block = exported
    spec = mujoco.MjSpec.from_file(str(folder / "u.xml"))
    floor = spec.worldbody.add_geom()
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [5, 5, 0.1]
    spec.bodies[1].pos = [0, 0, drop_height(block)]
    model = spec.compile()
    data = mujoco.MjData(model)
    collide = [g for g in range(model.ngeom) if model.geom_contype[g]]
    # the hulls and the floor collide; the visual mesh does not
    assert len(collide) == len(hull_files(folder)) + 1
    for _ in range(int(4.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert abs(_lowest_vertex(model, data)) < 0.01
    assert np.linalg.norm(data.qvel[:3]) < 1e-2


def _lowest_vertex(model, data):
    """Height of the lowest hull vertex in world coordinates."""
    import mujoco

    lowest = np.inf
    for g in range(model.ngeom):
        if model.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH or not model.geom_contype[g]:
            continue
        mesh = model.geom_dataid[g]
        start, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
        local = model.mesh_vert[start:start + count]
        world = data.geom_xpos[g] + local @ data.geom_xmat[g].reshape(3, 3).T
        lowest = min(lowest, float(world[:, 2].min()))
    return lowest


def test_simplified_hull_still_contains_the_original():
    hull = trimesh.creation.icosphere(subdivisions=3).convex_hull
    small = simplify_hull(hull, 12)
    assert len(small.vertices) <= 12 and small.is_convex
    assert small.contains(hull.vertices * (1 - 1e-6)).all()
    assert small.volume >= hull.volume


def test_simplified_hull_ignores_a_sliver_face_without_a_normal():
    # A hull with a zero-area triangle (trimesh gives it a zero normal) once made qhull
    # refuse every trial that took that "plane" (a machined part's hull did this).
    box = trimesh.creation.box().subdivide()
    faces = np.vstack([box.faces, [[0, 1, 1]]])
    hull = trimesh.Trimesh(box.vertices, faces, process=False)
    assert not np.linalg.norm(hull.face_normals, axis=1).min() > 0
    small = simplify_hull(hull, 8)
    assert len(small.vertices) == 8
    assert np.allclose(small.bounds, box.bounds)


# 2D: the --pieces JSON loaded in Box2D and pymunk (issue 30, item 4) ------------------------

def metre_frame(result, document):
    """The document's pieces and the shape's corners in metres, about the shape's centroid:
    R becomes 1 m (engines are tuned for bodies of 0.1 to 10 m)."""
    from shapely.affinity import scale

    shape = result.shape
    if result.metadata.get("kind") == "image":  # the document's y-up frame
        shape = scale(shape, 1.0, -1.0, origin=(0, 0))
    origin, unit = np.array(shape.centroid.coords[0]), 1.0 / result.R
    pieces = []
    for piece in document["pieces"]:
        kind = piece.get("type", "polygon")
        if kind == "polygon":
            pieces.append(("polygon", (np.array(piece["vertices"]) - origin) * unit))
        elif kind == "circle":
            pieces.append(("circle", (np.array(piece["center"]) - origin) * unit,
                           piece["radius"] * unit))
        else:
            pieces.append(("box", (np.array(piece["center"]) - origin) * unit,
                           np.array(piece["half_extents"]) * unit, piece["angle"]))
    corners = (np.asarray(shape.exterior.coords) - origin) * unit
    return pieces, corners


def box_corners(center, half, angle):
    u = np.array([np.cos(angle), np.sin(angle)])
    v = np.array([-u[1], u[0]])
    return np.array([center + sx * half[0] * u + sy * half[1] * v
                     for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])


def lowest_local(pieces):
    return min(min(p[1][:, 1]) if p[0] == "polygon" else p[1][1] - p[2] if p[0] == "circle"
               else min(box_corners(*p[1:])[:, 1]) for p in pieces)


def world_height(points, position, angle):
    """The lowest of `points` (body frame) once the body is at `position`, turned by `angle`."""
    return float(position[1] + np.min(np.sin(angle) * points[:, 0] + np.cos(angle) * points[:, 1]))


def drop_in_box2d(pieces, start):
    """One dynamic body, one fixture per piece, on a static ground box whose top is y = 0."""
    Box2D = pytest.importorskip("Box2D")
    world = Box2D.b2World(gravity=(0, -9.81))
    world.CreateStaticBody(position=(0, -1), shapes=Box2D.b2PolygonShape(box=(50, 1)))
    body = world.CreateDynamicBody(position=(0, start))
    for piece in pieces:
        if piece[0] == "polygon":
            body.CreatePolygonFixture(vertices=[tuple(v) for v in piece[1]], density=1,
                                      friction=0.8)
        elif piece[0] == "circle":
            body.CreateCircleFixture(pos=tuple(piece[1]), radius=piece[2], density=1,
                                     friction=0.8)
        else:
            body.CreatePolygonFixture(box=(*piece[2], tuple(piece[1]), piece[3]), density=1,
                                      friction=0.8)
    kinds = [type(f.shape).__name__ for f in body.fixtures]
    for _ in range(900):  # 15 s at 60 Hz
        world.Step(1 / 60, 8, 3)
    speed = body.linearVelocity.length + abs(body.angularVelocity)
    # the gaps a resting body keeps: each polygon carries a skin of b2_polygonRadius (the
    # ground's too), a circle none, and contacts settle linearSlop deep into the skins
    skin, slop = Box2D.b2_polygonRadius, Box2D.b2_linearSlop
    return tuple(body.position), body.angle, speed, kinds, (skin - slop, 2 * skin - slop)


def drop_in_pymunk(pieces, start):
    pymunk = pytest.importorskip("pymunk")
    space = pymunk.Space()
    space.gravity = (0.0, -9.81)
    space.collision_slop = 0.002  # the default 0.1 is for pixels; these are metres
    ground = pymunk.Poly(space.static_body, [(-50, -2), (50, -2), (50, 0), (-50, 0)])
    body = pymunk.Body()
    body.position = (0.0, start)
    shapes = []
    for piece in pieces:
        if piece[0] == "circle":
            shapes.append(pymunk.Circle(body, piece[2], tuple(piece[1])))
        else:
            ring = piece[1] if piece[0] == "polygon" else box_corners(*piece[1:])
            shapes.append(pymunk.Poly(body, [tuple(v) for v in ring]))
    for s in [ground, *shapes]:
        s.density, s.friction = 1.0, 0.8
    space.add(body, ground, *shapes)
    for _ in range(900):
        space.step(1 / 60)
    speed = body.velocity.length + abs(body.angular_velocity)
    kinds = ["b2CircleShape" if isinstance(s, pymunk.Circle) else "b2PolygonShape"
             for s in shapes]
    return tuple(body.position), body.angle, speed, kinds, (-space.collision_slop, 0.0)


SHAPES_2D = {  # name: (input, tolerance in R): bundled examples, a frame and a B with holes
    "fork": ("example:fork-1.gif", None),
    "camel": ("example:camel-1.gif", 0.06),
    "glyph_B": ("example:glyph_B.geojson", 0.02),
    "frame": ("frame", None),
    "lollipop": ("lollipop", None),
}


@pytest.fixture(scope="module")
def pieces_2d():
    from conftest import FRAME
    from test_physics import LOLLIPOP

    from convexdecomp import decompose
    from convexdecomp.cli import resolve_input
    from convexdecomp.physics import convex_pieces, pieces_document

    made = {}
    for name, (source, tolerance_r) in SHAPES_2D.items():
        shape = {"frame": FRAME, "lollipop": LOLLIPOP}.get(source) or resolve_input(source)
        result = decompose(shape)
        tolerance = None if tolerance_r is None else tolerance_r * result.R
        document = pieces_document(result, convex_pieces(result, 8, tolerance,
                                                         primitives=("circle", "box")))
        made[name] = (*metre_frame(result, document), (tolerance_r or 0.002))
    return made


@pytest.mark.parametrize("engine", [drop_in_box2d, drop_in_pymunk], ids=["box2d", "pymunk"])
@pytest.mark.parametrize("name", list(SHAPES_2D))
def test_pieces_dropped_on_a_ground_box_come_to_rest_on_it(pieces_2d, name, engine):
    pieces, corners, tolerance = pieces_2d[name]
    start = 0.5 - lowest_local(pieces)  # the lowest point starts 0.5 m above the ground
    position, angle, speed, kinds, (gap_low, gap_high) = engine(pieces, start)
    assert len(kinds) == len(pieces)  # one fixture per piece, of the piece's own kind
    assert kinds.count("b2CircleShape") == sum(p[0] == "circle" for p in pieces)
    assert speed < 1e-2
    # The shape's lowest point is its hull's, so the pieces' lowest is at most the
    # tolerance below it: it rests on the ground at the engine's contact gap, up to the
    # tolerance higher (3 mm for the solver's own residue).
    low = world_height(corners, position, angle)
    assert gap_low - 0.003 <= low <= gap_high + tolerance + 0.003
    if name in ("camel", "lollipop", "frame"):
        assert {p[0] for p in pieces} & {"circle", "box"}  # the primitives are in the body
