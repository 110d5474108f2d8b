"""Surface-pair contacts: a closed circle of contact, and invariance under a rigid
motion of the whole scene."""

import math

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb import contacts, load_kb, load_scene
from apo_kb.geometry.poses import matrix_from_rpy_deg
from helpers import SCENES
from scene_variants import moved_and_disturbed, solid_at_random

KB = load_kb()
CLOSED = ["round_peg_through_hole.yaml", "bolt_in_threaded_hole.yaml", "nut_on_stud.yaml"]


@pytest.mark.parametrize("name", CLOSED)
def test_a_closed_circle_samples_each_direction_once_and_has_no_mean_normal(name):
    report = contacts(load_scene(SCENES / "curved" / name, KB), kb=KB)
    ring = next(c for c in report.contacts if c.kind == "curved")
    n = ring.normals
    assert len(n) == 360
    # no two normals are the same direction (the seam at +-180 degrees once)
    cos = n @ n.T - np.eye(len(n)) * 2
    assert cos.max() < np.cos(np.radians(0.5))
    assert ring.mean_normal is None
    assert ring.to_dict()["normal"] is None


def test_a_half_circle_across_the_seam_is_one_arc():
    """The cradles' half circles: symmetric normals, a centre straight up."""
    report = contacts(load_scene(SCENES / "curved" / "bar_across_cradles.yaml", KB), kb=KB)
    for c in report.contacts:
        angles = np.degrees(np.arctan2(c.normals[:, 1], c.normals[:, 2]))
        assert len(np.unique(np.round(angles, 6))) == len(angles)
        np.testing.assert_allclose(c.mean_normal, [0, 0, 1], atol=1e-9)
    np.testing.assert_allclose(report.relation.centre, [0, 0, 1], atol=1e-9)


SCENE_FILES = sorted((SCENES / "relations").glob("*.yaml")) + [SCENES / "curved" / n for n in
                                                                 ("bar_across_cradles.yaml", "ball_in_socket.yaml", "plug_in_countersink.yaml",
                                                                  "round_peg_through_hole.yaml", "bar_in_pulley_groove.yaml")]
BASELINE = {p: contacts(load_scene(p, KB), kb=KB) for p in SCENE_FILES}


def pairs(report):
    return sorted((c.environment, c.kind, c.pair) for c in report.contacts)


@settings(max_examples=25)
@given(path=st.sampled_from(SCENE_FILES), rpy=st.tuples(*[st.floats(-180, 180)] * 3),
       shift=st.tuples(*[st.floats(-500, 500)] * 3))
def test_a_rigid_motion_of_the_whole_scene_keeps_relation_and_pairs(path, rpy, shift):
    world = load_scene(path, KB)
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = matrix_from_rpy_deg(rpy), shift
    for o in world.objects.values():
        o.object2world = t @ o.object2world
    moved, base = contacts(world, kb=KB), BASELINE[path]
    assert moved.relation.name == base.relation.name
    assert pairs(moved) == pairs(base)
    if base.relation.centre is not None and base.relation.name != "3d-e":
        np.testing.assert_allclose(moved.relation.centre, t[:3, :3] @ base.relation.centre, atol=1e-6)


# curvature_equal is only observed between two curved surfaces; a plane is not compared
@pytest.mark.parametrize("name, kind, pair, equal", [("bar_in_wider_cradle.yaml", "line", "PC-NC", False),
                                                     ("crossed_bars.yaml", "point", "PC-PC", False),
                                                     ("ball_in_wider_socket.yaml", "point", "PE-NE", False),
                                                     ("ball_on_bar.yaml", "point", "PE-PC", False),
                                                     ("thin_bar_in_pulley_groove.yaml", "point", "PC-HY", False),
                                                     ("cone_on_table.yaml", "line", "PC-PL", None),
                                                     ("ring_on_table.yaml", "line", "PE-PL", None)])
