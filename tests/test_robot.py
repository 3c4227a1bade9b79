"""Robots in, robots out (issue 39): URDF and MJCF robots built here from small meshes,
decomposed, and loaded by pybullet and MuJoCo from the output's own folder."""

import hashlib
import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial import ConvexHull
from shapely.geometry import Polygon

from convexdecomp import RobotError, decompose_robot
from convexdecomp.cli import main
from convexdecomp.robot.paths import package_folders, resolve_reference

L_OUTLINE = [(0, 0), (0.3, 0), (0.3, 0.1), (0.1, 0.1), (0.1, 0.3), (0, 0.3)]  # metres

URDF = """<?xml version="1.0"?>
<robot name="toy">
  <!-- a comment that must survive -->
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="base">
    <inertial><mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename="package://toy_description/meshes/l.stl"/></geometry>
      <material name="grey"/></visual>
    <collision><origin xyz="0 0 0.05" rpy="0 0 0.4"/>
      <geometry><mesh filename="package://toy_description/meshes/l.stl"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0.3 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="5" velocity="1"/></joint>
  <link name="arm">
    <inertial><mass value="1"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename="../meshes/box.stl" scale="2 1 1"/></geometry></visual>
    <collision><origin xyz="0.1 0 0" rpy="0.3 0 0"/>
      <geometry><mesh filename="../meshes/box.stl" scale="2 1 1"/></geometry></collision>
    <collision><origin xyz="0 0 0.2"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry></collision>
  </link>
  <joint name="j2" type="revolute"><parent link="arm"/><child link="hand"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="5" velocity="1"/></joint>
  <link name="hand">
    <inertial><mass value="0.5"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0.1 0"/>
      <geometry><mesh filename="../meshes/box.stl" scale="2 1 1"/></geometry></collision>
  </link>
  <transmission name="t1"><type>transmission_interface/SimpleTransmission</type>
    <joint name="j1"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
  </transmission>
  <gazebo><plugin name="control" filename="libgazebo_ros_control.so"/></gazebo>
</robot>
"""

MJCF = """<mujoco model="toy">
  <compiler angle="degree" meshdir="assets/meshes"/>
  <default>
    <default class="collision"><geom type="mesh" group="3" friction="0.8 0.01 0.001"/></default>
    <default class="visual"><geom type="mesh" contype="0" conaffinity="0" group="1"/></default>
  </default>
  <asset>
    <mesh name="l" file="l.stl"/>
    <mesh name="box" file="box.stl" scale="2 1 1"/>
  </asset>
  <!-- a comment that must survive -->
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="base" pos="0 0 0.5">
      <freejoint/>
      <geom class="collision" mesh="l" euler="0 0 20"/>
      <geom class="visual" mesh="l" euler="0 0 20"/>
      <include file="parts/arm.xml"/>
    </body>
  </worldbody>
  <actuator><motor name="m" joint="hinge"/></actuator>
</mujoco>
"""

ARM = """<mujoco>
  <body name="arm" pos="0.3 0 0.2">
    <joint name="hinge" type="hinge" axis="0 0 1"/>
    <geom class="collision" mesh="box" pos="0.1 0 0" euler="30 0 0"/>
    <geom class="visual" mesh="box" pos="0.1 0 0" euler="30 0 0"/>
  </body>
</mujoco>
"""


