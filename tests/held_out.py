"""Demonstrations the shipped ones do not have: a part taken from the table
into a scene of one state (tests/robot/test_held_out_programs.py, the fits in
tests/simulation)."""

from __future__ import annotations

import numpy as np
import yaml

from apo_kb import load_kb, load_scene

KB = load_kb()


def demonstration_of(scene, out):
    """A demonstration into ``scene`` (a file of one state): before it, the
    manipulated part stands on the table where nothing is near, as it is
    turned in the scene; grasps from above (fingers along x and along y, 8 mm
    below its top) when the scene gives none."""
    world = load_scene(scene, KB)
    mid = world.manipulated
    lo, hi = (np.asarray(v, float) for v in world.objects[mid].aabb)
    spot = _free_spot(world, mid, hi - lo)
    after = yaml.safe_load(scene.read_text())
    before = yaml.safe_load(scene.read_text())
    del before["manipulated"]
    part = next(o for o in after["objects"] if o["id"] == mid)
    t = np.array(world.objects[mid].object2world, float)  # the scene's pose, as the library reads it
    inv = np.linalg.inv(t)
    if not part.get("grasps"):
        top = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, hi[2] - min(8.0, (hi - lo)[2] / 3)])
        at = (inv @ np.r_[top, 1.0])[:3]
        part["grasps"] = [{"name": f"top-{axis}", "position": at.tolist(),
                           "approach": (inv[:3, :3] @ [0, 0, 1.0]).tolist(),
                           "closing": (inv[:3, :3] @ np.eye(3)[k]).tolist(),
                           "opening": float(min(80.0, (hi - lo)[k] + 12))} for k, axis in enumerate("xy")]
    moved = t.copy()
    moved[:3, 3] += [spot[0] - (lo[0] + hi[0]) / 2, spot[1] - (lo[1] + hi[1]) / 2, spot[2] - lo[2]]
    for o in before["objects"]:
        if o["id"] == mid:
            o["grasps"] = part["grasps"]
            o["pose"] = {"matrix": moved.tolist()}
    out.mkdir()
    (out / "s0.yaml").write_text(yaml.safe_dump(before, sort_keys=False))
    (out / "s1.yaml").write_text(yaml.safe_dump(after, sort_keys=False))
    demo = {"kind": "demonstration", "description": f"into {scene.name}",
            "states": [{"scene": "s0.yaml"}, {"scene": "s1.yaml", "manipulated": mid}]}
    (out / "demonstration.yaml").write_text(yaml.safe_dump(demo, sort_keys=False))
    return out / "demonstration.yaml"


def _free_spot(world, mid, size):
    """A point on the table's top, nearest a corner toward the robot, 60 mm clear of everything."""
    table = next(o for o in world.objects.values() if o.role == "table")
    lo, hi = (np.asarray(v, float) for v in table.aabb)
    others = [tuple(np.asarray(v, float) for v in o.aabb) for o in world.objects.values() if o.id not in (mid, table.id)]
    goal = (lo[:2] + hi[:2]) / 2 + 80.0
    grid = [(x, y) for x in np.linspace(lo[0] + size[0], hi[0] - size[0], 25)
            for y in np.linspace(lo[1] + size[1], hi[1] - size[1], 25)]
    for x, y in sorted(grid, key=lambda c: float(np.hypot(c[0] - goal[0], c[1] - goal[1]))):
        a = np.array([x - size[0] / 2 - 60, y - size[1] / 2 - 60, hi[2]])
        b = np.array([x + size[0] / 2 + 60, y + size[1] / 2 + 60, hi[2] + size[2] + 100])
        if all((b < olo).any() or (a > ohi).any() for olo, ohi in others):
            return np.array([x, y, hi[2]])
    raise AssertionError("no free spot on the table")
