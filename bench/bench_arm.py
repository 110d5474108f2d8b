"""Benchmark: the whole-arm check of `apo-kb run`, against the recognition and
programming it follows.

For each demonstration and cell: the reference, recognising every step and
making its program (what `run --no-arm-check` does), then the arm check of
those programs (apo_kb.check_arm: inverse kinematics at every waypoint 10 mm
and 10 degrees apart, flips, singular poses, every link against every object).
CPU-time medians of three runs, the waypoints checked, and the check's traced
peak memory (pybullet's own C++ allocations are not traced; the process's
peak resident memory so far is printed beside it). The demonstrations cover
every kind of step: carried (the castle), a regrasped turn (the knob), a lid
swung on its hinge (whose first grasp the Panda cannot do), screwed nuts and a
bolt (hundreds of waypoints: the largest programs the built-in scenes make).

Run: .venv/bin/python bench/bench_arm.py
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))   # the benches' own modules
from bench_scaling import cpu, rss_mb, traced_peak_mb  # noqa: E402

import apo_kb  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DEMOS = ("papers/001_castle/demonstration.yaml", "revolute/knob.demonstration.yaml",
         "revolute/lid.demonstration.yaml", "papers/000_bar/demonstration.yaml",
         "papers/000_assembly/demonstration.yaml")
CELLS = ("panda", "xarm6")


def main() -> None:
    kb = apo_kb.load_kb()
    print("| demonstration | cell | steps | waypoints | recognise + program s | arm check s | ratio | "
          "traced peak MB | process peak MB |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for demo in DEMOS:
        path = ROOT / "scenes" / demo

        def reference():
            steps = apo_kb.recognize_sequence(path, kb=kb)
            return steps, [apo_kb.step_program(s, kb) for s in steps]

        ref_s, (steps, programs) = cpu(reference, 3)
        for name in CELLS:
            cell = apo_kb.load_cell(ROOT / "cells" / f"{name}.yaml")
            arm_s, (_, _, arm) = cpu(lambda: apo_kb.check_arm(steps, programs, cell=cell, kb=kb), 3)
            peak = traced_peak_mb(lambda: apo_kb.check_arm(steps, programs, cell=cell, kb=kb))
            waypoints = sum(len(q) for paths in arm["paths"] for q in paths.values())
            print(f"| {demo} | {name} | {len(steps)} | {waypoints} | {ref_s:.2f} | {arm_s:.2f} | "
                  f"{arm_s / ref_s:.1f} | {peak:.1f} | {rss_mb():.0f} |", flush=True)


if __name__ == "__main__":
    main()
