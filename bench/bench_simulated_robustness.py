"""Robustness in simulation: pose noise on the observed after-states, executed by
the Panda in pybullet, with and without the clean-up (issue 8, item 7).

For each step of the built-in demonstrations but the screws (the castle's
three steps, 000_bar's bar and head, 000's bar and heads, the bolt into a plain
hole, the nut of the wrong pitch), the manipulated object's observed after-pose is
perturbed (every axis of the translation and the angle of a rotation about a
random axis with standard deviation sigma, mm and degrees), the step is
recognised from the noisy observation, its program generated and executed by
``apo_kb.simulation`` from the true before-state. A step is

* recognised when its relation and task models equal those of the noise-free
  observation;
* executed when, in addition, the part comes to rest within 1 mm and 1 degree of
  the true after-pose and the simulated world is recognised with the same
  relation and models;
* executed honestly when it is executed, or the part at rest makes the true
  step's contacts and relation and is within 1 mm and 1 degree along the twists
  they constrain and within the observation's own error along those they leave
  free (``bench_robustness.honest``; a penetration the simulation resolves).

    .venv/bin/python bench/bench_simulated_robustness.py [--seeds 5] [--sigmas 0,0.5,1,2] [--tolerances scene|noise] [--workers N] [--cluster ADDRESS]

Each run is a physics simulation of a few seconds of CPU time. The runs go
through apo_kb's batch engine, one task a noise level, clean-up and seed, on
every core (or --workers N, or a Dask cluster); CPU seconds are the workers'.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from bench_robustness import honest, noisy  # noqa: E402
from engine_options import add_engine_options, add_noise_options, in_group, noise_tasks, run_all  # noqa: E402

from apo_kb import ApoError, load_cell, load_demonstration, load_kb, recognize, step_program  # noqa: E402
from apo_kb.reasoning.recognition import recognize_step  # noqa: E402
from apo_kb.geometry.poses import rotation_angle_deg  # noqa: E402
from apo_kb.robot.renderers import pose_json, program_json  # noqa: E402
from apo_kb.simulation.loop import simulate_steps  # noqa: E402

#: (demonstration, step index): every built-in step but the screws (16 to 89
#: regrasp cycles each: minutes a run).
STEPS = (("scenes/papers/001_castle/demonstration.yaml", 0), ("scenes/papers/001_castle/demonstration.yaml", 1),
         ("scenes/papers/001_castle/demonstration.yaml", 2), ("scenes/papers/000_bar/demonstration.yaml", 0),
         ("scenes/papers/000_bar/demonstration.yaml", 2), ("scenes/papers/000_assembly/demonstration.yaml", 0),
         ("scenes/papers/000_assembly/demonstration.yaml", 1), ("scenes/papers/000_assembly/demonstration.yaml", 2),
         ("scenes/curved/bolt_unthreaded.demonstration.yaml", 0),
         ("scenes/curved/nut_wrong_pitch.demonstration.yaml", 0))


def run(kb, cell, before, truth, step):
    grip = kb.gripper()
    doc = json.loads(json.dumps(program_json([step], [step_program(step, kb)], grip, truth.unit)))
    doc["steps"][0]["object_after"] = pose_json(truth.objects[step.manipulated].object2world)

    def again(b, a, m, grasp):
        return recognize_step(b, a, kb, lambda *_: grasp, m)

    (r,) = simulate_steps([before, truth], [step], doc, kb, cell, grip, again)
    return r


def same_solid(obj, r):
    """The rest pose (4, 4) of ``r``; where the simulation found it the true
    solid turned about one of its symmetries (a bar spun about its axis as it
    rolled on the cradles: an angle error of 0 by the volume test of
    ``simulation.loop.pose_error``), the true orientation about the same
    centre, so that the honest criterion does not count the spin."""
    t = r.object2world
    truth = obj.object2world
    if rotation_angle_deg(t[:3, :3] @ truth[:3, :3].T) <= r.angle_error_deg + 1e-9:
        return t
    c = obj.body.vertices.mean(axis=0)
    out = truth.copy()
    out[:3, 3] = t[:3, :3] @ c + t[:3, 3] - truth[:3, :3] @ c
    return out


#: What every worker computes once: the knowledge, the cell and the steps'
#: noise-free recognition.
STATE = {}


def prepare() -> None:
    kb, cell = load_kb(), load_cell()
    cases = []
    for demo, k in STEPS:
        states = load_demonstration(ROOT / demo, kb)
        b, a = states[k], states[k + 1]
        ref = recognize(b, a, kb=kb)
        cases.append((b, a, ref.manipulated, (ref.end.relation.name, ref.models)))
    STATE.update(kb=kb, cell=cell, cases=cases)


def measure(task) -> tuple:
    """(recognised, executed, runs, failures) of one noise level, clean-up and seed."""
    sigma, clean, seed, widen = task
    kb, cell = STATE["kb"], STATE["cell"]
    ok_r = ok_x = ok_h = n = 0
    failures = []
    rng = np.random.default_rng(1000 * seed + int(sigma * 10))
    for b, a, oid, reference in STATE["cases"]:
        n += 1
        seen = noisy(a, oid, sigma, rng, widen)
        t0, t1 = a.objects[oid].object2world, seen.objects[oid].object2world
        observed = (float(np.linalg.norm(t1[:3, 3] - t0[:3, 3])), rotation_angle_deg(t1[:3, :3] @ t0[:3, :3].T))
        try:
            s = recognize(b, seen, kb=kb, clean_up=clean)
        except ApoError:
            continue
        if (s.end.relation.name, s.models) != reference:
            continue
        ok_r += 1
        try:
            r = run(kb, cell, b, a, s)
        except ApoError:
            continue
        good = r.success and (r.relation, r.models) == reference
        ok_x += good
        rest = SimpleNamespace(object2world=same_solid(a.objects[oid], r), worst_penetration=0.0)
        fair = good or (not r.failures and honest(kb, a, s, rest, observed))
        ok_h += fair
        if not good:
            failures.append(f"{r.manipulated}: {r.relation} {r.models} {r.position_error_mm:.2f} mm "
                            f"{r.angle_error_deg:.2f} deg (observed {observed[0]:.2f} mm {observed[1]:.2f} deg; "
                            f"{'honest' if fair else 'not honest'}) {r.failures}")
    return ok_r, ok_x, n, failures, ok_h


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_noise_options(ap, seeds=5)
    ap.add_argument("-v", "--verbose", action="store_true", help="print each failed run")
    add_engine_options(ap)
    args = ap.parse_args()
    groups, tasks = noise_tasks(args.sigmas, args.seeds, args.tolerances, args.first_seed)
    outcomes, line = run_all(measure, tasks, args, initializer=prepare)
    print(f"robustness in simulation: {len(STEPS)} steps, {args.seeds} seeds per noise level, "
          f"cell {load_cell().id} (grasp: {load_cell().grasp}), tolerances: {args.tolerances}")
    print(f"{'sigma':>6} {'clean-up':>9} {'recognised':>11} {'executed':>9} {'honest':>7} {'runs':>5} {'cpu s':>6}")
    for sigma, clean in groups:
        mine = in_group((sigma, clean), tasks, outcomes)
        ok_r, ok_x, n = (sum(o["value"][i] for o in mine) for i in range(3))
        ok_h = sum(o["value"][4] for o in mine)
        print(f"{sigma:>6g} {'on' if clean else 'off':>9} {100 * ok_r / n:>10.1f}% {100 * ok_x / n:>8.1f}% "
              f"{100 * ok_h / n:>6.1f}% {n:>5} {sum(o['cpu_seconds'] for o in mine):>6.0f}")
        if args.verbose:
            for o in mine:
                for f in o["value"][3]:
                    print(f"  {f}")
    print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