def tree_hash(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def write_meshes(folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    trimesh.creation.extrude_polygon(Polygon(L_OUTLINE), 0.1).export(folder / "l.stl")
    trimesh.creation.box((0.2, 0.1, 0.1)).export(folder / "box.stl")


@pytest.fixture(scope="module")
def urdf_robot(tmp_path_factory):
    """A ROS-style package: package.xml, meshes/, urdf/toy.urdf (package:// and
    relative references, a mesh shared by two links), decomposed once with a cache."""
    root = tmp_path_factory.mktemp("urdf")
    package = root / "src" / "toy_pkg"  # folder name differs: found by its package.xml
    write_meshes(package / "meshes")
    (package / "package.xml").write_text("<package><name>toy_description</name></package>")
    (package / "urdf").mkdir()
    (package / "urdf" / "toy.urdf").write_text(URDF)
    before = tree_hash(root / "src")
    cache = root / "cache"
    report = decompose_robot(package / "urdf" / "toy.urdf", root / "out1" / "toy.urdf",
                             jobs=2, cache=cache)
    return root, package / "urdf" / "toy.urdf", report, before, cache


@pytest.fixture(scope="module")
def mjcf_robot(tmp_path_factory):
    root = tmp_path_factory.mktemp("mjcf")
    robot = root / "robot"
    write_meshes(robot / "assets" / "meshes")
    (robot / "parts").mkdir()
    (robot / "parts" / "arm.xml").write_text(ARM)
    (robot / "toy.xml").write_text(MJCF)
    before = tree_hash(robot)
    report = decompose_robot(robot / "toy.xml", root / "out" / "toy.xml", jobs=1,
                             cache=root / "cache")
    return root, robot / "toy.xml", report, before


PYBULLET = """
import json, sys
import numpy as np
import pybullet as p
client = p.connect(p.DIRECT)
out = {}
for key, path in (("original", sys.argv[1]), ("output", sys.argv[2])):
    body = p.loadURDF(path, useFixedBase=True, physicsClientId=client)
    joints = [p.getJointInfo(body, j, physicsClientId=client)
              for j in range(p.getNumJoints(body, physicsClientId=client))]
    shapes = [len(p.getCollisionShapeData(body, i, physicsClientId=client))
              for i in range(-1, len(joints))]
    out[key] = {"joints": [j[1].decode() for j in joints],
                "links": [j[12].decode() for j in joints],
                "shapes": shapes,
                "visuals": len(p.getVisualShapeData(body, physicsClientId=client))}
    p.removeBody(body, physicsClientId=client)
body = p.loadURDF(sys.argv[2], basePosition=[0, 0, 1], physicsClientId=client)
p.setGravity(0, 0, -9.81, physicsClientId=client)
for j in range(p.getNumJoints(body, physicsClientId=client)):
    p.setJointMotorControl2(body, j, p.VELOCITY_CONTROL, targetVelocity=1, force=2,
                            physicsClientId=client)
for _ in range(500):
    p.stepSimulation(physicsClientId=client)
states = [p.getLinkState(body, j, physicsClientId=client)[0]
          for j in range(p.getNumJoints(body, physicsClientId=client))]
out["finite"] = bool(np.isfinite(np.array(states)).all())
print(json.dumps(out))
"""


def pybullet_load(original: Path, output: Path) -> dict:
    """Both robots in pybullet (DIRECT), in a subprocess: pybullet prints its banner
    from C, which no redirection in this process would catch."""
    pytest.importorskip("pybullet")
    done = subprocess.run([sys.executable, "-c", PYBULLET, str(original), str(output)],
                          capture_output=True, text=True, cwd=output.parent)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def assert_convex(vertices: np.ndarray, size: float) -> None:
    """Every vertex on its own hull's boundary, to 1e-5 of the link's size."""
    hull = ConvexHull(vertices)
    distance = vertices @ hull.equations[:, :3].T + hull.equations[:, 3]
    assert distance.max() <= 1e-5 * size  # inside every facet plane
    assert np.abs(distance).min(axis=1).max() <= 1e-5 * size  # on some facet


def test_urdf_report_decomposes_the_shared_mesh_once(urdf_robot):
    _, _, report, _, _ = urdf_robot
    rows = {(r.link, r.mesh): r for r in report.rows}
    assert set(rows) == {("base", "package://toy_description/meshes/l.stl"),
                         ("arm", "../meshes/box.stl"), ("hand", "../meshes/box.stl")}
    assert report.links == 3 and report.meshes == 2
    arm, hand = rows["arm", "../meshes/box.stl"], rows["hand", "../meshes/box.stl"]
    assert [arm.shared, hand.shared].count(True) == 1
    assert arm.hulls == hand.hulls == 1 and arm.triangles == 12
    assert rows["base", "package://toy_description/meshes/l.stl"].hulls >= 2
    assert not any(r.cached for r in report.rows) and not report.warnings
    assert "3 links, 2 meshes" in report.table()


def test_urdf_output_keeps_everything_but_the_decomposed_collisions(urdf_robot):
    root, source, report, _, _ = urdf_robot
    text = (root / "out1" / "toy.urdf").read_text()
    assert "a comment that must survive" in text
    robot = ET.fromstring(text)
    assert robot.find("transmission/joint").get("name") == "j1"
    assert robot.find("gazebo/plugin").get("filename") == "libgazebo_ros_control.so"
    links = {link.get("name"): link for link in robot.findall("link")}
    arm = links["arm"]
    assert arm.find("collision/geometry/cylinder") is not None  # a primitive stays
    meshes = [c.find("geometry/mesh") for c in arm.findall("collision")]
    hulls = [m.get("filename") for m in meshes if m is not None]
    assert hulls and all(h.startswith("meshes/arm/") for h in hulls)
    for collision in arm.findall("collision"):
        if collision.find("geometry/mesh") is not None:  # the original element's origin
            assert collision.find("origin").attrib == {"xyz": "0.1 0 0", "rpy": "0.3 0 0"}
    visual = links["base"].find("visual/geometry/mesh").get("filename")
    assert not visual.startswith("package://")
    assert (root / "out1" / visual).resolve() == (source.parent.parent / "meshes" / "l.stl")
    assert links["base"].find("visual/material").get("name") == "grey"
    assert len(report.files) == 1 + report.hulls


def test_urdf_output_loads_in_pybullet_with_the_same_links_and_colliders_in_place(urdf_robot):
    root, source, report, _, _ = urdf_robot
    # pybullet knows no ROS packages: the original as pybullet can load it, beside itself
    package = source.parent.parent
    plain = root / "plain" / "toy.urdf"
    plain.parent.mkdir(exist_ok=True)
    plain.write_text(source.read_text().replace("package://toy_description/", f"{package}/")
                     .replace("../meshes/", f"{package}/meshes/"))
    out = pybullet_load(plain, root / "out1" / "toy.urdf")
    original, output = out["original"], out["output"]
    assert output["joints"] == original["joints"] == ["j1", "j2"]
    assert output["links"] == original["links"]
    assert output["visuals"] >= original["visuals"]
    # the base's one mesh became its hulls; the arm keeps its cylinder beside its hull
    hulls = {r.link: r.hulls for r in report.rows}
    assert original["shapes"][:2] == [1, 2]
    assert output["shapes"][:2] == [hulls["base"], hulls["arm"] + 1]
    assert out["finite"]
    # pybullet's boxes bound each shape's own box turned (loose for a turned mesh), so
    # the boxes are measured on the files: every collision mesh placed by its origin
    before, after = urdf_collision_boxes(plain), urdf_collision_boxes(root / "out1" / "toy.urdf")
    assert set(before) == set(after) == {"base", "arm", "hand"}
    for link, box in before.items():
        size = float(np.max(box[1] - box[0]))
        assert np.abs(after[link] - box).max() <= 0.10 * size


def urdf_collision_boxes(urdf: Path) -> dict[str, np.ndarray]:
    """Per link, the box (link frame) of its collision meshes' vertices, each scaled and
    placed by its origin (primitives left out: they are not decomposed)."""
    boxes = {}
    for link in ET.parse(urdf).getroot().findall("link"):
        points = []
        for collision in link.findall("collision"):
            mesh = collision.find("geometry/mesh")
            if mesh is None:
                continue
            vertices = np.asarray(trimesh.load(urdf.parent / mesh.get("filename"),
                                               force="mesh").vertices)
            vertices = vertices * [float(s) for s in mesh.get("scale", "1 1 1").split()]
            origin = collision.find("origin")
            xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None
                                      else "0 0 0").split()]
            rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None
                                      else "0 0 0").split()]
            matrix = trimesh.transformations.euler_matrix(*rpy, axes="sxyz")[:3, :3]
            points.append(vertices @ matrix.T + xyz)
        if points:
            boxes[link.get("name")] = np.array([np.vstack(points).min(axis=0),
                                                np.vstack(points).max(axis=0)])
    return boxes


