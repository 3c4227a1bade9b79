"""A body with ``auto`` colliders rests on a floor as its mesh does (issue 39): every
collider on a face of the mesh's hull the body can rest on reaches that face and none
passes it, so a chair stands level on all its legs."""

from dataclasses import replace

import numpy as np
import pytest
import trimesh

from convexdecomp.solid import decompose_solid
from convexdecomp.solid.envelope import REST_TILT, Envelope
from convexdecomp.solid.exports import write_solid_output
from convexdecomp.solid.primitives import Collider

T = trimesh.transformations
EPS = 0.05  # CoACD's units


def _chair(lean_degrees: float = 3.0):
    """A seat on four legs 0.45 tall, two uprights leaning back from it and a rail: with
    the old fit, one back leg's part took a capsule whose pole stood 4.5 mm below the
    others' ends."""
    lean = np.radians(lean_degrees)
    parts = [trimesh.creation.box((0.40, 0.40, 0.018), T.translation_matrix((0, 0, 0.45)))]
    for x in (-0.17, 0.17):
        for y in (-0.17, 0.17):
            parts.append(trimesh.creation.box((0.03, 0.03, 0.45),
                                              T.translation_matrix((x, y, 0.225))))
        upright = trimesh.creation.box((0.03, 0.03, 0.45))
        upright.apply_transform(T.rotation_matrix(-lean, (1, 0, 0)))
        upright.apply_translation((x, 0.17 + 0.225 * np.sin(lean), 0.448 + 0.225 * np.cos(lean)))
        parts.append(upright)
    parts.append(trimesh.creation.box((0.37, 0.015, 0.09), T.translation_matrix(
        (0, 0.17 + 0.4 * np.sin(lean), 0.448 + 0.4 * np.cos(lean)))))
    return trimesh.util.concatenate(parts)


@pytest.fixture(scope="module")
def chair():
    return _chair()


@pytest.fixture(scope="module")
def chair_auto(chair):
    return decompose_solid(chair, epsilon_coacd=EPS, colliders="auto")


def _lowest(collider, result) -> float:
    if collider.is_primitive:
        return -float(collider.support(np.array([[0.0, 0, -1]]))[0])
    return float(result.hulls[collider.parts[0]].vertices[:, 2].min())


def test_every_leg_collider_stands_on_the_floor_plane(chair, chair_auto):
    floor = chair.bounds[0, 2]
    legs = [c for c in chair_auto.colliders
            if min(chair_auto.hulls[p].vertices[:, 2].min() for p in c.parts) < floor + 1e-9]
    assert len(legs) == 4
    assert any(c.is_primitive for c in legs)
    # Level to the rounding of the collider files: REST_TILT over legs 0.48 m apart
    # would allow 1.2 mm; the fit puts them on the plane itself.
    assert max(abs(_lowest(c, chair_auto) - floor) for c in legs) < 1e-6
    # and nothing of any collider below the floor
    assert min(_lowest(c, chair_auto) for c in chair_auto.colliders) > floor - 1e-6


def test_auto_chair_rests_level_on_four_legs_in_mujoco(tmp_path, chair, chair_auto):
    mujoco = pytest.importorskip("mujoco")
    xml = write_solid_output(chair_auto, tmp_path / "chair.xml")[0]
    spec = mujoco.MjSpec.from_file(str(xml))
    floor = spec.worldbody.add_geom()
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [0, 0, 1]
    spec.bodies[1].pos = [0, 0, 0.04 - chair.bounds[0, 2]]
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=1000)  # 2 s
    touching = {int(g) for c in data.contact[:data.ncon] for g in c.geom if g}
    assert len(touching) == 4  # all four legs, not three
    assert np.linalg.norm(data.qvel) < 1e-3
    tilt = 2 * np.arccos(min(1.0, abs(data.qpos[3])))  # from upright, as the mesh stands
    assert tilt < REST_TILT


def _bar():
    return [trimesh.creation.box((1.0, 1, 1)).apply_translation((x, 0, 0)) for x in (-0.5, 0.5)]


def test_a_short_box_is_moved_onto_the_faces_and_a_low_capsule_raised():
    envelope = Envelope(_bar(), 1e-3)
    short = Collider("box", (1,), np.array([0.5, 0, 0.05]), half_extents=np.full(3, 0.45))
    moved = envelope.fit(short)
    assert np.allclose(moved.support(np.eye(3)), [1.0, 0.5, 0.5])
    assert np.allclose(moved.support(-np.eye(3)), [-0.05, 0.5, 0.5])  # its inner end stays
    low = Collider("capsule", (1,), np.array([0.5, 0, -0.2]), np.eye(3)[:, [1, 2, 0]],
                   radius=0.5, half_height=0.1)  # along x, poking 0.2 below the bar
    raised = envelope.fit(low)
    assert raised is not None
    assert raised.support(np.array([[0.0, 0, -1]]))[0] == pytest.approx(0.5)


