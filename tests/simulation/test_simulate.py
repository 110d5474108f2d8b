"""Programs executed in pybullet and recognised again (issue 8): what a user of
``apo-kb simulate`` and ``apo_kb.simulate`` relies on."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

import apo_kb
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[2]
CASTLE = ROOT / "scenes/papers/001_castle/demonstration.yaml"

pytestmark = pytest.mark.pybullet


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "apo_kb.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=600, stdin=subprocess.DEVNULL, cwd=cwd)


@pytest.fixture(scope="module")
def castle_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim")
    p = _cli("simulate", CASTLE, "--json", "--frames", out / "frames", "--gif", out / "castle.gif")
    return p, out


def test_simulate_castle_repeats_every_step_as_observed(castle_run):
    p, _ = castle_run
    assert p.returncode == 0, p.stdout
    data = json.loads(p.stdout)
    steps = data["steps"]
    assert data["success"] is True
    assert [s["manipulated"] for s in steps] == ["castle", "block", "stick"]
    for step, relation, models in zip(steps, ("3d-a", "3d-c", "3d-e"),
                                      (["s-to-a"], ["s-to-a", "a-to-c"], ["s-to-e"])):
        assert step["success"] and step["failures"] == []
        assert step["relation"] == step["observed_relation"] == relation
        assert step["models"] == step["observed_models"] == models
        assert step["position_error_mm"] <= 1.0 and step["angle_error_deg"] <= 1.0
        assert len(step["pose"]["position"]) == 3
    for step in steps[:2]:
        assert step["peak_force_n"] >= 10.0          # the guarded moves stopped on contact


@pytest.mark.parametrize("demo", ["000_bar", "000_assembly"])
def test_simulate_lays_the_bar_in_its_cradles(demo):
    # 000's bar across two bodies (3d-d, a curved contact): the fingers land on the
    # bodies' rims as the bar seats, and the guarded move stops there. In the
    # assembly the bar waits on the part table among the other parts and must
    # stay put until the fingers close on it (pybullet set a resting bar rolling
    # by itself until the fixed objects had rolling resistance).
    states = apo_kb.load_demonstration(ROOT / f"scenes/papers/{demo}/demonstration.yaml")
    (bar,) = apo_kb.simulate(states[:2])
    assert bar.success, bar.failures
    assert (bar.relation, bar.models) == ("3d-d", ["s-to-d-curved"])
    assert bar.position_error_mm <= 1.0 and bar.angle_error_deg <= 1.0


def test_simulate_reports_a_part_that_slides_out_of_its_fit(tmp_path):
    # The stick is observed half-way down the block's through hole, held there by
    # the friction of a zero-clearance fit. A cell without that friction
    # (fit_hold_n: 0) lets it slide to the table: the step fails, is recognised as
    # what it became, and the command exits with status 4, not a crash.
    castle = CASTLE.parent
    for name in ("s2_block_against_castle.yaml", "s3_stick_in_block.yaml"):
        (tmp_path / name).write_text((castle / name).read_text())
    (tmp_path / "demo.yaml").write_text("kind: demonstration\nstates:\n- {scene: s2_block_against_castle.yaml}\n"
                                        "- {scene: s3_stick_in_block.yaml, manipulated: stick}\n")
    cell = (ROOT / "cells/panda.yaml").read_text()
    assert "fit_hold_n: 5" in cell
    (tmp_path / "cell.yaml").write_text(cell.replace("fit_hold_n: 5", "fit_hold_n: 0"))
    p = _cli("simulate", tmp_path / "demo.yaml", "--json", "--cell", tmp_path / "cell.yaml")
    assert p.returncode == 4
    (stick,) = json.loads(p.stdout)["steps"]
    assert not stick["success"]
    assert (stick["relation"], stick["observed_relation"]) == ("3d-h", "3d-e")
    assert stick["position_error_mm"] > 5.0          # it fell 10 mm to the table
    assert json.loads(p.stdout)["success"] is False


def test_a_plate_let_go_clamped_between_two_walls_stays_there(tmp_path):
    # 3d-b off the floor: the observed plate is held by the walls' friction at
    # zero clearance, as a fit holds a stick (the simulated plate is the
    # clearance thinner and fell 50 mm to the floor, 3d-d).
    from held_out import demonstration_of

    text = (ROOT / "scenes/relations/3d-b_plate_in_slot.yaml").read_text()
    (tmp_path / "plate.yaml").write_text(text.replace("position: [0, 0, 60]", "position: [0, 0, 80]"))
    (plate,) = apo_kb.simulate(demonstration_of(tmp_path / "plate.yaml", tmp_path / "d"))
    assert plate.success, plate.failures
    assert (plate.relation, plate.models) == ("3d-b", ["s-to-b"])
    assert plate.position_error_mm <= 1.0


def test_a_block_dragged_along_a_zero_clearance_channel_reaches_its_end_stop(tmp_path):
    # 3d-g: laid between the channel's walls, then dragged by its top along the
    # floor to the stop, on the Panda's line of reach. With the floor's friction
    # at 1.0 it turned about the fingers' axis, dug its leading edge in and
    # jammed 13.5 mm short (self-locking above length / (2 x grasp height) = 0.91).
    from held_out import demonstration_of

    cell = apo_kb.load_cell()
    assert cell.friction * cell.fixed_friction < 40 / (2 * 22)
    (block,) = apo_kb.simulate(demonstration_of(ROOT / "scenes/relations/3d-g_u_channel_end_stop.yaml",
                                                tmp_path / "d"))
    assert block.success, block.failures
    assert (block.relation, block.models) == ("3d-g", ["s-to-b", "b-to-d", "d-to-g"])
    assert block.position_error_mm <= 1.0


def test_a_part_standing_on_the_table_comes_up_square_and_goes_over_its_studs():
    # 000's head-2 stands on the part table; its holes take body-2's studs with
    # 0.1 mm to spare, which tolerates about a third of a degree. Closed at full
    # force at once, the first finger to touch tipped it a degree in the grasp and
    # it jammed on the studs' tops (3d-i); the fingers close gently until both
    # touch (the cell's first_grip_n), and it goes down over them. (With
    # first_grip_n: 0 it jams again: measured, docs/simulation.md; not run here,
    # a minute of CI.)
    states = apo_kb.load_demonstration(ROOT / "scenes/papers/000_assembly/demonstration.yaml")
    (head,) = apo_kb.simulate(states[2:4])
    assert head.success, head.failures
    assert (head.relation, head.models) == ("3d-h", ["s-to-e", "e-to-h"])
    assert "first_grip_n: 2" in (ROOT / "cells/panda.yaml").read_text()


def test_simulate_lets_a_bolt_standing_on_its_tip_into_a_plain_hole():
    # picked up standing on its tip, the bolt hung 1.4 degrees askew and landed on
    # the hole's rim before the fingers closed gently
    p = _cli("simulate", ROOT / "scenes/curved/bolt_unthreaded.demonstration.yaml", "--json")
    assert p.returncode == 0, p.stdout + p.stderr
    (bolt,) = json.loads(p.stdout)["steps"]
    assert bolt["success"] and bolt["relation"] == "3d-h"


def test_simulate_writes_frames_and_gif_and_keeps_stderr_clean(castle_run):
    p, out = castle_run
    assert p.stderr == ""                      # no pybullet banner, no progress off a terminal
    frames = sorted((out / "frames").glob("frame_*.png"))
    assert len(frames) > 20
    assert frames[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    from PIL import Image
    gif = Image.open(out / "castle.gif")
    assert 20 < gif.n_frames <= len(frames)    # GIF merges identical consecutive frames
    assert gif.size == (640, 480)
    import numpy as np
    first, last = (np.asarray(Image.open(f).convert("L")) for f in (frames[0], frames[-1]))
    for img in (first, last):                  # a dark title band with white words across the top
        band = img[:20]
        assert np.median(band) < 60 and (band > 200).sum() > 50
    assert (first[:20] != last[:20]).any()     # step 1's title is not step 3's


def test_a_bad_cell_file_is_one_line_and_status_2(tmp_path):
    bad = tmp_path / "cell.yaml"
    bad.write_text("kind: cell\nid: x\nrobot: {urdf: franka_panda/panda.urdf}\n")
    p = _cli("simulate", CASTLE, "--cell", bad)
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1
    assert "cell.yaml:3" in p.stderr and "base" in p.stderr


def test_load_cell_gives_the_shipped_panda():
    import apo_kb
    cell = apo_kb.load_cell()
    assert cell.robot == "franka_panda/panda.urdf"
    assert cell.grasp in ("friction", "attach")
    assert len(cell.arm_joints) == 7


# -- the bodies ------------------------------------------------------------------

def _block_with_hole(angle, axis):
    import apo_kb
    from scipy.spatial.transform import Rotation
    body = apo_kb.build_shape({"difference": [{"box": {"size": [40, 40, 40]}},
                                              {"box": {"size": [14, 14, 60]}}]})
    r = Rotation.from_rotvec(np.asarray(axis) / np.linalg.norm(axis) * angle).as_matrix()
    return body.vertices @ r.T, body.triangles


@settings(max_examples=12, deadline=None, derandomize=True)
@given(st.floats(0, 3.1), st.sampled_from([(0, 0, 1), (1, 0, 0), (1, 1, 1), (0.3, -0.5, 0.8)]))
def test_convex_pieces_are_convex_and_fill_the_solid_in_any_pose(angle, axis):
    _check_pieces(angle, axis)


def _check_pieces(angle, axis):
    from scipy.spatial import ConvexHull

    from apo_kb.simulation.convex import convex_pieces
    v, t = _block_with_hole(angle, axis)
    pieces = convex_pieces(v, t)
    assert len(pieces) == 4               # a block with a square hole: four slabs, in any pose
    volume = sum(ConvexHull(q).volume for q in pieces)
    assert volume == pytest.approx(40 ** 3 - 14 * 14 * 40, rel=1e-6)


def test_a_ring_is_cut_into_sectors_whose_hulls_are_the_ring():
    # cut until exactly convex, the torus's saddle side made the decomposition
    # stop at its cap of 512 pieces after minutes and bridge the rest with hulls
    import manifold3d as mf

    from apo_kb.simulation.convex import TORUS_HULL_GAP_MM, _solid, convex_pieces, feature_planes
    world = apo_kb.load_scene(ROOT / "scenes/curved/ring_on_post.yaml")
    body = world.objects["ring"].body
    pieces = convex_pieces(body.vertices, body.triangles, gap=TORUS_HULL_GAP_MM,
                           extra_planes=feature_planes(body.surfaces, 0.0, body))
    assert 32 <= len(pieces) <= 64        # a sector or two of its 64 facets around, each
    hulls = [mf.Manifold.hull_points(q.tolist()) for q in pieces]
    ring = _solid(body.vertices, body.triangles)
    assert sum(h.volume() for h in hulls) == pytest.approx(ring.volume(), rel=1e-3)
    union = hulls[0]
    for h in hulls[1:]:
        union = union + h
    assert (union - ring).volume() <= 1e-3 * ring.volume()   # nothing of the hole is filled
    assert (ring - union).volume() <= 1e-6 * ring.volume()


def test_shrunk_hull_moves_every_face_in_by_the_clearance():
    from scipy.spatial import ConvexHull

    from apo_kb.simulation.convex import shrunk_hull
    cube = np.array([[x, y, z] for x in (0, 10) for y in (0, 10) for z in (0, 10)], float)
    small = shrunk_hull(cube, 0.5)
    assert ConvexHull(small).volume == pytest.approx(9.0 ** 3)


@pytest.mark.parametrize("part", ["head-1", "nut-1"])
def test_a_parts_holes_stay_open_by_the_clearance_in_its_shrunk_pieces(part):
    """Every surface of a part with holes moves in by the clearance, the holes'
    walls too: no piece along a hole is too thin to shrink (they were, and the
    margin closed 000's head onto its studs)."""
    from apo_kb.simulation.convex import convex_pieces, feature_planes, shrunk_hull, surface_planes

    world = apo_kb.load_scene(ROOT / "scenes/papers/000_assembly/s7_nut-4.yaml")
    body = world.objects[part].body
    inward = 0.6
    surface = surface_planes(body.vertices, body.triangles)
    pieces = [shrunk_hull(q, inward, surface)
              for q in convex_pieces(body.vertices, body.triangles,
                                     extra_planes=feature_planes(body.surfaces, 2 * inward, body))]
    points = np.vstack(pieces)
    holes = [s for s in body.surfaces if s.kind == "cylinder" and not s.convex]
    assert holes
    for hole in holes:
        axis, centre, radius = hole.params["axis"], hole.params["point"], hole.params["radius"]
        rel = points - centre
        r = np.linalg.norm(rel - np.outer(rel @ axis, axis), axis=1)
        # the wall's facets (64 a circle) each moved in by the clearance
        assert r[r < radius + 2].min() >= radius * np.cos(np.pi / 64) + inward - 1e-6
    # the outer faces too, but where a hole's planes cut a wedge off an end face, by less
    lo, hi = body.vertices.min(axis=0), body.vertices.max(axis=0)
    assert (points.min(axis=0) >= lo + inward / 2).all() and (points.max(axis=0) <= hi - inward / 2).all()


def test_the_simulated_hand_is_the_gripper_file():
    # Fully open, the fingers' inner faces are the gripper's stroke apart, and
    # the fingertips reach the tool centre point (pybullet_data's own finger
    # hulls open 60 mm and end 12.8 mm short of it).
    import tempfile

    import apo_kb
    from apo_kb.simulation.bullet import pybullet_module, session
    from apo_kb.simulation.hand_urdf import robot_urdf
    from apo_kb.simulation.robot import Robot
    p, data = pybullet_module()
    cell, grip = apo_kb.load_cell(), apo_kb.load_kb().gripper()
    with session() as client, tempfile.TemporaryDirectory() as work:
        robot = Robot(p, client, cell, 0.001, robot_urdf(cell, grip, data.getDataPath(), work))
        try:
            robot.step(60)
            tcp = robot.tcp2world()
            inner, tips = [], []
            for link in robot.fingers:
                lo, hi = (np.asarray(x) * 1000 for x in p.getAABB(robot.id, link, physicsClientId=client))
                corners = np.array([[x, y, z, 1] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                                    for z in (lo[2], hi[2])])
                local = (np.linalg.inv(tcp) @ corners.T).T[:, :3]
                inner.append(np.abs(local[:, 0]).min())
                tips.append(local[:, 2].max())
        finally:
            robot.close()
    pad = 1.0   # pybullet's AABB of a link pads its box by 1 mm on every side
    assert sum(inner) == pytest.approx(grip.stroke - 2 * pad, abs=0.1)
    assert max(tips) == pytest.approx(grip.tip_depth + pad, abs=0.1)


@pytest.mark.parametrize("off_deg", [0.0, 3.0])
def test_a_gear_is_pressed_into_mesh_and_turned_to_mesh_where_its_teeth_meet(off_deg):
    """The gear slid down its shaft into its pinion's gaps. With the program's turn
    3 degrees off (an observation's error; the gaps are 0.2 degrees wider than a
    tooth), the teeth land on the pinion's and the mesh search turns the gear
    until they drop in: it ends where the observation says, to the backlash."""
    from apo_kb.facade import _gripper, _kb, _program_of, _recognise_executed, _worlds
    from apo_kb.geometry.poses import matrix_about_axis, matrix_from_rpy_deg, quaternion_from_matrix, rpy_deg_from_matrix
    from apo_kb.simulation.loop import simulate_steps

    kb = _kb(None)
    grip = _gripper(kb, None)
    worlds = _worlds(ROOT / "scenes/cad/gear_pair.demonstration.yaml", kb)
    steps, program = _program_of(worlds, kb, grip)
    commands = program["steps"][0]["commands"]
    assert [c["command"] for c in commands if c["section"] == "s-to-h-gear-mesh"] == ["mesh"]
    turn = matrix_about_axis([0, 0, 1], off_deg)
    for c in commands[[c["command"] for c in commands].index("rotate"):]:   # from the turn to its final one
        for key in ("tcp", "object"):
            m = turn @ matrix_from_rpy_deg(c[key]["rpy_deg"])
            c[key].update(rpy_deg=list(rpy_deg_from_matrix(m)), quaternion_wxyz=list(quaternion_from_matrix(m)))
    (run,) = simulate_steps(worlds, steps, program, kb, apo_kb.load_cell(), grip, _recognise_executed(kb))
    assert run.success, run.failures
    assert run.relation == "3d-h" and run.models == ["s-to-h-gear-mesh"]
    assert run.position_error_mm < 0.5 and run.angle_error_deg < 1.0


def test_a_gear_pair_drawn_elsewhere_is_meshed_in_simulation(tmp_path):
    """Not the CAD set's gears: module 1.5, 30 and 18 teeth, drawn from the
    involute's equations, on plain 8 mm pins (no chamfer) 0.05 mm inside their
    bores; the gear turned to the pinion's gaps by the least overlap."""
    import math

    import manifold3d as mf
    import trimesh

    sys.path.insert(0, str(ROOT / "tests" / "geometry"))
    from test_gears import involute_gear

    m, z1, z2 = 1.5, 30, 18
    a = m * (z1 + z2) / 2 + 0.08
    gear, wheel = involute_gear(m, z1, width=8, bore=4.05), involute_gear(m, z2, width=8, bore=4.05)
    gear.export(tmp_path / "gear.stl")
    wheel.export(tmp_path / "wheel.stl")
    plate = mf.Manifold.cube([90, 30, 6], True).translate([0, 0, 3])
    for x in (-a / 2, a / 2):
        plate = plate + mf.Manifold.cylinder(30, 4.0, 4.0, 64, False).translate([x, 0, 0])
    mesh = plate.to_mesh()
    trimesh.Trimesh(np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts)).export(tmp_path / "plate.stl")

    def solid(tm, deg, x):
        t = trimesh.transformations.rotation_matrix(math.radians(deg), [0, 0, 1])
        t[:3, 3] = [x, 0, 6]
        v = tm.vertices @ t[:3, :3].T + t[:3, 3]
        return mf.Manifold(mf.Mesh64(np.ascontiguousarray(v), np.ascontiguousarray(tm.faces, dtype=np.uint64)))

    fixed = solid(wheel, 0.0, a / 2)
    free = [d for d in np.arange(0.0, 12.0, 0.05) if (fixed ^ solid(gear, d, -a / 2)).volume() == 0.0]
    yaw = float(np.mean(free[:next((i for i in range(1, len(free)) if free[i] - free[i - 1] > 0.06), len(free))]))
    scene = """kind: scene
units: {{length: mm}}
{manipulated}objects:
- {{id: table, fixed: true, role: table, shape: {{box: {{size: [400, 400, 20]}}}}, pose: {{position: [0, 0, -10]}}}}
- {{id: part-table, fixed: true, role: part-table, shape: {{box: {{size: [200, 200, 20]}}}}, pose: {{position: [300, 0, -10]}}}}
- {{id: plate, fixed: true, shape: {{mesh: {{file: plate.stl}}}}}}
- {{id: wheel, fixed: true, shape: {{mesh: {{file: wheel.stl}}}}, pose: {{position: [{b}, 0, 6]}}}}
- id: gear
  shape: {{mesh: {{file: gear.stl}}}}
  pose: {{position: {at}, rpy: [0, 0, {yaw}]}}
  grasps: [{{name: rim, position: [0, 0, 4], approach: [0, 0, 1], closing: [0, 1, 0], opening: 60}}]
"""
    (tmp_path / "before.yaml").write_text(scene.format(manipulated="", b=a / 2, at="[300, 0, 0]", yaw=0))
    (tmp_path / "after.yaml").write_text(scene.format(manipulated="manipulated: gear\n", b=a / 2,
                                                      at=f"[{-a / 2}, 0, 6]", yaw=yaw))
    (run,) = apo_kb.simulate([tmp_path / "before.yaml", tmp_path / "after.yaml"])
    assert run.success, run.failures
    assert run.models == ["s-to-h-gear-mesh"]
    assert run.position_error_mm < 0.5 and run.angle_error_deg < 1.0


def test_the_panda_builds_the_gear_train():
    results = apo_kb.simulate(ROOT / "scenes/cad/gear_train.demonstration.yaml")
    assert [r.success for r in results] == [True, True], [r.failures for r in results]
    assert results[1].models == ["s-to-h-gear-mesh"]
    assert max(r.position_error_mm for r in results) < 0.5
