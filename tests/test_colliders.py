"""Colliders engines load (issue 30, 3D): primitives where they meet the hulls' bound,
their exports (URDF, MJCF, GLB with OMI physics), mass from the solid, disjoint hulls."""


import json
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import trimesh
from shapely.geometry import Polygon

from convexdecomp import decompose
from convexdecomp.errors import ParameterError
from convexdecomp.solid import decompose_solid
from convexdecomp.solid.exports import write_solid_output
from convexdecomp.solid.gltf_physics import glb_json
from convexdecomp.solid.measure import collision_hausdorff
from convexdecomp.solid.primitives import Collider

EPS = 0.05  # CoACD's units: the longest side is 2
L_OUTLINE = [(0, 0), (2, 0), (2, 0.5), (0.5, 0.5), (0.5, 1.5), (0, 1.5)]


@pytest.fixture(scope="module")
def ell():
    """An L-shaped block 2 x 1.5 x 0.4: two boxes."""
    return trimesh.creation.extrude_polygon(Polygon(L_OUTLINE), 0.4)


@pytest.fixture(scope="module")
def ell_auto(ell):
    return decompose_solid(ell, epsilon_coacd=EPS, colliders="auto")


@pytest.fixture(scope="module")
def rod():
    return trimesh.creation.cylinder(radius=0.3, height=2.0, sections=64)


def collider_meshes(result):
    return [c.mesh() if c.is_primitive else result.hulls[c.parts[0]]
            for c in result.colliders]


def test_default_has_no_colliders_and_the_same_json_keys(ell, ell_auto):
    plain = decompose_solid(ell, epsilon_coacd=EPS)
    assert plain.colliders == ()
    assert "colliders" not in plain.to_dict()
    assert plain.n_parts == ell_auto.n_parts  # the parts do not depend on the colliders


def test_auto_puts_boxes_on_a_block_of_boxes_within_the_bound(ell, ell_auto):
    kinds = [c.kind for c in ell_auto.colliders]
    assert "box" in kinds
    covered = sorted(p for c in ell_auto.colliders for p in c.parts)
    assert covered == list(range(ell_auto.n_parts))
    # Judged by the benchmark's own measure, which the fit never saw.
    fit = collision_hausdorff(ell, collider_meshes(ell_auto), samples=5000)
    assert fit["hausdorff"] <= EPS + 0.005
    for c in ell_auto.colliders:
        if c.kind == "box":
            assert np.allclose(c.rotation.T @ c.rotation, np.eye(3), atol=1e-9)
            assert np.linalg.det(c.rotation) == pytest.approx(1.0)
            assert c.volume <= 1.25 * ell.volume


def test_a_rod_is_one_cylinder_of_its_radius(rod):
    result = decompose_solid(rod, epsilon_coacd=EPS, colliders="auto")
    (collider,) = result.colliders
    assert collider.kind == "cylinder"
    bound = result.epsilon_abs
    assert collider.radius == pytest.approx(0.3, abs=bound)
    assert collider.half_height == pytest.approx(1.0, abs=bound)
    assert abs(collider.rotation[:, 2] @ [0, 0, 1]) == pytest.approx(1.0, abs=1e-6)
    row = result.to_dict()["colliders"][0]
    assert row["kind"] == "cylinder" and set(row) >= {"centre", "rotation", "quaternion",
                                                      "radius", "half_height", "parts"}


def test_a_primitive_that_misses_the_bound_is_not_kept():
    # A cone: no box, sphere, capsule or cylinder is within 0.05 of it at this size.
    cone = trimesh.creation.cone(radius=1.0, height=2.0, sections=64)
    result = decompose_solid(cone, epsilon_coacd=EPS, colliders="auto")
    for c in result.colliders:
        if c.is_primitive:
            fit = collision_hausdorff(cone, [c.mesh()], samples=4000)
            assert fit["hausdorff"] <= EPS + 0.005
    assert any(not c.is_primitive for c in result.colliders)


def test_primitives_never_has_more_colliders_than_auto(ell, ell_auto):
    joined = decompose_solid(ell, epsilon_coacd=EPS, colliders="primitives")
    assert len(joined.colliders) <= len(ell_auto.colliders)


def test_capsule_surface_and_distance_agree():
    pill = Collider("capsule", (0,), centre=np.array([1.0, 2, 3]),
                    rotation=trimesh.transformations.random_rotation_matrix(
                        np.random.default_rng(1).random(3))[:3, :3],
                    radius=0.4, half_height=0.7)
    points = pill.surface_points(2000)
    centre = pill.centre
    assert pill.outside(points).max() < 1e-9
    assert pill.outside(centre + 1.01 * (points - centre)).min() > 0  # just outside
    assert pill.mesh().volume == pytest.approx(pill.volume, rel=0.01)


