"""The programs of the built-in demonstrations, run by an executor that follows
only the documented contract: each step ends within 1 mm and 1 degree of the
observed pose, the gripper and the carried object penetrate nothing by more than
0.5 mm, every guarded move ends in contact."""

import json

import jsonschema
import numpy as np
import pytest

from apo_kb import load_kb, recognize_sequence, step_program
from apo_kb.cli.step_commands import DEMONSTRATIONS
from apo_kb.files.schema import load_schema
from apo_kb.files.scene_files import example_scenes_dir
from apo_kb.robot.collisions import gripper_parts
from apo_kb.robot.renderers import program_json
from contract_executor import ContractExecutor

KB = load_kb()


def executed(demo):
    steps = recognize_sequence(example_scenes_dir() / demo, kb=KB)
    programs = [step_program(s, KB) for s in steps]
    doc = json.loads(json.dumps(program_json(steps, programs, KB.gripper(), steps[0].after.unit)))
    jsonschema.Draft202012Validator(load_schema("program")).validate(doc)
    out = []
    for s, st in zip(steps, doc["steps"]):
        m = s.after.objects[s.manipulated]
        env = [(o.id, o.world_vertices, o.body.triangles) for o in s.after.objects.values() if o.id != s.manipulated]
        # the fingers open as the step's release commands say (the contract's field)
        openings = {c["opening"] for c in st["commands"] if c["command"] == "release"}
        assert len(openings) == 1, openings
        opening = openings.pop()
        parts = [c * np.array([1.0, -1.0, -1.0]) for c in gripper_parts(KB.gripper(), opening)]
        ex = ContractExecutor((m.body.vertices, m.body.triangles), env, parts)
        out.append((s, ex.run(st)))
    return out


@pytest.mark.parametrize("demo", DEMONSTRATIONS)
def test_every_built_in_step_executes_as_observed(demo):
    for step, r in executed(demo):
        name = f"{demo}: {step.manipulated}"
        assert r.inconsistent == [], name
        assert r.position_error <= 1.0 and r.angle_error_deg <= 1.0, (name, r)
        assert r.worst_penetration <= 0.5, (name, r.worst_penetration, r.worst_at)
        assert r.guarded_without_contact == [], (name, r.guarded_without_contact)
        assert r.kept_not_felt == [], (name, r.kept_not_felt)
