"""apo-kb propose: a task model for a step no model covers, which validate accepts and
with which recognize then recognises and programs the step."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import apo_kb
from apo_kb import load_kb, propose, recognize, validate
from apo_kb.errors import InputError, NoTaskModelError
from apo_kb.geometry.cones import entry_direction
from normal_sets import random_rotation

SCENES = Path(__file__).resolve().parents[2] / "scenes" / "curved"
WAITING, SNAPPED = SCENES / "ball_stud_waiting.yaml", SCENES / "ball_stud_snapped.yaml"


def tilted_snap(tmp_path, deg, axis):
    """The snap socket and its stud turned ``deg`` about world x or y through the
    socket's centre, as before and after scenes; and the socket's axis."""
    a = math.radians(deg)
    rpy = [deg, 0, 0] if axis == "x" else [0, deg, 0]
    up = np.array([0.0, -math.sin(a), math.cos(a)]) if axis == "x" else np.array([math.sin(a), 0.0, math.cos(a)])
    centre = np.array([0.0, 0.0, 40.0]) + 11.0 * up
    socket = f"""kind: scene
description: a snap socket turned {deg} deg about {axis}
units: {{length: mm}}
manipulated: stud
objects:
  - id: table
    fixed: true
    role: table
    shape: {{box: {{size: [400, 400, 20]}}}}
    pose: {{position: [0, 0, -10]}}
  - id: socket
    fixed: true
    shape:
      difference:
        - {{box: {{size: [60, 60, 30]}}}}
        - {{sphere: {{radius: 12}}, name: socket, pose: {{position: [0, 0, 11]}}}}
    pose: {{position: [0, 0, 40], rpy: {rpy}}}
  - id: stud
    shape:
      union:
        - {{sphere: {{radius: 12}}, name: ball}}
        - {{cylinder: {{radius: 5, height: 30}}, name: stem, pose: {{position: [0, 0, 25]}}}}
    pose: POSE
    grasps:
      - {{name: stem, position: [0, 0, 32], approach: [0, 0, 1], closing: [1, 0, 0], opening: 20}}
