"""A dataset of demonstrations for batches: the shipped demonstrations, each
copy with its whole world turned about the vertical and moved on the floor.

    python bench/make_demonstrations.py data/ --count 200 --seed 0

writes ``data/demo_000/`` ... ``data/demo_199/``, each a ``demonstration.yaml``
and its scenes: copy k is demonstration k mod 5 of the built-in ones (the
castle, the 000 assembly, the bar, the unthreaded bolt, the wrong nut; or of
those ``--source`` names), every
object's pose turned by up to ``--yaw`` degrees about z and moved by up to
``--shift`` mm. The relations and task models are those of the original; the
programs differ by the motion. The robot's cell does not move: keep the turn
and shift small for simulation batches.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import yaml

from apo_kb.cli.step_commands import DEMONSTRATIONS
from apo_kb.files.scene_files import example_scenes_dir
from apo_kb.geometry.poses import matrix_from_rpy_deg, rpy_deg_from_matrix


def _moved(pose: dict, world2world) -> dict:
    m = np.eye(4)
    m[:3, :3] = matrix_from_rpy_deg(pose.get("rpy", [0, 0, 0]))
    m[:3, 3] = pose.get("position", [0, 0, 0])
    m = world2world @ m
    return dict(pose, position=[round(float(x), 6) for x in m[:3, 3]],
                rpy=[round(float(a), 6) for a in rpy_deg_from_matrix(m[:3, :3])])


def _scene(text: str, world2world, note: str) -> str:
    doc = yaml.safe_load(text)
    for obj in doc.get("objects", []):
        obj["pose"] = _moved(obj.get("pose", {}), world2world)
    doc["description"] = f"{doc.get('description', '')} ({note})".strip()
    return yaml.safe_dump(doc, sort_keys=False, width=110)


#: The built-in demonstrations by a short name, in the order copies cycle through them.
SOURCES = dict(zip(("castle", "assembly", "bar", "bolt", "nut"), DEMONSTRATIONS))


def make(out: Path, count: int, seed: int = 0, yaw_deg: float = 10.0, shift_mm: float = 20.0,
         sources=tuple(SOURCES)) -> list[Path]:
    """Write ``count`` demonstrations below ``out``, copies of ``sources`` in
    turn; returns their files."""
    rng = np.random.default_rng(seed)
    root = example_scenes_dir()
    written = []
    for k in range(count):
        source = root / SOURCES[sources[k % len(sources)]]
        yaw = np.radians(rng.uniform(-yaw_deg, yaw_deg))
        world2world = np.eye(4)
        world2world[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
        world2world[:2, 3] = rng.uniform(-shift_mm, shift_mm, 2)
        note = f"copy {k}: turned {np.degrees(yaw):.2f} deg, moved {world2world[0, 3]:.2f}, {world2world[1, 3]:.2f} mm"
        folder = out / f"demo_{k:03d}"
        folder.mkdir(parents=True, exist_ok=True)
        demo = yaml.safe_load(source.read_text())
        for state in demo["states"]:
            scene = source.parent / state["scene"]
            (folder / Path(state["scene"]).name).write_text(_scene(scene.read_text(), world2world, note))
            state["scene"] = Path(state["scene"]).name
        demo["description"] = f"{demo.get('description', '')} ({note})"
        (folder / "demonstration.yaml").write_text(yaml.safe_dump(demo, sort_keys=False, width=110))
        written.append(folder / "demonstration.yaml")
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path, help="the folder to write the demonstrations into")
    ap.add_argument("--count", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--yaw", type=float, default=10.0, help="largest turn about z, degrees (default 10)")
    ap.add_argument("--shift", type=float, default=20.0, help="largest move on the floor, mm (default 20)")
    ap.add_argument("--source", action="append", choices=list(SOURCES),
                    help="copy only this built-in demonstration (repeatable; default all five)")
    args = ap.parse_args(argv)
    files = make(args.out, args.count, args.seed, args.yaw, args.shift, tuple(args.source or SOURCES))
    print(f"wrote {len(files)} demonstrations to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