@pytest.mark.parametrize("bad, words", [
    ({"colliders": "boxes"}, "colliders 'boxes' is not valid"),
])
def test_unknown_collider_kind_is_one_clear_line(ell, bad, words):
    with pytest.raises(ParameterError, match=words):
        decompose_solid(ell, epsilon_coacd=EPS, **bad)


def test_colliders_on_a_2d_input_or_a_point_set_are_refused():
    square = Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])
    with pytest.raises(ParameterError, match="colliders is for 3D inputs"):
        decompose(square, colliders="auto")
    points = np.random.default_rng(0).random((500, 3))
    with pytest.raises(ParameterError, match="point set"):
        decompose_solid(points, epsilon_abs=0.2, colliders="auto")


# --- exports ------------------------------------------------------------------------

SCHEMAS = Path(__file__).parent / "data" / "omi_physics"


@pytest.fixture(scope="module")
def mixed(ell_auto):
    """The L block's result with one part's collider a hull (so both kinds are written)."""
    colliders = list(ell_auto.colliders)
    colliders[-1] = Collider("hull", colliders[-1].parts)
    return replace(ell_auto, colliders=tuple(colliders))


@pytest.fixture(scope="module")
def written(tmp_path_factory, mixed, ell):
    folder = tmp_path_factory.mktemp("colliders")
    done: set = set()  # one run's own files (the URDF's and the MJCF's mesh folder)
    for suffix in (".urdf", ".xml", ".glb"):
        done.update(write_solid_output(mixed, folder / f"ell{suffix}", visual=ell,
                                       written=done))
    return folder


def test_urdf_has_box_primitives_and_the_solid_mass(written, mixed, ell):
    link = ET.parse(written / "ell.urdf").getroot().find("link")
    assert len(link.findall("collision/geometry/box")) == sum(
        c.kind == "box" for c in mixed.colliders) >= 1
    assert len(link.findall("collision/geometry/mesh")) == 1
    assert sorted(p.name for p in (written / "ell_meshes").iterdir()) == [
        f"hull_{mixed.colliders[-1].parts[0]}.obj", "visual.obj"]
    mass = float(link.find("inertial/mass").get("value"))
    assert mass == pytest.approx(1000 * ell.volume, rel=0.01)
    inertia = link.find("inertial/inertia")
    assert float(inertia.get("izz")) == pytest.approx(1000 * ell.moment_inertia[2, 2],
                                                       rel=0.01)


def test_urdf_primitives_dropped_in_pybullet_rest_on_the_plane(written, ell):
    pybullet = pytest.importorskip("pybullet")
    client = pybullet.connect(pybullet.DIRECT)
    try:
        pybullet.setGravity(0, 0, -9.81, physicsClientId=client)
        plane = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=client)
        pybullet.createMultiBody(0, plane, physicsClientId=client)
        body = pybullet.loadURDF(str(written / "ell.urdf"), basePosition=[0, 0, 0.5],
                                 physicsClientId=client)
        shapes = pybullet.getCollisionShapeData(body, -1, physicsClientId=client)
        for _ in range(1200):
            pybullet.stepSimulation(physicsClientId=client)
        low, high = pybullet.getAABB(body, -1, physicsClientId=client)
        speed = np.linalg.norm(pybullet.getBaseVelocity(body, physicsClientId=client)[0])
        mass = pybullet.getDynamicsInfo(body, -1, physicsClientId=client)[0]
    finally:
        pybullet.disconnect(client)
    assert pybullet.GEOM_BOX in {s[2] for s in shapes}
    assert abs(low[2]) < 0.01 and speed < 1e-2
    assert high[2] - low[2] == pytest.approx(0.4, abs=0.02)
    assert mass == pytest.approx(1000 * ell.volume, rel=0.01)