def test_every_urdf_hull_file_is_convex(urdf_robot):
    root, _, report, _, _ = urdf_robot
    files = sorted((root / "out1" / "meshes").rglob("*.obj"))
    assert len(files) == report.hulls
    for name in files:
        mesh = trimesh.load(name, force="mesh")
        assert_convex(np.asarray(mesh.vertices), 0.4)


def test_the_input_folder_is_not_written(urdf_robot, mjcf_robot):
    root, _, _, before, _ = urdf_robot
    assert tree_hash(root / "src") == before
    root, source, _, before = mjcf_robot
    assert tree_hash(source.parent) == before


def test_a_second_run_takes_every_mesh_from_the_cache_and_writes_the_same_bytes(urdf_robot):
    root, source, first, _, cache = urdf_robot
    second = decompose_robot(source, root / "out2" / "toy.urdf", cache=cache, jobs=2)
    assert [r.cached for r in second.rows if not r.shared] == [True, True]
    assert [(r.link, r.hulls) for r in second.rows] == [(r.link, r.hulls) for r in first.rows]
    assert tree_hash(root / "out2") == tree_hash(root / "out1")
    changed = decompose_robot(source, root / "out3" / "toy.urdf", cache=cache, jobs=1,
                              epsilon_coacd=0.08)  # other options: decomposed anew
    assert not any(r.cached for r in changed.rows)