def test_curved_surfaces_of_unequal_curvature_touch_along_a_line_or_at_a_point(name, kind, pair, equal):
    report = contacts(load_scene(SCENES / "curved" / name, KB), kb=KB)
    assert report.relation.name == "3d-a"
    (c,) = report.contacts
    assert (c.kind, c.pair, c.mating.get("curvature_equal")) == (kind, pair, equal)
    np.testing.assert_allclose(c.mean_normal, [0, 0, 1], atol=1e-9)


@pytest.mark.parametrize("name, inner, kind, pair", [("bar_in_wider_cradle.yaml", "bar", "line", "PC-NC"),
                                                     ("ball_in_wider_socket.yaml", "ball", "point", "PE-NE")])
@pytest.mark.parametrize("clearance", [0.3, 1.0, 1.9, 2.5])
def test_a_clearance_below_the_distance_tolerance_still_touches_at_the_nearest_line_or_point(
        tmp_path, name, inner, kind, pair, clearance):
    """A bar or a ball a little thinner than its cradle or socket (more than the
    2 percent of equal curvature), resting on the bottom: the centres are
    closer than the 2 mm distance tolerance, and the contact is still the
    nearest line or point, in any frame."""
    scene = yaml.safe_load((SCENES / "curved" / name).read_text())
    objects = {o["id"]: o for o in scene["objects"]}
    outer = objects["cradle" if inner == "bar" else "block"]["shape"]["difference"][1]
    key = "cylinder" if inner == "bar" else "sphere"
    radius = outer[key]["radius"] - clearance
    objects[inner]["shape"][key]["radius"] = radius
    objects[inner]["pose"]["position"][2] = 40 - outer[key]["radius"] + radius if inner == "bar" \
        else 30 - outer[key]["radius"] + radius
    path = tmp_path / name
    path.write_text(yaml.safe_dump(scene))
    for rpy in [(0, 0, 0), (31, -62, 117)]:
        world = load_scene(path, KB)
        t = np.eye(4)
        t[:3, :3] = matrix_from_rpy_deg(rpy)
        for o in world.objects.values():
            o.object2world = t @ o.object2world
        report = contacts(world, kb=KB)
        (c,) = report.contacts
        assert (report.relation.name, c.kind, c.pair) == ("3d-a", kind, pair)
        np.testing.assert_allclose(c.mean_normal, t[:3, :3] @ [0, 0, 1], atol=1e-9)


@settings(max_examples=15)
@given(name=st.sampled_from(["bar_in_wider_cradle.yaml", "crossed_bars.yaml", "ball_in_wider_socket.yaml",
                             "ball_on_bar.yaml", "cone_on_table.yaml", "ring_on_table.yaml",
                             "thin_bar_in_pulley_groove.yaml"]),
       rpy=st.tuples(*[st.floats(-180, 180)] * 3), shift=st.tuples(*[st.floats(-300, 300)] * 3))
def test_unequal_curvature_contacts_move_with_the_scene(name, rpy, shift):
    world = load_scene(SCENES / "curved" / name, KB)
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = matrix_from_rpy_deg(rpy), shift
    for o in world.objects.values():
        o.object2world = t @ o.object2world
    report = contacts(world, kb=KB)
    assert report.relation.name == "3d-a" and len(report.contacts) == 1
    np.testing.assert_allclose(report.contacts[0].mean_normal, t[:3, :3] @ [0, 0, 1], atol=1e-6)


@pytest.mark.parametrize("pose, found", [({"position": [0, 0, 30]}, [("face", "PL-PL")]),
                                         ({"position": [0, 0, 30], "rpy": [180, 0, 0]}, [("point", "PC-PL")]),
                                         ({"position": [0, 0, 40]}, [])])
def test_a_cone_standing_on_its_base_or_apex_touches_with_the_cap_or_a_point(tmp_path, pose, found):
    # The side's rim lies on the table too when the cone stands on its base;
    # that is the cap's face contact, not a second line contact of the side.
    scene = yaml.safe_load((SCENES / "curved" / "cone_on_table.yaml").read_text())
    scene["objects"][1]["pose"] = pose
    path = tmp_path / "cone.yaml"
    path.write_text(yaml.safe_dump(scene))
    report = contacts(load_scene(path, KB), kb=KB)
    assert [(c.kind, c.pair) for c in report.contacts] == found