def test_a_primitive_that_cannot_keep_to_the_faces_is_refused():
    envelope = Envelope(_bar(), 1e-3)
    # too thin to reach both sides of the bar, which its half touches
    assert envelope.fit(Collider("sphere", (1,), np.array([0.5, 0, 0]), radius=0.3)) is None
    # too wide: past the sides whatever it is moved by
    wide = Collider("cylinder", (1,), np.array([0.5, 0, 0]), radius=0.6, half_height=0.5)
    assert envelope.fit(wide) is None
    assert not envelope.sticks_out(np.array([[0.9, 0.5, 0.5]]))
    assert envelope.sticks_out(np.array([[0.9, 0.5, 0.52]]))


@pytest.mark.parametrize(("sections", "faces"), [(24, 2), (12, 14)])
def test_a_round_bar_rests_on_its_ends_not_on_narrow_sides(sections, faces):
    # A 24-sided bar must be tipped 7.5 degrees to roll off a side (not a face it rests
    # on: a round primitive may roll there); a 12-sided one 15 degrees (it rests).
    bar = trimesh.creation.cylinder(radius=0.5, height=1.0, sections=sections)
    assert len(Envelope([bar], 1e-3).planes) == faces


def test_feet_a_millimetre_uneven_are_one_face_to_stand_on():
    feet = [trimesh.creation.box((0.03, 0.03, 0.45)).apply_translation((x, y, 0.225 + dz))
            for (x, y), dz in zip([(-0.2, -0.2), (0.2, -0.2), (-0.2, 0.2), (0.2, 0.2)],
                                  [0.0, 0.001, 0.0005, 0.0], strict=True)]
    seat = trimesh.creation.box((0.45, 0.45, 0.03)).apply_translation((0, 0, 0.46))
    envelope = Envelope([*feet, seat], 1e-4)
    down = envelope.planes[envelope.planes[:, 2] < -0.99]
    assert len(down) == 1
    assert all(len(envelope.touched((i,))) >= 1 for i in range(4))


def test_only_hulls_off_the_faces_it_rests_on_are_simplified():
    from scipy.spatial import cKDTree

    from convexdecomp.solid.colliders import simplify_hull_colliders

    ball = trimesh.creation.icosphere(subdivisions=3)  # 642 corners, inside the drum
    drum = trimesh.creation.cylinder(radius=1.6, height=3.0, sections=64)  # 128 corners
    envelope = Envelope([ball, drum], 1e-3)
    assert len(envelope.planes) == 2  # its ends (its 64 sides are too narrow)
    assert envelope.stands_on(drum.vertices) and not envelope.stands_on(ball.vertices)
    solid = cKDTree(np.vstack([ball.vertices * s for s in np.linspace(0, 1.3, 14)]))
    colliders = (Collider("hull", (0,)), Collider("hull", (1,)))
    _, hulls, _ = simplify_hull_colliders(colliders, [ball, drum], [0.0, 0.0], 0.3, 0.25,
                                          solid)
    assert len(hulls[0].vertices) < 100  # off the floor: fewer corners
    assert len(hulls[1].vertices) == len(drum.vertices)  # on it: all its own


def test_hulls_standing_on_the_floor_keep_every_digit_in_mjcf(tmp_path):
    import re

    # A hexagonal foot (no primitive within the bound) under an offset post.
    foot = trimesh.creation.cylinder(radius=0.5, height=0.1, sections=6)
    post = trimesh.creation.box((0.15, 0.15, 0.8)).apply_translation((0.2, 0, 0.45))
    lamp = trimesh.util.concatenate([foot, post])
    result = decompose_solid(lamp, epsilon_coacd=EPS, colliders="auto")
    floor = lamp.bounds[0, 2]
    hulls = [c for c in result.colliders if not c.is_primitive]
    standing = [c for c in hulls if result.hulls[c.parts[0]].vertices[:, 2].min() < floor + 1e-9]
    assert standing and all(c.exact for c in standing)
    assert not any(c.exact for c in hulls if c not in standing)
    # The same hulls unmarked are rounded to the collider files' step (<= epsilon / 1000).
    unmarked = replace(result, colliders=tuple(replace(c, exact=False)
                                               for c in result.colliders))
    for body, exact in ((result, True), (unmarked, False)):
        text = write_solid_output(body, tmp_path / f"lamp_{exact}.xml")[0].read_text()
        for c in standing:
            found = re.search(rf'<mesh name="hull_{c.parts[0]}" vertex="([^"]*)"', text)
            written = np.array(found.group(1).split(), dtype=float).reshape(-1, 3)
            gap = np.abs(written - result.hulls[c.parts[0]].vertices).max()
            assert gap == 0 if exact else 0 < gap <= result.epsilon_abs / 1000
