"""`apo_kb.locate` on depth frames laid out as BOP lays them out: ADD or ADD-S
against the ground truth, CPU time and peak memory, one row an object.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/bench_locate.py            # scenes/depth/castle
    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/bench_locate.py lmo/test/000002 --images 3

A BOP scene folder holds depth/, scene_camera.json, scene_gt.json and
scene_gt_info.json; its models are in ../../models (--models), the points that
ADD is measured on in ../../models_eval where it exists. Each object is located
in its visible box (scene_gt_info's bbox_visib, a detector's box). An object
that models_info.json gives symmetries is measured by ADD-S, the others by ADD;
an error below a tenth of the model's diameter passes (the classic criterion).

The reference, in the same run on the same points: the ground-truth pose
assessed by the same fit (the share of the box's points it explains, and how
far ICP moves it, which is how far the truth lies off the depth).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _truth(g) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = np.reshape(g["cam_R_m2c"], (3, 3)), g["cam_t_m2c"]
    return t


def _reference(depth_png, camera, model_path, box, truth, inlier):
    """The truth's own fit to the box's points, and how far ICP moves it."""
    import trimesh

    from apo_kb.files.depth_files import read_camera_file, read_depth_png
    from apo_kb.observation.cameras import Camera
    from apo_kb.observation.registration import assess_fit, point_to_plane_icp, surface_model

    cam = read_camera_file(camera, depth_png.stem.lstrip("0") or "0")
    d = read_depth_png(depth_png).astype(float) * cam.depth_scale
    x, y, w, h = box
    keep = np.zeros(d.shape, bool)
    keep[y:y + h, x:x + w] = True
    keep &= d > 0
    c = Camera("ref", cam.K, np.eye(4), (d.shape[1], d.shape[0]), 1.0)
    pts, nrm = c.points_from_depth(d, keep), c.normals_from_depth(d, keep)
    m = trimesh.load(model_path, process=False)
    sm = surface_model(m.vertices, m.faces, spacing=2.0)
    eyes = np.zeros_like(pts)
    fit = assess_fit(sm, truth, pts, nrm, eyes, inlier, None)
    moved = point_to_plane_icp(sm, truth, pts, nrm, eyes, (3 * inlier, inlier), 10)
    return fit.inliers, float(np.linalg.norm(moved[:3, 3] - truth[:3, 3]))


def rows(scene: Path, models: Path, images):
    import trimesh

    import apo_kb
    from apo_kb.observation.registration import add_mm, adds_mm

    info_file = models / "models_info.json"
    minfo = json.loads(info_file.read_text()) if info_file.is_file() else {}
    evals = models.parent / "models_eval"
    gt = json.loads((scene / "scene_gt.json").read_text())
    gti = json.loads((scene / "scene_gt_info.json").read_text())
    for image in images:
        png = scene / "depth" / f"{int(image):06d}.png"
        for g, inf in zip(gt[str(image)], gti[str(image)]):
            oid = g["obj_id"]
            model = models / f"obj_{oid:06d}.ply"
            ev = evals / model.name if (evals / model.name).is_file() else model
            pts = np.asarray(trimesh.load(ev, process=False).vertices, float)
            meta = minfo.get(str(oid), {})
            diameter = meta.get("diameter") or float(np.linalg.norm(pts.max(0) - pts.min(0)))
            symmetric = bool(meta.get("symmetries_discrete") or meta.get("symmetries_continuous"))
            tracemalloc.start()
            t0 = time.process_time()
            loc = apo_kb.locate(png, scene / "scene_camera.json", model, box=inf["bbox_visib"])
            cpu = time.process_time() - t0
            peak = tracemalloc.get_traced_memory()[1] / 1e6
            tracemalloc.stop()
            truth = _truth(g)
            err = (adds_mm if symmetric else add_mm)(pts, loc.model2camera, truth)
            ref_inl, ref_off = _reference(png, scene / "scene_camera.json", model, inf["bbox_visib"], truth,
                                          loc.inlier_mm)
            yield {"image": image, "obj": oid, "visib": inf.get("visib_fract"), "metric": "ADD-S" if symmetric
                   else "ADD", "error_mm": err, "diameter_mm": diameter, "pass": err < 0.1 * diameter,
                   "found": loc.found, "inliers": loc.fit.inliers, "truth_inliers": ref_inl,
                   "truth_off_mm": ref_off, "cpu_s": cpu, "peak_mb": peak}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene", nargs="?", default=str(ROOT / "scenes/depth/castle"), help="a BOP scene folder")
    ap.add_argument("--models", help="the models folder (default: SCENE/../../models, or SCENE/models)")
    ap.add_argument("--images", help="image ids, comma-separated (default: every image with a depth file)")
    args = ap.parse_args(argv)
    scene = Path(args.scene)
    models = Path(args.models) if args.models else (
        scene / "models" if (scene / "models").is_dir() else scene.parent.parent / "models")
    images = ([s.strip() for s in args.images.split(",")] if args.images else
              [str(int(p.stem)) for p in sorted((scene / "depth").glob("*.png"))])
    out = list(rows(scene, models, images))
    print("| image | object | visible | metric | error mm | % of diameter | < 10 % | found | inliers | "
          "truth's inliers | truth off the depth mm | CPU s | peak MB |")
    print("| ---: | ---: | ---: | --- | ---: | ---: | --- | --- | ---: | ---: | ---: | ---: | ---: |")
    for r in out:
        vis = "-" if r["visib"] is None else f"{r['visib']:.2f}"
        print(f"| {r['image']} | {r['obj']} | {vis} | {r['metric']} | {r['error_mm']:.1f} | "
              f"{100 * r['error_mm'] / r['diameter_mm']:.1f} | {'yes' if r['pass'] else 'no'} | "
              f"{'yes' if r['found'] else 'no'} | {r['inliers']:.2f} | {r['truth_inliers']:.2f} | "
              f"{r['truth_off_mm']:.1f} | {r['cpu_s']:.1f} | {r['peak_mb']:.0f} |")
    passed = sum(r["pass"] for r in out)
    silent = sum(r["found"] and not r["pass"] for r in out)
    print(f"\n{passed} of {len(out)} within a tenth of the diameter; {silent} reported found but not within it; "
          f"median CPU {np.median([r['cpu_s'] for r in out]):.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