def test_an_existing_output_is_refused_without_force_and_left_as_it_was(urdf_robot, capsys):
    root, source, _, _, cache = urdf_robot
    before = tree_hash(root / "out1")
    status = main(["robot", str(source), "-o", str(root / "out1" / "toy.urdf"),
                   "--cache", str(cache)])
    err = capsys.readouterr().err
    assert status == 2 and "--force" in err and len(err.strip().splitlines()) == 1
    assert tree_hash(root / "out1") == before


def broken_copy(tmp_path: Path, old: str, new: str) -> Path:
    package = tmp_path / "toy_description"
    write_meshes(package / "meshes")
    (package / "urdf").mkdir()
    (package / "urdf" / "toy.urdf").write_text(URDF.replace(old, new, 1))
    return package / "urdf" / "toy.urdf"


@pytest.mark.parametrize("old, new, words", [
    ('filename="../meshes/box.stl" scale="2 1 1"/></geometry></collision>\n    <collision>',
     'filename="../meshes/gone.stl" scale="2 1 1"/></geometry></collision>\n    <collision>',
     ["'arm'", "gone.stl", "does not exist"]),
    ("package://toy_description/meshes/l.stl\"/></geometry>\n      <material",
     "package://no_such_pkg/meshes/l.stl\"/></geometry>\n      <material",
     ["'base'", "no_such_pkg", "--package"]),
    ("<link name=\"hand\">", "<link name=\"hand\"", ["toy.urdf", "not valid XML"]),
], ids=["missing mesh", "unknown package", "broken xml"])
def test_a_broken_reference_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, old,
                                                                    new, words):
    source = broken_copy(tmp_path, old, new)
    out = tmp_path / "out"
    status = main(["robot", str(source), "-o", str(out / "toy.urdf"), "--no-cache"])
    err = capsys.readouterr().err.strip()
    assert status == 2 and len(err.splitlines()) == 1, err
    for word in words:
        assert word in err
    assert not out.exists()


def test_output_inside_the_input_folder_is_refused(urdf_robot, capsys):
    _, source, _, _, _ = urdf_robot
    status = main(["robot", str(source), "-o", str(source.parent / "x" / "toy.urdf")])
    assert status == 2 and "never written" in capsys.readouterr().err
    assert not (source.parent / "x").exists()


def test_hull_files_among_the_robots_own_meshes_are_refused_even_with_force(urdf_robot,
                                                                           capsys):
    root, source, _, _, _ = urdf_robot
    package = source.parent.parent  # holds meshes/: the output's meshes/ would be it
    before = tree_hash(root / "src")
    status = main(["robot", str(source), "-o", str(package / "toy.urdf"), "--force"])
    assert status == 2 and "never written" in capsys.readouterr().err
    assert tree_hash(root / "src") == before