def test_a_plug_in_a_countersink_touches_over_the_cone_and_can_only_leave_upwards():
    report = contacts(load_scene(SCENES / "curved" / "plug_in_countersink.yaml", KB), kb=KB)
    (c,) = report.contacts
    assert (c.kind, c.pair, c.mating.get("curvature_equal")) == ("curved", "PC-NC", True)
    slant = np.arctan2(10, 20.2)  # the countersink's: radii 5 and 15 over a height of 20.2
    np.testing.assert_allclose(c.normals[:, 2], np.sin(slant), atol=1e-9)
    assert report.relation.name == "3d-f"
    np.testing.assert_allclose(report.relation.centre, [0, 0, 1], atol=1e-6)


@pytest.mark.parametrize("shape, pose, found", [
    # steeper: it rests on its bottom rim, a circle of the seat's normals
    ({"radius_bottom": 5, "radius_top": 12, "height": 20}, [0, 0, 0], [("line", "PL-NC")]),
    # shallower and lower: on its top rim (the face turned most toward the seat is its side)
    ({"radius_bottom": 4, "radius_top": 15, "height": 20}, [0, 0, -1], [("line", "PC-NC")]),
    # lifted 4 mm: 4 sin(26.3 degrees) = 1.77 mm across, within the 2 mm tolerance
    ({"radius_bottom": 5, "radius_top": 15, "height": 20}, [0, 0, 4], [("curved", "PC-NC")]),
    # lifted 5 mm: 2.2 mm across, clear
    ({"radius_bottom": 5, "radius_top": 15, "height": 20}, [0, 0, 5], [])])
def test_a_plug_of_another_slant_rests_on_a_rim_and_one_lifted_clear_does_not_touch(tmp_path, shape, pose, found):
    scene = yaml.safe_load((SCENES / "curved" / "plug_in_countersink.yaml").read_text())
    scene["objects"][1]["shape"]["cone"] = shape
    scene["objects"][1]["pose"]["position"] = pose
    path = tmp_path / "plug.yaml"
    path.write_text(yaml.safe_dump(scene))
    report = contacts(load_scene(path, KB), kb=KB)
    assert [(c.kind, c.pair) for c in report.contacts] == found
    if found:
        assert report.relation.name == "3d-f"
        slant = np.arctan2(10, 20.2)  # the seat's normals, tilted by its slant, all round
        np.testing.assert_allclose(report.contacts[0].normals[:, 2], np.sin(slant), atol=1e-6)
        assert len(report.contacts[0].normals) == 360


def test_a_bar_in_a_pulley_groove_touches_along_a_half_circle_either_way_round():
    """The torus's inner side (hyperbolic) against a bar of its tube's radius:
    the groove's normals over a half circle across the bar, PC-HY, 3d-d; with
    the pulley as the manipulated object on a fixed bar, reversed, HY-PC."""
    world = load_scene(SCENES / "curved" / "bar_in_pulley_groove.yaml", KB)
    report = contacts(world, kb=KB)
    (c,) = report.contacts
    assert (report.relation.name, c.kind, c.pair) == ("3d-d", "curved", "PC-HY")
    assert "3d-d" in c.mating["relations"] and c.mating["curvature_equal"] is True
    assert len(c.normals) == 181 and np.allclose(c.normals[:, 0], 0) and c.normals[:, 2].min() > -1e-9
    np.testing.assert_allclose(report.relation.centre, [0, 0, 1], atol=1e-9)
    world.objects["bar"].fixed, world.objects["pulley"].fixed = True, False
    report = contacts(world, "pulley", kb=KB)
    assert report.relation.name == "3d-d" and [x.pair for x in report.contacts if x.environment == "bar"] == ["HY-PC"]
    np.testing.assert_allclose(report.relation.centre, [0, 0, -1], atol=1e-9)


