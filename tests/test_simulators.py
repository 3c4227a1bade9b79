"""3D exports loaded by the real engines: URDF in pybullet, MJCF in MuJoCo (issue 6)."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh
from shapely.geometry import Polygon

from convexdecomp.cli import main
from convexdecomp.solid.exports import simplify_hull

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
