"""A cantilever snap fit: the snap-fit mate, the model that pushes a part past its
catches, the hooks that bend in simulation, and a scene's flex refused where it
cannot be."""

import logging
import re

import numpy as np
import pytest

import apo_kb
from apo_kb import InputError, load_kb, load_scene, recognize, render_text, step_program
from helpers import SCENES

SNAP = SCENES / "snap"
KB = load_kb()


def test_the_plug_is_pushed_past_its_catches():
    step = recognize(SNAP / "plug_waiting.yaml", SNAP / "plug_seated.yaml")
    assert step.end.relation.name == "3d-i"            # enclosed: it leaves only by bending its hooks
    assert step.models == ["s-to-i-snap-fit"]
    s = step.arcs[-1].slots
    assert (s["SF"], s["SL"], s["SE"]) == (pytest.approx(20.0), pytest.approx(30.0), pytest.approx(18.0))
    np.testing.assert_allclose(s["AN"], [0, 0, 1], atol=1e-9)      # the way in, from the contacts' areas
    cmds = step_program(step, KB)
    (snap,) = [c for c in cmds if c.op == "snap"]
    assert snap.args["limit"] == pytest.approx(30.0) and snap.args["stop_force_n"] > 0
    np.testing.assert_allclose(snap.obj[:3, 3], [0, 0, 36], atol=1e-9)
    assert re.search(r"SNAPS \(1, \(0\.000, 0\.000, 47\.000\), .*, 30\.000\)", render_text(cmds, KB))


def test_a_hook_narrower_than_its_recess_does_not_mate():
    mate = KB.mates["snap-fit"]
    hook, recess = {"width": 10.0, "undercut": 1.5, "force": 10.0}, {"width": 12.0, "undercut": 1.5}
    assert mate.verdict({"snap-hook": hook}, {"snap-recess": recess}).why == "width 10 vs 12"
    assert mate.verdict({"snap-hook": hook}, {"snap-recess": {**recess, "width": 10.4}}).holds


def test_the_hooks_bend_in_simulation_and_snap_past_their_catches(caplog):
    """Pressed in, the force rises on the hooks' lead-ins and drops once they
    bend; the plug ends seated and enclosed, as observed."""
    with caplog.at_level(logging.INFO, logger="apo_kb.simulation"):
        (run,) = apo_kb.simulate(SNAP / "plug.demonstration.yaml")
    assert run.success, run.failures
    assert run.relation == "3d-i" and run.models == ["s-to-i-snap-fit"]
    assert run.position_error_mm < 1.0 and run.angle_error_deg < 1.0
    (line,) = [r.getMessage() for r in caplog.records if r.getMessage().startswith("snap: the force peaked")]
    peak, drop = (float(x) for x in re.match(r"snap: the force peaked at ([\d.]+) N .* dropped to ([\d.]+) N", line).groups())
    assert peak > 10.0 and drop < 0.5 * peak


def test_rigid_hooks_jam_on_their_lead_ins(tmp_path):
    """The same plug without its flex: its barbs stand on the walls' edges and
    the press gives up at its limit, as it says."""
    for name in ("plug_waiting.yaml", "plug_seated.yaml"):
        text = (SNAP / name).read_text()
        (tmp_path / name).write_text(re.sub(r"    flex:\n(      .*\n|         .*\n)+", "", text))
    assert "flex" not in (tmp_path / "plug_seated.yaml").read_text()
    (run,) = apo_kb.simulate([tmp_path / "plug_waiting.yaml", tmp_path / "plug_seated.yaml"])
    assert not run.success
    assert any("the hooks did not give" in f for f in run.failures), run.failures


def test_flex_on_a_fixed_object_is_refused_where_it_is_written(tmp_path):
    text = (SNAP / "plug_seated.yaml").read_text().replace("  - id: plug\n", "  - id: plug\n    fixed: true\n")
    (tmp_path / "s.yaml").write_text(text)
    with pytest.raises(InputError, match=r"s\.yaml:\d+:\d+: expected flex on a movable object; 'plug' is fixed"):
        load_scene(tmp_path / "s.yaml")