@pytest.mark.parametrize("radius, lift, kinds", [
    # lifted beyond the distance tolerance (2 mm) from the groove, but within
    # it of the groove's two rims (0.52 mm off): the rims' points
    (6, 2.5, ["rim", "rim"]),
    (6, 5.5, []),          # 2.1 mm above the rims
    (5, 3.5, ["rim", "rim"]),  # thinner, 2.5 mm above its seat at the bottom, 1.95 mm from the rims
    (5, 0.0, ["point"]),   # thinner, 1 mm above its seat: within the tolerance, a point at the bottom
    (5, -1.0, ["point"]),  # thinner, seated
    (4, -2.0, ["point"]),
])
def test_a_lifted_or_thinner_bar_in_the_groove(radius, lift, kinds, tmp_path):
    text = (SCENES / "curved" / "bar_in_pulley_groove.yaml").read_text()
    text = text.replace("{cylinder: {radius: 6, height: 120}, name: bar}",
                        f"{{cylinder: {{radius: {radius}, height: 120}}, name: bar}}")
    text = text.replace("pose: {position: [0, 0, 90], rpy: [0, 90, 0]}", f"pose: {{position: [0, 0, {90 + lift}], "
                        "rpy: [0, 90, 0]}")
    (tmp_path / "s.yaml").write_text(text)
    report = contacts(load_scene(tmp_path / "s.yaml", KB), kb=KB)
    found = [c for c in report.contacts if c.environment == "pulley"]
    assert [c.kind if abs(c.normals[0][2]) > 0.999 else "rim" for c in found] == kinds
    if kinds == ["rim", "rim"]:  # either side of the groove, a point each
        assert [c.kind for c in found] == ["point"] * 2 and report.relation.name == "3d-c"
    elif kinds:
        assert report.relation.name == "3d-a" and report.contacts[0].pair == "PC-HY"
        np.testing.assert_allclose(report.contacts[0].mean_normal, [0, 0, 1], atol=1e-9)


def test_a_pulley_on_a_thinner_fixed_bar_touches_it_at_one_point_the_other_way_round():
    world = load_scene(SCENES / "curved" / "thin_bar_in_pulley_groove.yaml", KB)
    world.objects["bar"].fixed, world.objects["pulley"].fixed = True, False
    report = contacts(world, "pulley", kb=KB)
    (c,) = [x for x in report.contacts if x.environment == "bar"]
    assert (c.kind, c.pair) == ("point", "HY-PC")
    np.testing.assert_allclose(c.mean_normal, [0, 0, -1], atol=1e-9)


CURVED_HELD = ["bar_in_wider_cradle.yaml", "crossed_bars.yaml", "ball_in_wider_socket.yaml", "ball_on_bar.yaml",
               "cone_on_table.yaml", "ring_on_table.yaml", "plug_in_countersink.yaml", "bar_in_pulley_groove.yaml",
               "thin_bar_in_pulley_groove.yaml"]
CURVED_BASE = {n: contacts(load_scene(SCENES / "curved" / n, KB), kb=KB) for n in CURVED_HELD}


@settings(max_examples=24, derandomize=True, deadline=None)
@given(name=st.sampled_from(CURVED_HELD), seed=st.integers(0, 2**16))
def test_curved_pairs_keep_relation_and_mating_pair_under_pose_noise(name, seed):
    """The manipulated object's pose disturbed by up to 0.5 mm and 0.5 degrees
    about its centre: the same relation and the same curvature pairs."""
    world = load_scene(SCENES / "curved" / name, KB)
    rng = np.random.default_rng(seed)
    m = world.objects[world.manipulated]
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    r = np.radians(rng.uniform(0, 0.5))
    noise = np.eye(4)
    noise[:3, :3] = np.eye(3) + np.sin(r) * k + (1 - np.cos(r)) * k @ k
    noise[:3, 3] = rng.uniform(-0.5, 0.5, 3) / np.sqrt(3)
    about = np.eye(4)
    about[:3, 3] = m.object2world[:3, 3]
    m.object2world = about @ noise @ np.linalg.inv(about) @ m.object2world
    moved, base = contacts(world, kb=KB), CURVED_BASE[name]
    assert moved.relation.name == base.relation.name
    assert sorted(c.pair for c in moved.contacts) == sorted(c.pair for c in base.contacts)


