"""Build scenes/depth/castle/: one depth frame of 001's castle scene laid out
as the BOP benchmark lays out a real sensor's (docs/observation.md, "Locating
a known part in one depth image").

    python scenes/depth/make_frame.py        # rewrites scenes/depth/castle/

One camera 45 degrees above the tables sees the castle on the table and the
block and stick waiting on the part table. Its depth is stored as a Kinect
stores it: whole millimetres, 1 mm of noise, pixels missing along depth edges
and here and there. The folder holds what a BOP test scene holds for one
image: ``depth/000000.png``, ``scene_camera.json`` (cam_K, depth_scale and the
camera's pose), ``scene_gt.json`` (each object's true cam_R_m2c and cam_t_m2c),
``scene_gt_info.json`` (each object's visible box), ``models/obj_*.ply`` in
mm and ``models/models_info.json`` (each model's diameter and the turns its
symmetry makes equal, as BOP gives them: 4x4 row-major, mm). The tests and the docs read it as committed.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SCENE = ROOT / "scenes/papers/001_castle/s1_castle_on_table.yaml"
#: The objects written as models, in order: obj_000001.ply, ...
OBJECTS = ("castle", "block", "stick")


def frame(world, cam, noise_mm: float = 1.0, seed: int = 0):
    """The depth (h, w) uint16 mm and object ids (h, w) of ``world`` seen by ``cam``."""
    from apo_kb.simulation.bullet import pybullet_module, session
    from apo_kb.simulation.recorder import RecordOptions, noisy_depth
    from apo_kb.simulation.rendering import Renderer

    p, _ = pybullet_module()
    with session() as client:
        r = Renderer(p, client, world, 1.0)
        r.set_hand(None)
        _, z, ids = r.render(cam)
    depth = noisy_depth(z, 1.0, RecordOptions(noise_mm=noise_mm), np.random.default_rng(seed))
    return depth, ids


def write(out: Path, world, cam, depth, ids) -> None:
    """The BOP files of one image (id 0) of ``world`` under ``out``."""
    import trimesh
    from PIL import Image

    (out / "depth").mkdir(parents=True, exist_ok=True)
    (out / "models").mkdir(exist_ok=True)
    Image.fromarray(depth).save(out / "depth" / "000000.png")
    cam_entry = {**cam.to_bop(), "width": cam.size[0], "height": cam.size[1]}
    from apo_kb.observation.registration import surface_model, symmetries

    order = list(world.objects)
    gt, info, models = [], [], {}
    for k, oid in enumerate(OBJECTS, 1):
        obj = world.objects[oid]
        body = obj.body
        trimesh.Trimesh(body.vertices, body.triangles, process=False).export(out / "models" / f"obj_{k:06d}.ply")
        sm = surface_model(body.vertices, body.triangles)
        turns = []
        for r in symmetries(sm)[1:]:
            t = np.eye(4)
            t[:3, :3], t[:3, 3] = r, sm.centre - r @ sm.centre
            turns.append([round(float(x), 6) for x in t.reshape(-1)])
        span = body.vertices.max(axis=0) - body.vertices.min(axis=0)
        models[str(k)] = {"diameter": round(float(np.linalg.norm(span)), 4), "symmetries_discrete": turns}
        m2c = cam.world2camera @ obj.object2world
        gt.append({"cam_R_m2c": [round(float(x), 8) for x in m2c[:3, :3].reshape(-1)],
                   "cam_t_m2c": [round(float(x), 4) for x in m2c[:3, 3]], "obj_id": k})
        v, u = np.nonzero((ids == order.index(oid)) & (depth > 0))
        info.append({"bbox_visib": [int(u.min()), int(v.min()), int(u.max() - u.min() + 1),
                                    int(v.max() - v.min() + 1)], "px_count_visib": int(len(u))})
    for name, data in (("scene_camera.json", {"0": cam_entry}), ("scene_gt.json", {"0": gt}),
                       ("scene_gt_info.json", {"0": info}), ("models/models_info.json", models)):
        (out / name).write_text(json.dumps(data) + "\n")


def main(argv) -> int:
    import apo_kb
    from apo_kb.observation.cameras import look_at

    world = apo_kb.load_scene(SCENE)
    cam = look_at("kinect", eye=(150.0, -520.0, 520.0), target=(200.0, 0.0, 10.0), size=(640, 480),
                  fov_y_deg=45.0, depth_scale=1.0)
    depth, ids = frame(world, cam)
    write(HERE / "castle", world, cam, depth, ids)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