def test_mjcf_primitives_dropped_in_mujoco_rest_on_the_floor(written, mixed, ell):
    mujoco = pytest.importorskip("mujoco")
    spec = mujoco.MjSpec.from_file(str(written / "ell.xml"))
    floor = spec.worldbody.add_geom()
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [5, 5, 0.1]
    spec.bodies[1].pos = [0, 0, 0.5]
    model = spec.compile()
    data = mujoco.MjData(model)
    boxes = [g for g in range(model.ngeom) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX]
    assert len(boxes) == sum(c.kind == "box" for c in mixed.colliders)
    assert model.body_mass[1] == pytest.approx(1000 * ell.volume, rel=0.01)
    assert np.sort(model.body_inertia[1]) == pytest.approx(
        np.sort(np.linalg.eigvalsh(1000 * ell.moment_inertia)), rel=0.01)
    for _ in range(int(3.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    mujoco.mj_forward(model, data)
    lowest = min(data.geom_xpos[g][2] - model.geom_rbound[g] for g in boxes)
    assert np.linalg.norm(data.qvel[:3]) < 1e-2
    assert data.qpos[2] - 0.5 < 0  # it fell
    # Resting: every box corner at or above the floor, the lowest within 1 cm of it.
    corners = []
    for g in boxes:
        half = model.geom_size[g]
        local = np.array(np.meshgrid(*[[-1, 1]] * 3)).reshape(3, -1).T * half
        corners.append(data.geom_xpos[g] + local @ data.geom_xmat[g].reshape(3, 3).T)
    assert abs(np.concatenate(corners)[:, 2].min()) < 0.01
    assert lowest < 0.5


def _omi_validator(name: str):
    jsonschema = pytest.importorskip("jsonschema")
    referencing = pytest.importorskip("referencing")
    resources = [(f.name, referencing.Resource.from_contents(json.loads(f.read_text())))
                 for f in SCHEMAS.glob("*.schema.json")]
    registry = referencing.Registry().with_resources(resources)
    schema = json.loads((SCHEMAS / name).read_text())
    return jsonschema.Draft202012Validator(schema, registry=registry)


def _shapes_and_bodies(document):
    shapes = document["extensions"]["OMI_physics_shape"]
    bodies = [n["extensions"]["OMI_physics_body"] for n in document["nodes"]
              if "OMI_physics_body" in n.get("extensions", {})]
    return shapes, bodies


def test_glb_physics_json_is_valid_against_the_omi_schemas(written, mixed):
    document = glb_json((written / "ell.glb").read_bytes())
    assert {"OMI_physics_body", "OMI_physics_shape"} <= set(document["extensionsUsed"])
    shapes, bodies = _shapes_and_bodies(document)
    _omi_validator("glTF.OMI_physics_shape.schema.json").validate(shapes)
    node_schema = _omi_validator("node.OMI_physics_body.schema.json")
    for body in bodies:
        node_schema.validate(body)
    kinds = [s["type"] for s in shapes["shapes"]]
    assert kinds.count("convex") == 1 and kinds.count("box") == len(mixed.colliders) - 1
    motion = [b["motion"] for b in bodies if "motion" in b]
    assert len(motion) == 1 and motion[0]["type"] == "dynamic"
    # The schema does catch a wrong shape: a box without its parameters.
    broken = {"shapes": [{"type": "box"}]}
    assert not _omi_validator("glTF.OMI_physics_shape.schema.json").is_valid(broken)


def test_glb_is_read_back_by_trimesh_with_the_visual_mesh(written, ell):
    scene = trimesh.load(written / "ell.glb")
    meshes = list(scene.dump()) if isinstance(scene, trimesh.Scene) else [scene]
    volumes = sorted(float(m.volume) for m in meshes)
    # Only the visual mesh is drawn: a hull's node carries its collider, not its mesh.
    assert len(meshes) == 1 and volumes[0] == pytest.approx(ell.volume, rel=1e-6)


def test_every_primitive_kind_is_written_to_each_format(tmp_path, mixed, ell):
    axis = trimesh.transformations.rotation_matrix(0.3, [1, 0, 0])[:3, :3]
    kinds = [Collider("sphere", (0,), np.array([0.2, 0.2, 0.2]), radius=0.2),
             Collider("capsule", (0,), np.array([1.0, 0.25, 0.2]), axis, radius=0.2,
                      half_height=0.6),
             Collider("cylinder", (1,), np.array([0.25, 1.0, 0.2]), np.eye(3), radius=0.2,
                      half_height=0.2)]
    result = replace(mixed, colliders=tuple(kinds))
    for suffix in (".urdf", ".xml", ".glb"):
        write_solid_output(result, tmp_path / f"k{suffix}", force=True)
    link = ET.parse(tmp_path / "k.urdf").getroot().find("link")
    # URDF has no capsule: a cylinder and two spheres.
    assert len(link.findall("collision/geometry/sphere")) == 3
    assert len(link.findall("collision/geometry/cylinder")) == 2
    mujoco = pytest.importorskip("mujoco")
    model = mujoco.MjModel.from_xml_path(str(tmp_path / "k.xml"))
    types = sorted(int(t) for t in model.geom_type)
    assert types == sorted(int(t) for t in (mujoco.mjtGeom.mjGEOM_SPHERE,
                                            mujoco.mjtGeom.mjGEOM_CAPSULE,
                                            mujoco.mjtGeom.mjGEOM_CYLINDER))
    capsule = list(model.geom_type).index(mujoco.mjtGeom.mjGEOM_CAPSULE)
    assert model.geom_size[capsule][:2] == pytest.approx([0.2, 0.6])
    document = glb_json((tmp_path / "k.glb").read_bytes())
    shapes, _ = _shapes_and_bodies(document)
    _omi_validator("glTF.OMI_physics_shape.schema.json").validate(shapes)
    node = next(n for n in document["nodes"] if n.get("name") == "capsule_1")
    # The node turns the shape's +Y onto the capsule's axis.
    x, y, z, w = node["rotation"]
    turned = trimesh.transformations.quaternion_matrix([w, x, y, z])[:3, :3] @ [0, 1, 0]
    assert turned == pytest.approx(axis[:, 2])
    assert shapes["shapes"][1]["capsule"]["height"] == pytest.approx(1.2)


def test_cli_colliders_flag_writes_primitives(tmp_path, ell):
    from convexdecomp.cli import main

    ell.export(tmp_path / "ell.stl")
    assert main(["decompose", str(tmp_path / "ell.stl"), "--epsilon-coacd", str(EPS),
                 "--colliders", "auto", "-o", str(tmp_path / "ell.xml"),
                 "-o", str(tmp_path / "ell.glb"), "--quiet"]) == 0
    geoms = ET.parse(tmp_path / "ell.xml").getroot().findall(".//geom")
    assert any(g.get("type") == "box" for g in geoms)
    shapes, _ = _shapes_and_bodies(glb_json((tmp_path / "ell.glb").read_bytes()))
    assert "box" in [s["type"] for s in shapes["shapes"]]
    with pytest.raises(SystemExit):  # argparse names the choices in one line
        main(["decompose", str(tmp_path / "ell.stl"), "--colliders", "spheres",
              "-o", str(tmp_path / "x.xml")])


# --- disjoint hulls -----------------------------------------------------------------


@pytest.fixture(scope="module")
def ell_plain(ell):
    return decompose_solid(ell, epsilon_coacd=EPS)


@pytest.fixture(scope="module")
def ell_disjoint(ell):
    return decompose_solid(ell, epsilon_coacd=EPS, disjoint=True)


def test_disjoint_hulls_do_not_overlap_where_the_default_ones_do(ell, ell_plain,
                                                                  ell_disjoint):
    from convexdecomp.solid.disjoint import pairwise_overlap

    volume = float(ell.volume)
    before = sum(pairwise_overlap(list(ell_plain.hulls)).values())
    assert before > 1e-3 * volume  # the rims overlap: there is something to remove
    assert ell_disjoint.overlap_volume <= 1e-6 * volume
    assert len(ell_disjoint.hulls) == len(ell_plain.hulls)  # no hull added
    data = ell_disjoint.to_dict()
    assert data["overlap_volume"] == pytest.approx(ell_disjoint.overlap_volume)
    assert data["metadata"]["disjoint"]["clipped_pairs"] >= 1
    assert "overlap_volume" not in ell_plain.to_dict()  # nothing new for the default


def test_disjoint_hulls_keep_the_collision_aware_fit(ell, ell_disjoint):
    # The engine's bound, and the benchmark's judge (which the clipping never saw):
    # nothing sticks out past epsilon, and the surface is covered within it.
    assert ell_disjoint.max_concavity * ell_disjoint.R <= ell_disjoint.epsilon_abs
    judge = collision_hausdorff(ell, list(ell_disjoint.hulls), samples=20_000)
    assert judge["protrusion"] <= EPS and judge["uncovered"] <= EPS


def test_overlap_is_the_exact_intersection_volume():
    from convexdecomp.solid.disjoint import intersection_volume

    a = trimesh.creation.box((2.0, 2.0, 2.0))
    turn = trimesh.transformations.rotation_matrix(np.pi / 4, (0, 0, 1))
    b = trimesh.creation.box((2.0, 2.0, 2.0), transform=turn)
    # The cube and itself turned 45 degrees about z share an octagonal prism:
    # side 2, cut corners of legs 2 - sqrt(2) ... area 8 (sqrt(2) - 1), height 2.
    assert intersection_volume(a, b) == pytest.approx(2 * 8 * (np.sqrt(2) - 1), rel=1e-9)


def _urdf_mass(path: Path) -> tuple[float, np.ndarray]:
    inertial = ET.parse(path).getroot().find(".//inertial")
    i = inertial.find("inertia").attrib
    tensor = np.array([[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]],
                       [i["ixz"], i["iyz"], i["izz"]]], dtype=float)
    return float(inertial.find("mass").get("value")), tensor


def _mjcf_mass(path: Path) -> tuple[float, np.ndarray]:
    inertial = ET.parse(path).getroot().find(".//inertial")
    xx, yy, zz, xy, xz, yz = (float(v) for v in inertial.get("fullinertia").split())
    tensor = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    return float(inertial.get("mass")), tensor


def test_disjoint_urdf_and_mjcf_mass_is_the_solid_within_one_percent(tmp_path, ell,
                                                                       ell_disjoint):
    props = ell.mass_properties
    mass, inertia = 1000.0 * props["mass"], 1000.0 * props["inertia"]
    done: set = set()  # the URDF's and MJCF's shared mesh folder: this run's own
    done.update(write_solid_output(ell_disjoint, tmp_path / "ell.urdf", visual=ell))
    write_solid_output(ell_disjoint, tmp_path / "ell.xml", visual=ell, written=done)
    for got_mass, got_inertia in (_urdf_mass(tmp_path / "ell.urdf"),
                                  _mjcf_mass(tmp_path / "ell.xml")):
        assert got_mass == pytest.approx(mass, rel=0.01)
        assert np.abs(got_inertia - inertia).max() <= 0.01 * np.abs(inertia).max()


@pytest.mark.parametrize("source, words", [
    ("points", "disjoint=True clips a mesh's hulls apart; this input is a point set"),
    ("grid", "this input is a grid"),
    ("yes", "disjoint must be True or False"),
])
def test_bad_disjoint_requests_are_one_clear_line(ell, source, words):
    if source == "points":
        args = (np.random.default_rng(0).random((500, 3)),), {"epsilon_abs": 0.2,
                                                              "disjoint": True}
    elif source == "grid":
        args = (np.ones((8, 8, 8), bool),), {"epsilon_abs": 2.0, "disjoint": True}
    else:
        args = (ell,), {"epsilon_coacd": EPS, "disjoint": "yes"}
    with pytest.raises(ParameterError, match=words) as info:
        decompose_solid(*args[0], **args[1])
    assert "\n" not in str(info.value)


def test_disjoint_on_a_2d_input_is_refused_in_one_line(tmp_path, capsys):
    from convexdecomp.cli import main

    square = Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])
    with pytest.raises(ParameterError, match="disjoint is for 3D inputs"):
        decompose(square, disjoint=True)
    (tmp_path / "square.geojson").write_text(json.dumps(
        {"type": "Polygon", "coordinates": [list(map(list, square.exterior.coords))]}))
    assert main(["decompose", str(tmp_path / "square.geojson"), "--disjoint",
                 "-o", str(tmp_path / "s.json")]) != 0
    err = capsys.readouterr().err.strip()
    assert "--disjoint" in err and len(err.splitlines()) == 1