@settings(max_examples=8, deadline=None, derandomize=True)
@given(rpy=st.tuples(*[st.floats(-180, 180)] * 3), shift=st.tuples(*[st.floats(-300, 300)] * 3))
def test_a_ring_round_a_post_in_a_bore_or_under_a_ball_touches_along_a_circle(rpy, shift):
    """A torus round a coaxial round surface: its inner equator on a post that
    fills its hole (HY-PC, normals out from the post), its outer equator in a
    bore it fills (PE-NC, normals in from the bore), a ball on its inner side
    (PE-HY, normals leaning in, 51.3 degrees up): one normal a degree, all
    round, in any frame."""
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = matrix_from_rpy_deg(rpy), shift
    up = math.sqrt(24 ** 2 - 15 ** 2) / 24
    for name, env, pair, relation, rise in [("ring_on_post.yaml", "post", "HY-PC", "3d-h", 0.0),
                                            ("ring_in_bore.yaml", "plate", "PE-NC", "3d-e", 0.0),
                                            ("ball_in_ring.yaml", "ring", "PE-HY", "3d-f", up)]:
        world = load_scene(SCENES / "curved" / name, KB)
        for o in world.objects.values():
            o.object2world = t @ o.object2world
        report = contacts(world, kb=KB)
        assert report.relation.name == relation
        (c,) = [c for c in report.contacts if c.environment == env]
        assert (c.kind, c.pair, len(c.normals)) == ("line", pair, 360)
        local = c.normals @ t[:3, :3]
        np.testing.assert_allclose(local[:, 2], rise, atol=1e-9)
        assert abs(local[:, :2].sum(axis=0)).max() < 1e-6  # all round


@pytest.mark.parametrize("name, change", [("ring_on_post.yaml", ("radius: 15, height: 60", "radius: 12, height: 60")),
                                          ("ring_in_bore.yaml", ("radius: 25, height: 40", "radius: 28, height: 40")),
                                          ("ball_in_ring.yaml", ("position: [0, 0, 68.7349940]", "position: [0, 0, 72]"))])
def test_a_thinner_post_a_wider_bore_or_a_lifted_ball_leaves_the_ring_untouched(tmp_path, name, change):
    path = tmp_path / name
    path.write_text((SCENES / "curved" / name).read_text().replace(*change))
    report = contacts(load_scene(path, KB), kb=KB)
    assert all(c.pair != p for c in report.contacts for p in ("HY-PC", "PE-NC", "PE-HY"))


@pytest.mark.parametrize("kind", ["frustum", "cone", "cylinder", "box"])
@pytest.mark.parametrize("wall", [False, True])
def test_a_solid_set_down_at_random_rests_on_the_table_and_the_wall(tmp_path, kind, wall):
    """40 orientations (every other one moved rigidly and perturbed): on a
    corner, an edge, a rim with its cap turned up (a frustum tilted past its
    side), a tip or a side, the part touches the table (3d-a) and the wall
    (3d-c), each once. A frustum's rim touched nothing where its cap turned
    away from the table (3d-s in 8 of 30 before); a short cone's side off the
    wall by more than the angle and less than the distance neither."""
    bad = []
    for seed in range(40):
        rng = np.random.default_rng(seed)
        text, (relation, _) = solid_at_random(rng, kind, wall)
        (tmp_path / "part.yaml").write_text(text)
        world = load_scene(tmp_path / "part.yaml", KB)
        if seed % 2:
            moved_and_disturbed(world, rng)
        report = contacts(world, kb=KB)
        if report.relation.name != relation or len({c.environment for c in report.contacts}) != 1 + wall:
            bad.append((seed, report.relation.name, [(c.environment, c.kind, c.pair) for c in report.contacts]))
    assert not bad
