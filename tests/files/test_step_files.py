"""STEP files as scene shapes: analytic faces exact, B-spline threads measured, bad files refused."""

import math
import subprocess
import sys

import pytest

from apo_kb import InputError, load_scene
from helpers import SCENES, write

CAD = SCENES / "cad"


def part(tmp_path, name, extra=""):
    (tmp_path / "parts").mkdir(exist_ok=True)
    (tmp_path / "parts" / f"{name}.step").write_bytes((CAD / "parts" / f"{name}.step").read_bytes())
    return write(tmp_path, f"kind: scene\nmanipulated: p\nobjects:\n"
                           f"  - {{id: p, shape: {{step: {{file: parts/{name}.step{extra}}}, name: p}}}}\n", "s.yaml")


def kinds(body, kind):
    return [s for s in body.surfaces if s.kind == kind]


def test_the_peg_s_faces_are_its_equations():
    """The STEP file's cylinder, torus and cone, exactly: no fit."""
    body = load_scene(CAD / "peg_through_plate_step.yaml").objects["peg"].body
    (shaft,), (fillet,), (chamfer,) = kinds(body, "cylinder"), kinds(body, "torus"), kinds(body, "cone")
    assert shaft.params["radius"] == 8.0 and shaft.convex and shaft.name == "peg"
    assert (fillet.params["major"], fillet.params["minor"], fillet.params["side"]) == (7.0, 1.0, "outer")
    assert sorted([chamfer.params["radius_bottom"], chamfer.params["radius_top"]]) == \
        [pytest.approx(7.2, abs=1e-9), pytest.approx(8.0, abs=1e-9)]
    assert len(kinds(body, "plane")) == 2


def test_a_bore_split_in_faces_is_one_surface_and_its_chamfer_exact():
    body = load_scene(CAD / "peg_through_plate_step.yaml").objects["plate"].body
    (bore,), (cone,) = kinds(body, "cylinder"), kinds(body, "cone")
    assert bore.params["radius"] == pytest.approx(8.26, abs=1e-12) and not bore.convex
    assert math.degrees(math.atan2(cone.params["radius_top"] - cone.params["radius_bottom"],
                                   cone.params["height"])) == pytest.approx(45.0)


def test_a_thread_of_b_spline_flanks_is_measured_as_from_a_mesh():
    world = load_scene(CAD / "nut_m12_on_bolt_step.yaml")
    for oid, prop in (("nut", "nut"), ("bolt", "bolt")):
        (thread,) = [s for s in world.objects[oid].body.surfaces if "thread" in s.params]
        assert thread.properties[prop]["pitch"] == pytest.approx(1.75, abs=1e-3)
        assert thread.properties[prop]["diameter"] == pytest.approx(12.0, abs=0.05)


def test_a_scaled_step_part_scales_its_equations(tmp_path):
    body = load_scene(part(tmp_path, "dowel_10", ", scale: 0.001")).objects["p"].body
    (pin,) = kinds(body, "cylinder")
    assert pin.params["radius"] == pytest.approx(4.99e-3, rel=1e-9)


@pytest.mark.parametrize("content, match", [
    (b"ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\nENDSEC;\nEND-ISO-10303-21;\n", r"cannot read bad.step as a STEP file"),
    (b"\x00\x01 not a STEP file at all", r"cannot read bad.step as a STEP file"),
])
def test_a_bad_step_file_is_one_clear_error(tmp_path, content, match):
    (tmp_path / "bad.step").write_bytes(content)
    scene = write(tmp_path, "kind: scene\nobjects:\n  - {id: p, shape: {step: {file: bad.step}}}\n", "s.yaml")
    with pytest.raises(InputError, match=match):
        load_scene(scene)
    out = subprocess.run([sys.executable, "-m", "apo_kb.cli", "scene", str(scene)], capture_output=True, text=True)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_a_step_file_outside_the_scene_s_folder_is_refused(tmp_path):
    scene = write(tmp_path, "kind: scene\nobjects:\n  - {id: p, shape: {step: {file: ../../x.step}}}\n", "s.yaml")
    with pytest.raises(InputError, match=r"expected a mesh file inside the scene's folder"):
        load_scene(scene)
