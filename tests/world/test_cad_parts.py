"""Real part meshes end to end: scenes/cad/ recognised and programmed, fits by clearance."""

import subprocess
import sys

import numpy as np
import pytest

from apo_kb import contacts, load_kb, load_scene, recognize_sequence
from apo_kb.knowledge.model import Fit
from helpers import SCENES, write

CAD = SCENES / "cad"

#: demonstration -> (manipulated, relation after, task models)
EXPECTED = {
    "nut_m12_on_bolt": ("nut", "3d-h", ["s-to-h-nut-on-bolt"]),
    "nut_m8_on_bolt": ("nut", "3d-h", ["s-to-h-nut-on-bolt"]),
    "nut_m8_on_bolt_published": ("nut", "3d-h", ["s-to-h-nut-on-bolt"]),
    "peg_through_plate": ("peg", "3d-h", ["s-to-e", "e-to-h"]),
    "peg_through_plate_published": ("peg", "3d-h", ["s-to-e", "e-to-h"]),
    "dowel_in_blind_hole": ("dowel", "3d-h", ["s-to-e", "e-to-h"]),
    "gear_on_shaft": ("gear", "3d-h", ["s-to-e", "e-to-h"]),
    "gear_pair": ("gear", "3d-h", ["s-to-h-gear-mesh"]),
    # the same parts read from their STEP files
    "nut_m12_on_bolt_step": ("nut", "3d-h", ["s-to-h-nut-on-bolt"]),
    "nut_m8_on_bolt_step": ("nut", "3d-h", ["s-to-h-nut-on-bolt"]),
    "peg_through_plate_step": ("peg", "3d-h", ["s-to-e", "e-to-h"]),
    "dowel_in_blind_hole_step": ("dowel", "3d-h", ["s-to-e", "e-to-h"]),
    "gear_on_shaft_step": ("gear", "3d-h", ["s-to-e", "e-to-h"]),
    "gear_pair_step": ("gear", "3d-h", ["s-to-h-gear-mesh"]),
}


@pytest.mark.parametrize("demo", sorted(EXPECTED))
def test_every_cad_demonstration_is_recognised_with_its_models(demo):
    (step,) = recognize_sequence(CAD / f"{demo}.demonstration.yaml")
    manipulated, relation, models = EXPECTED[demo]
    assert (step.manipulated, step.end.relation.name, step.models) == (manipulated, relation, models)


def test_the_nut_mates_its_bolt_from_the_threads_alone():
    """No pitch is stated anywhere in the scene: both threads are measured."""
    text = (CAD / "nut_m12_on_bolt.yaml").read_text()
    assert "pitch:" not in text and "features:" not in text
    report = contacts(load_scene(CAD / "nut_m12_on_bolt.yaml"))
    threads = [c for c in report.contacts
               if c.manipulated_surface.name == "nut.thread" and c.environment_surface.name == "bolt.thread"]
    assert len(threads) == 1 and threads[0].kind == "curved"
    assert [(m.mate, m.holds) for m in threads[0].mates] == [("bolt-nut", True)]
    assert threads[0].properties["environment"]["bolt"]["pitch"] == pytest.approx(1.75, abs=1e-3)


def test_run_writes_the_nut_program_with_the_measured_pitch(tmp_path):
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "apo_kb.cli", "run", str(CAD / "nut_m8_on_bolt.demonstration.yaml"),
                           "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "repaired:" in done.stderr                      # the one line per mesh that was mended
    program = (out / "program.txt").read_text()
    assert "SCREWS" in program or "SCREW" in program, program


def bore_scene(tmp_path, bore_radius, peg_radius=8.0, offset=0.0):
    return write(tmp_path, f"""kind: scene
manipulated: peg
objects:
  - {{id: table, fixed: true, role: table, shape: {{box: {{size: [200, 200, 20]}}}}, pose: {{position: [0, 0, -10]}}}}
  - id: plate
    fixed: true
    shape:
      difference:
        - {{box: {{size: [60, 60, 9]}}}}
        - {{cylinder: {{radius: {bore_radius}, height: 20, segments: 128}}, name: bore}}
    pose: {{position: [0, 0, 4.5]}}
  - id: peg
    shape: {{cylinder: {{radius: {peg_radius}, height: 30, segments: 128}}, name: peg}}
    pose: {{position: [{offset}, 0, 15]}}
""", "bore.yaml")


def test_a_sliding_fit_mates_and_a_loose_peg_does_not(tmp_path):
    """A 16 mm peg with 0.26 mm radial clearance in its bore is a curved
    PC-NC mate (3d-h with the table); in a 20 mm bore it only touches."""
    fit = contacts(load_scene(bore_scene(tmp_path, 8.26)))
    assert fit.relation.name == "3d-h"
    assert [c.kind for c in fit.contacts if c.environment == "plate"] == ["curved"]
    loose = contacts(load_scene(bore_scene(tmp_path, 10.0, offset=2.0)))
    touching = [c for c in loose.contacts if c.environment == "plate"]
    assert touching and all(c.kind != "curved" and not c.mating.get("curvature_equal") for c in touching)