def test_a_mesh_that_does_not_decompose_keeps_its_element_with_a_warning(tmp_path):
    package = tmp_path / "toy_description"
    write_meshes(package / "meshes")
    flat = trimesh.Trimesh([[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0], [0, 0.1, 0]],
                           [[0, 1, 2], [0, 2, 3]], process=False)
    flat.export(package / "meshes" / "flat.stl")
    (package / "urdf").mkdir()
    text = URDF.replace('<collision><origin xyz="0 0.1 0"/>\n      <geometry><mesh filename='
                        '"../meshes/box.stl" scale="2 1 1"/>',
                        '<collision><origin xyz="0 0.1 0"/>\n      <geometry><mesh filename='
                        '"../meshes/flat.stl"/>')
    (package / "urdf" / "toy.urdf").write_text(text)
    report = decompose_robot(package / "urdf" / "toy.urdf", tmp_path / "out" / "toy.urdf",
                             jobs=1, cache=tmp_path / "cache")
    hand = [r for r in report.rows if r.link == "hand"][0]
    assert hand.hulls == 0 and "flat" in hand.warning and report.warnings
    robot = ET.parse(tmp_path / "out" / "toy.urdf").getroot()
    mesh = robot.find("link[@name='hand']/collision/geometry/mesh").get("filename")
    assert (tmp_path / "out" / mesh).resolve() == package / "meshes" / "flat.stl"


def test_from_visual_adds_colliders_to_a_robot_with_visual_meshes_alone(tmp_path):
    folder = tmp_path / "robot"
    write_meshes(folder)
    (folder / "r.urdf").write_text(
        '<robot name="r"><link name="only"><visual><origin xyz="0 0 1"/><geometry><mesh '
        'filename="box.stl"/></geometry></visual></link></robot>')
    report = decompose_robot(folder / "r.urdf", tmp_path / "out" / "r.urdf", source="visual",
                             jobs=1, cache=False)
    assert [(r.link, r.hulls) for r in report.rows] == [("only", 1)]
    link = ET.parse(tmp_path / "out" / "r.urdf").getroot().find("link")
    assert [c.tag for c in link] == ["visual", "collision"]
    assert link.find("collision/origin").get("xyz") == "0 0 1"


def test_package_lookup_order(tmp_path, monkeypatch):
    robot = tmp_path / "ws" / "src" / "a_pkg" / "urdf" / "r.urdf"
    robot.parent.mkdir(parents=True)
    (tmp_path / "ws" / "src" / "b_pkg" / "meshes").mkdir(parents=True)
    elsewhere = tmp_path / "ros" / "c_pkg"
    elsewhere.mkdir(parents=True)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ros"))
    assert package_folders("a_pkg", robot) == [tmp_path / "ws" / "src" / "a_pkg"]
    assert package_folders("b_pkg", robot) == [tmp_path / "ws" / "src" / "b_pkg"]
    assert package_folders("c_pkg", robot) == [elsewhere]
    assert package_folders("c_pkg", robot, {"c_pkg": tmp_path}) == [tmp_path, elsewhere]
    assert resolve_reference("package://b_pkg/meshes/x.stl", robot.parent, robot) == (
        tmp_path / "ws" / "src" / "b_pkg" / "meshes" / "x.stl")
    with pytest.raises(RobotError, match="--package d_pkg=DIR"):
        resolve_reference("package://d_pkg/x.stl", robot.parent, robot)


def test_mjcf_output_loads_in_mujoco_from_its_folder_with_the_same_bodies(mjcf_robot):
    mujoco = pytest.importorskip("mujoco")
    root, source, report, _ = mjcf_robot
    out = root / "out" / "toy.xml"
    assert "a comment that must survive" in out.read_text()
    assert {r.link for r in report.rows} == {"base", "arm"}  # the arm came by <include>
    original, output = mujoco.MjModel.from_xml_path(str(source)), \
        mujoco.MjModel.from_xml_path(str(out))
    for what in ("nbody", "njnt", "nu"):
        assert getattr(output, what) == getattr(original, what)
    assert abs(output.body_mass - original.body_mass).max() < 1e-9  # hulls have mass 0
    visual = (output.geom_contype == 0) & (output.geom_conaffinity == 0)
    assert visual.sum() >= ((original.geom_contype == 0) & (original.geom_conaffinity == 0)).sum()
    data = mujoco.MjData(output)
    data.ctrl[:] = 0.5
    for _ in range(500):
        mujoco.mj_step(output, data)
    assert np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()