def test_cli_disjoint_flag_reports_the_overlap(tmp_path, ell):
    from convexdecomp.cli import main

    ell.export(tmp_path / "ell.stl")
    assert main(["decompose", str(tmp_path / "ell.stl"), "--epsilon-coacd", str(EPS),
                 "--disjoint", "-o", str(tmp_path / "ell.json"), "--quiet"]) == 0
    data = json.loads((tmp_path / "ell.json").read_text())
    assert data["overlap_volume"] <= 1e-6 * float(ell.volume)
    assert data["metadata"]["disjoint"]["overlap_fraction_before"] > 0


@pytest.mark.parametrize("inverted", [False, True])
def test_mesh_mass_in_blocks_is_trimeshs_anywhere_and_either_winding(monkeypatch, inverted):
    from convexdecomp.solid import mass

    blob = trimesh.creation.icosphere(3)
    blob.vertices *= [1.0, 0.6, 0.3]
    blob.vertices[:, 0] += 0.4 * blob.vertices[:, 1] ** 2  # no symmetry to hide an error
    blob.apply_translation([1e6, -3e5, 7.0])
    want = blob.mass_properties
    if inverted:
        blob.invert()
    monkeypatch.setattr(mass, "MASS_BLOCK", 97)  # many uneven blocks
    got = mass.mesh_mass_properties(blob)
    assert got["volume"] == pytest.approx(want["volume"], rel=1e-12)
    np.testing.assert_allclose(got["center_mass"], want["center_mass"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(got["inertia"], want["inertia"], rtol=0,
                               atol=1e-9 * np.abs(want["inertia"]).max())