def test_a_peg_leaning_on_one_side_of_its_clearance_bore_is_still_the_mate(tmp_path):
    """As every simulated insertion ends: the peg against one side of the bore."""
    leaning = contacts(load_scene(bore_scene(tmp_path, 8.26, offset=0.26)))
    assert [c.kind for c in leaning.contacts if c.environment == "plate"] == ["curved"]
    assert leaning.relation.name == "3d-h"


@pytest.mark.parametrize("convex, concave, mates", [
    (8.0, 8.26, True),      # 0.26 mm radial clearance: a sliding fit
    (8.0, 8.31, False),     # beyond the 0.3 mm of the table
    (8.0, 7.9, True),       # 1.25 percent smaller: modelling, within 2 percent
    (8.0, 7.7, False),      # an interference no model has
    (100.0, 101.5, True),   # 1.5 percent of a large bore
])
def test_the_fit_of_the_mating_table(convex, concave, mates):
    fit = load_kb().mating.fit
    assert fit == Fit(0.3, 0.02, fit.fits) and "H7/g6 sliding" in fit.fits
    assert fit.mates(convex, concave) is mates


def test_a_modelled_thread_is_simulated_as_its_cylinder():
    """The nut's thread filled and bored to its nominal radius, the bolt's cut
    and filled to it: convex pieces slide along them as along a stated thread."""
    import trimesh
    from apo_kb.simulation.bodies import simulated_mesh

    world = load_scene(CAD / "nut_m8_on_bolt.yaml")
    for oid in ("nut", "bolt"):
        body = world.objects[oid].body
        (thread,) = [s for s in body.surfaces if "thread" in s.params]
        v, f = simulated_mesh(body)
        assert trimesh.Trimesh(v, f).volume > 0
        # no finer than the part and its cylinder's rings: the bolt's cut once
        # left 32,000 slivers that a finger near its shaft was tested against
        # at every physics step
        assert len(f) <= len(body.triangles) + 4 * 128
        axis, point, r = thread.params["axis"], thread.params["point"], thread.params["radius"]
        t = thread.params["thread"]
        d = v - point
        along = d @ axis
        rho = np.linalg.norm(d - np.outer(along, axis), axis=1)
        inside = np.abs(along) < t["length"] / 2 - 0.1
        assert (np.abs(rho - r) < 1e-3).sum() >= 128             # the cylinder's rings
        # no crest or root of the thread is left between the cylinder and them
        if thread.convex:
            left = inside & (rho > r + 0.01) & (rho < t["major_diameter"] / 2 + 0.01)
        else:
            left = inside & (rho > t["minor_diameter"] / 2 - 0.01) & (rho < r - 0.01)
        assert not left.any()


@pytest.mark.parametrize("measured, pitch, nominal", [
    (11.70, 1.75, 12.0),    # a loose fit's bolt: its crest cut back
    (12.33, 1.75, 12.0),    # its nut: minor diameter plus 5/4 H, over the nominal
    (15.68, 2.0, 16.0),
    (12.0, 1.5, 12.0),      # a fine pitch
    (11.0, 1.75, 11.0),     # too far from any M12 x 1.75: as measured
    (12.0, 1.6, 12.0),      # no standard thread of that pitch: as measured
])
def test_a_measured_thread_takes_its_standard_size(measured, pitch, nominal):
    from apo_kb.knowledge.model import nominal_thread

    assert nominal_thread(measured, pitch, load_kb().standard_threads) == pytest.approx(nominal)


def test_a_loose_bolt_and_nut_mate_by_their_standard_size(tmp_path):
    """A bolt modelled 3 percent thin and a nut 3 percent wide (a loose fit, as
    published simulation assets are) still mate: both are M8 x 1.25."""
    import shutil

    import trimesh

    (tmp_path / "parts").mkdir()
    for name, k in (("bolt_m8", 0.97), ("nut_m8", 1.03)):
        tm = trimesh.load(CAD / "parts" / f"{name}_coarse.stl", force="mesh")
        tm.vertices[:, :2] *= k                               # across the axis only: the pitch stays
        tm.export(tmp_path / "parts" / f"{name}_coarse.stl")
    shutil.copy(CAD / "nut_m8_on_bolt.yaml", tmp_path / "s.yaml")
    report = contacts(load_scene(tmp_path / "s.yaml"))
    (mate,) = [c for c in report.contacts if c.manipulated_surface.name == "nut.thread"
               and c.environment_surface.name == "bolt.thread"]
    assert mate.kind == "curved" and [(m.mate, m.holds) for m in mate.mates] == [("bolt-nut", True)]
    assert mate.environment_surface.params["thread"]["measured_diameter"] == pytest.approx(8.0 * 0.97, abs=0.05)
    assert mate.properties["manipulated"]["nut"]["diameter"] == 8.0
    # what the threads explain is theirs alone: the face under the nut and the mate
    assert report.relation.name == "3d-h"