def collision_boxes(mujoco, model) -> dict[int, np.ndarray]:
    """Per body, the box (in the world, at the initial pose) of its colliding mesh
    geoms' vertices."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    boxes: dict[int, list] = {}
    for g in range(model.ngeom):
        if model.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH or not (
                model.geom_contype[g] or model.geom_conaffinity[g]):
            continue
        m = model.geom_dataid[g]
        start, count = model.mesh_vertadr[m], model.mesh_vertnum[m]
        local = model.mesh_vert[start:start + count]
        world = local @ data.geom_xmat[g].reshape(3, 3).T + data.geom_xpos[g]
        boxes.setdefault(int(model.geom_bodyid[g]), []).append(world)
    return {b: np.array([np.vstack(v).min(axis=0), np.vstack(v).max(axis=0)])
            for b, v in boxes.items()}


def test_mjcf_colliders_are_convex_and_where_the_original_collision_meshes_were(mjcf_robot):
    mujoco = pytest.importorskip("mujoco")
    root, source, _, _ = mjcf_robot
    original = mujoco.MjModel.from_xml_path(str(source))
    output = mujoco.MjModel.from_xml_path(str(root / "out" / "toy.xml"))
    before, after = collision_boxes(mujoco, original), collision_boxes(mujoco, output)
    assert set(before) == set(after) and len(after) == 2
    for body, box in before.items():
        size = float(np.max(box[1] - box[0]))
        assert np.abs(after[body] - box).max() <= 0.10 * size
    names = [mujoco.mj_id2name(output, mujoco.mjtObj.mjOBJ_MESH, i) for i in range(output.nmesh)]
    hulls = [i for i, n in enumerate(names) if "_convex_" in n]
    assert len(hulls) >= 3  # the L in two or more, the box in one
    for i in hulls:
        start, count = output.mesh_vertadr[i], output.mesh_vertnum[i]
        assert_convex(output.mesh_vert[start:start + count].astype(float), 0.3)


def test_the_command_line_prints_the_summary_and_reports_progress(urdf_robot, capsys):
    root, source, _, _, cache = urdf_robot
    status = main(["robot", str(source), "-o", str(root / "cli" / "toy.urdf"), "--cache",
                   str(cache), "--jobs", "1"])
    captured = capsys.readouterr()
    assert status == 0 and captured.err == ""  # stderr is no terminal: no bar
    assert "3 links, 2 meshes" in captured.out and "2 cache hits" in captured.out
    seen = []
    decompose_robot(source, root / "progress" / "toy.urdf", cache=cache,
                    progress=lambda row, done, total: seen.append((row.link, done, total)))
    assert sorted(link for link, _, _ in seen) == ["arm", "base", "hand"]
    assert [(done, total) for _, done, total in seen] == [(1, 3), (2, 3), (3, 3)]


def test_mjcf_from_visual_adds_colliding_geoms_beside_the_visual_ones(mjcf_robot):
    mujoco = pytest.importorskip("mujoco")
    root, source, _, _ = mjcf_robot
    out = root / "visual" / "toy.xml"
    report = decompose_robot(source, out, source="visual", cache=root / "cache", jobs=1)
    assert {r.link for r in report.rows} == {"base", "arm"} and all(r.cached
                                                                  for r in report.rows)
    model = mujoco.MjModel.from_xml_path(str(out))
    new = [g for g in range(model.ngeom)
           if "_convex_" in (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "")]
    assert len(new) == report.hulls == 3  # the L in two, the box in one
    assert all(model.geom_group[g] == 3 and model.geom_contype[g] == 1 for g in new)
    original = mujoco.MjModel.from_xml_path(str(source))
    assert model.ngeom == original.ngeom + len(new)  # nothing else changed


def test_namespace_prefixes_are_written_as_the_file_spells_them(tmp_path):
    folder = tmp_path / "robot"
    write_meshes(folder)
    (folder / "r.urdf").write_text(
        '<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="b">'
        '<collision><geometry><mesh filename="box.stl"/></geometry></collision></link>'
        '<xacro:property name="x" value="1"/></robot>')
    decompose_robot(folder / "r.urdf", tmp_path / "out" / "r.urdf", jobs=1, cache=False)
    text = (tmp_path / "out" / "r.urdf").read_text()
    assert '<xacro:property name="x" value="1" />' in text and "ns0" not in text
