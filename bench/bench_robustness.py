"""Robustness: pose noise on the observed after-states, with and without the clean-up.

For every built-in demonstration and each noise level sigma (mm and degrees:
every axis of the translation and the angle of a rotation about a random axis
drawn with that standard deviation), the manipulated object's observed
after-pose of each step is perturbed, the step is recognised from the noisy
observation, its program generated, and the program run by the contract
executor (tests/contract_executor.py, which follows only docs/programs.md)
against the true scene. A step is

* recognised when its relation and task models equal those of the noise-free
  observation;
* executed when the executed object ends within 1 mm and 1 degree of the true
  after-pose, nothing is penetrated by more than 0.5 mm and every guarded move
  ends in contact;
* executed honestly (issue 30's criterion) when it is executed, or its part
  makes the true step's contacts and relation, penetrates nothing by more than
  0.5 mm, is within 1 mm and 1 degree along the twists the contacts constrain
  and, along those they leave free, within the observation's own error.

This is the papers' claim that the clean-up absorbs observation error, in numbers.

    .venv/bin/python bench/bench_robustness.py [--seeds 20] [--sigmas 0,0.5,1,2] [--tolerances scene|noise] [--workers N] [--cluster ADDRESS]

The runs go through apo_kb's batch engine: one task a noise level, clean-up
and seed, on every core (or --workers N, or a Dask cluster). CPU seconds are
the workers' own.
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "bench"))

from apo_kb import ApoError, contacts, load_demonstration, load_kb, recognize, step_program  # noqa: E402
from apo_kb.cli.step_commands import DEMONSTRATIONS  # noqa: E402
from apo_kb.files.scene_files import example_scenes_dir  # noqa: E402
from apo_kb.reasoning.cleanup import settle  # noqa: E402
from apo_kb.world.contact_report import find_contacts  # noqa: E402
from apo_kb.geometry.poses import matrix_about_axis, rotation_angle_deg, rotvec_from_matrix  # noqa: E402
from apo_kb.tolerances import mm_per_unit  # noqa: E402
from apo_kb.world.contact_points import rotational_freedom  # noqa: E402
from apo_kb.robot.collisions import gripper_parts  # noqa: E402
from apo_kb.robot.renderers import pose_json, program_json  # noqa: E402
from contract_executor import ContractExecutor  # noqa: E402
from engine_options import add_engine_options, add_noise_options, in_group, noise_tasks, run_all  # noqa: E402


def noisy(world, oid, sigma, rng, tolerances="scene"):
    """``world`` with ``oid``'s pose perturbed by ``sigma`` (mm and degrees);
    ``tolerances="noise"`` widens its tolerances for that noise."""
    w = copy.copy(world)
    w.objects = dict(world.objects)
    o = copy.copy(world.objects[oid])
    t = o.object2world.copy()
    if sigma > 0:
        axis = rng.normal(size=3)
        t[:3, :3] = matrix_about_axis(axis, rng.normal(0, sigma)) @ t[:3, :3]
        t[:3, 3] = t[:3, 3] + rng.normal(0, sigma, size=3)
    o.__dict__ = dict(o.__dict__)
    o.object2world = t
    w.objects[oid] = o
    w._boxes = None
    if tolerances == "noise":
        w.tolerances = world.tolerances.for_noise(sigma, sigma)
    return w


def honest(kb, truth, step, r, observed) -> bool:
    """The honest criterion: the executed part makes the true step's contacts and
    relation (read after settling, ``cleanup.settle``), penetrates nothing by
    more than 0.5 mm, is within 1 mm and 1 degree of the true pose along the
    twists its contacts constrain, and along the ones
    they leave free (geometry/twists.py) within the observation's own error
    (``observed``: its mm and degrees off the truth, at least 1 and 1)."""
    mid = step.manipulated
    true_report = contacts(truth, mid, kb=kb)
    # a rest pose sunk a tenth of a millimetre (the physics' own penetration, which the
    # 0.5 mm bound accepts) wraps a cradle past half its bar: its contacts are read settled
    _, done = settle(contacts(truth.with_poses({mid: r.object2world}, manipulated=mid), mid, kb=kb),
                     lambda w: find_contacts(w, kb, mid))
    if done.relation.name != true_report.relation.name or r.worst_penetration > 0.5:
        return False
    if sorted((c.environment, c.pair) for c in done.contacts) != sorted((c.environment, c.pair)
                                                                       for c in true_report.contacts):
        return False
    freedom, _ = rotational_freedom(true_report, kb)
    t0, t1 = truth.objects[mid].object2world, r.object2world
    twist = np.concatenate([t1[:3, 3] - t0[:3, 3], rotvec_from_matrix(t1[:3, :3] @ t0[:3, :3].T) * freedom.length])
    free = freedom.free.T @ (freedom.free @ twist) if len(freedom.free) else np.zeros(6)
    bound = 1.0 / mm_per_unit(truth.unit)
    fixed = twist - free
    return (np.linalg.norm(fixed[:3]) <= bound and np.degrees(np.linalg.norm(fixed[3:]) / freedom.length) <= 1.0
            and np.linalg.norm(free[:3]) <= max(bound, observed[0])
            and np.degrees(np.linalg.norm(free[3:]) / freedom.length) <= max(1.0, observed[1]))


def executed(kb, truth, step, observed=(0.0, 0.0)):
    """Whether the step's program, run against the true scene, ends where it
    should: ``(strict, honest)``, strict within 1 mm and 1 degree of the true
    pose everywhere, honest as :func:`honest`."""
    doc = json.loads(json.dumps(program_json([step], [step_program(step, kb)], kb.gripper(), step.after.unit)))
    m = truth.objects[step.manipulated]
    doc["steps"][0]["object_after"] = pose_json(m.object2world)
    env = [(o.id, o.world_vertices, o.body.triangles) for o in truth.objects.values() if o.id != step.manipulated]
    opening = step.grasp.opening if step.grasp.opening is not None else kb.gripper().default_opening
    parts = [c * np.array([1.0, -1.0, -1.0]) for c in gripper_parts(kb.gripper(), opening)]
    r = ContractExecutor((m.body.vertices, m.body.triangles), env, parts).run(doc["steps"][0])
    strict = (r.position_error <= 1.0 and r.angle_error_deg <= 1.0 and r.worst_penetration <= 0.5
              and not r.guarded_without_contact)
    return strict, strict or (not r.guarded_without_contact and honest(kb, truth, step, r, observed))


#: What every worker computes once: the knowledge, the demonstrations and
#: their noise-free recognition.
STATE = {}


def prepare() -> None:
    kb = load_kb()
    demos = [(d, load_demonstration(example_scenes_dir() / d, kb)) for d in DEMONSTRATIONS]
    reference = {}
    for d, states in demos:
        for k, (b, a) in enumerate(zip(states, states[1:])):
            s = recognize(b, a, kb=kb)
            reference[(d, k)] = (s.end.relation.name, s.models, s.manipulated)
    STATE.update(kb=kb, demos=demos, reference=reference)


def measure(task) -> tuple:
    """(recognised, executed, steps) of one noise level, clean-up and seed."""
    sigma, clean, seed, widen = task
    kb, demos, reference = STATE["kb"], STATE["demos"], STATE["reference"]
    ok_r = ok_x = ok_h = n = 0
    rng = np.random.default_rng(1000 * seed + int(sigma * 10))
    for d, states in demos:
        for k, (b, a) in enumerate(zip(states, states[1:])):
            n += 1
            oid = a.manipulated or reference[(d, k)][2]
            seen = noisy(a, oid, sigma, rng, widen)
            t0, t1 = a.objects[oid].object2world, seen.objects[oid].object2world
            observed = (float(np.linalg.norm(t1[:3, 3] - t0[:3, 3])), rotation_angle_deg(t1[:3, :3] @ t0[:3, :3].T))
            try:
                s = recognize(b, seen, kb=kb, clean_up=clean)
            except ApoError:
                continue
            if (s.end.relation.name, s.models) == reference[(d, k)][:2]:
                ok_r += 1
                try:
                    strict, fair = executed(kb, a, s, observed)
                except ApoError:
                    continue
                ok_x += strict
                ok_h += fair
    return ok_r, ok_x, n, ok_h


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_noise_options(ap, seeds=20)
    add_engine_options(ap)
    args = ap.parse_args()
    groups, tasks = noise_tasks(args.sigmas, args.seeds, args.tolerances, args.first_seed)
    outcomes, line = run_all(measure, tasks, args, initializer=prepare)
    steps = outcomes[0]["value"][2]
    print(f"robustness: {steps} steps of {len(DEMONSTRATIONS)} demonstrations, {args.seeds} seeds per noise level, "
          f"tolerances: {args.tolerances}")
    print(f"{'sigma':>6} {'clean-up':>9} {'recognised':>11} {'executed':>9} {'honest':>7} {'steps':>6} {'cpu s':>6}")
    for sigma, clean in groups:
        mine = in_group((sigma, clean), tasks, outcomes)
        ok_r, ok_x, n, ok_h = (sum(o["value"][i] for o in mine) for i in range(4))
        cpu = sum(o["cpu_seconds"] for o in mine)
        print(f"{sigma:>6g} {'on' if clean else 'off':>9} {100 * ok_r / n:>10.1f}% {100 * ok_x / n:>8.1f}% "
              f"{100 * ok_h / n:>6.1f}% {n:>6} {cpu:>6.0f}")
    print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