"""
    before, after = tmp_path / f"before_{axis}{deg}.yaml", tmp_path / f"after_{axis}{deg}.yaml"
    before.write_text(socket.replace("POSE", "{position: [150, 60, 12]}"))
    after.write_text(socket.replace("POSE", f"{{position: {[round(float(x), 9) for x in centre]}, rpy: {rpy}}}"))
    return before, after, up


def test_the_snap_is_covered_by_no_shipped_model():
    with pytest.raises(NoTaskModelError, match=r"no task model covers the step of stud from 3d-s to 3d-i: .*"
                                               r"\(apo-kb propose BEFORE AFTER --out DIR writes one\)"):
        recognize(WAITING, SNAPPED)


def test_a_proposed_model_validates_and_recognises_the_step(tmp_path):
    p = propose(WAITING, SNAPPED, out=tmp_path / "kb")
    files = sorted(f.name for f in (tmp_path / "kb" / "task_models").iterdir())
    assert files == ["s-to-i-stud-socket.macro.yaml", "s-to-i-stud-socket.yaml"]
    assert validate([tmp_path / "kb"]) == []
    assert (p.model["from"], p.model["to"], p.model["family"]) == ("3d-s", "3d-i", "curved")
    assert p.model["conditions"] == [
        {"test": "surface-pair", "manipulated": ["PE"], "environment": ["NE"], "contact": "c1"},
        {"test": "equal-curvature", "contact": "c1"}]
    kb = load_kb([tmp_path / "kb"], use_cache=False)
    step = recognize(WAITING, SNAPPED, kb=kb)
    assert step.models == ["s-to-i-stud-socket"] and step.decision.rule == "specialised"
    np.testing.assert_allclose(step.arcs[0].slots["AN"], [0, 0, 1], atol=1e-4)
    commands = apo_kb.step_program(step, kb)
    final = [c for c in commands if c.section == "s-to-i-stud-socket"]
    assert [c.op for c in final] == ["approach"]  # the transfer ends at AP, turned
    np.testing.assert_allclose(final[0].obj[:3, 3], [0, 0, 26], atol=1e-3)
    assert final[0].carried


@pytest.mark.parametrize("deg, axis", [(30, "y"), (-50, "x"), (15, "x")])
def test_the_way_into_a_tilted_snap_is_the_socket_axis(tmp_path, deg, axis):
    before, after, up = tilted_snap(tmp_path, deg, axis)
    propose(before, after, out=tmp_path / "kb")
    step = recognize(before, after, kb=load_kb([tmp_path / "kb"], use_cache=False))
    np.testing.assert_allclose(step.arcs[0].slots["AN"], up, atol=1e-4)


def cap(axis_rng, polar_max_deg=110, rings=6, per_ring=16):
    """Unit normals of a socket's surface beyond its equator around a random
    axis (the first row), with area weights, and the axis."""
    r = random_rotation(axis_rng)
    out, w = [[0.0, 0.0, 1.0]], [1.0]
    for i in range(1, rings + 1):
        t = math.radians(polar_max_deg * i / rings)
        for k in range(per_ring):
            f = 2 * math.pi * k / per_ring
            out.append([math.sin(t) * math.cos(f), math.sin(t) * math.sin(f), math.cos(t)])
            w.append(math.sin(t))
    return np.array(out) @ r.T, np.array(w), r[:, 2]


@settings(max_examples=40)
@given(seed=st.integers(0, 2**16), up_seed=st.integers(0, 2**16))
def test_entry_direction_turns_with_the_frame_and_ignores_order_and_repeats(seed, up_seed):
    normals, w, axis = cap(np.random.default_rng(seed))
    up = random_rotation(np.random.default_rng(up_seed))[:, 0]
    np.testing.assert_allclose(entry_direction(normals, w, up), axis, atol=1e-9)
    order = np.random.default_rng(seed + 1).permutation(len(w))
    np.testing.assert_allclose(entry_direction(normals[order], w[order], up), axis, atol=1e-9)
    np.testing.assert_allclose(entry_direction(np.vstack([normals, normals]), np.concatenate([w, w]), up),
                               axis, atol=1e-9)


@settings(max_examples=30)
@given(seed=st.integers(0, 2**16))
def test_entry_direction_under_noise_stays_within_a_degree(seed):
    rng = np.random.default_rng(seed)
    normals, w, axis = cap(rng)
    noisy = normals + rng.normal(scale=math.radians(1.0), size=normals.shape)
    noisy /= np.linalg.norm(noisy, axis=1)[:, None]
    got = entry_direction(noisy, w, [0, 0, 1])
    assert math.degrees(math.acos(min(1.0, float(got @ axis)))) < 1.0


def test_balanced_surfaces_take_up():
    box = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    np.testing.assert_allclose(entry_direction(box, np.ones(6), [0, 0, 2]), [0, 0, 1])


def test_a_mate_joins_the_proposed_conditions(tmp_path):
    p = propose(SCENES / "bolt_waiting.yaml", SCENES / "bolt_in_threaded_hole.yaml")
    assert p.model["family"] == "mechanical" and p.relation == "3d-h"
    mate = [c for c in p.model["conditions"] if c["test"] == "mechanical-mate"]
    assert mate and mate[0]["mate"] == "bolt-nut"
    var = mate[0]["contact"]
    joined = [c["test"] for c in p.model["conditions"] if c.get("contact") == var]
    assert joined == ["surface-pair", "equal-curvature", "mechanical-mate"]
    assert p.model["slots"][2]["observe"] == "insertion-axis"


def test_proposing_the_same_step_twice(tmp_path):
    propose(WAITING, SNAPPED, out=tmp_path / "kb")
    with pytest.raises(InputError, match=r"s-to-i-stud-socket\.yaml: expected a new file; found one already"):
        propose(WAITING, SNAPPED, out=tmp_path / "kb")
    kb = load_kb([tmp_path / "kb"], use_cache=False)
    with pytest.raises(InputError, match=r"task model s-to-i-stud-socket \(.*\) already has this step's "
                                         r"transition, conditions and priority"):
        propose(WAITING, SNAPPED, kb=kb)


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "apo_kb.cli", *args], capture_output=True, text=True, cwd=cwd)


def test_cli_propose_then_recognize(tmp_path):
    out = cli("propose", str(WAITING), str(SNAPPED), "--out", str(tmp_path / "kb"), "--id", "s-to-i-snap",
              "--json")
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    assert d["model"] == "s-to-i-snap" and d["relation"] == "3d-i" and d["macro"]["id"] == "s-to-i-snap-motion"
    assert all(Path(f).is_file() for f in d["files"])
    rec = cli("recognize", "--kb", str(tmp_path / "kb"), str(WAITING), str(SNAPPED), "--json")
    assert rec.returncode == 0, rec.stderr
    assert json.loads(rec.stdout)["models"] == ["s-to-i-snap"]


@pytest.mark.parametrize("args, message", [
    (["--id", "Snap_1"], "apo-kb: --id: expected lower-case words joined by hyphens (s-to-i-snap); found 'Snap_1'"),
    (["--id", "s-to-a"], "apo-kb: --id: expected a new model id; 's-to-a' is defined at "),
])
def test_cli_propose_refuses_a_bad_id(tmp_path, args, message):
    out = cli("propose", str(WAITING), str(SNAPPED), "--out", str(tmp_path / "kb"), *args)
    assert out.returncode == 2 and out.stderr.startswith(message), out.stderr
    assert not (tmp_path / "kb").exists()


def test_a_turn_in_place_gets_a_revolute_model(tmp_path):
    rev = SCENES.parent / "revolute"
    p = propose(rev / "knob_on_shaft.yaml", rev / "knob_turned.yaml", out=tmp_path / "kb")
    assert (p.model["family"], p.model["from"], p.model["to"]) == ("revolute", "3d-h", "3d-h")
    assert p.macro["steps"] == [{"command": "screw", "axis": "TA", "pitch": "PI", "turns": "TN", "hand": "HD",
                                 "about": "TP"}]
    step = recognize(rev / "knob_on_shaft.yaml", rev / "knob_turned.yaml",
                     kb=load_kb([tmp_path / "kb"], use_cache=False))
    assert step.models == [p.id] and step.decision.rule == "in-place"  # above the shipped turn-in-blind-hole
