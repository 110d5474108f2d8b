"""Benchmark: the rotational relation of a contact state, against the contact search it follows.

For each state: the contact search (apo_kb.contacts, the reference: every
command that shows a rotational relation runs it first) and the rotational
analysis on its report (contact points, the twist cone's lineality and its LP).
CPU-time medians of three runs on fresh worlds, and the analysis's traced peak
memory. The states cover every kind of contact the analysis meets: faces (a
block on a table), a bore (a round peg), a thread (a nut before it seats, the
M12 CAD nut with modelled threads) and a socket of 1,000 to 100,000 triangles,
the largest tessellation a user meets.

Run: .venv/bin/python bench/bench_rotational.py
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import yaml

from apo_kb import contacts, load_kb, load_scene
from apo_kb.world.contact_points import rotational_freedom

sys.path.insert(0, str(Path(__file__).resolve().parent))   # the benches' own modules
from bench_scaling import cpu, traced_peak_mb  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _socket(tmp: Path, faces: int) -> Path:
    seg = int(round((2 * faces) ** 0.5))
    doc = yaml.safe_load((ROOT / "scenes/curved/ball_in_socket.yaml").read_text())
    for o in doc["objects"]:
        shape = o["shape"]
        if "sphere" in shape:
            shape["sphere"]["segments"] = seg
        for part in shape.get("difference", []):
            if "sphere" in part:
                part["sphere"]["segments"] = seg
    path = tmp / f"socket_{faces}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def _nut_up(tmp: Path) -> Path:
    text = (ROOT / "scenes/curved/nut_on_stud.yaml").read_text().replace("[0, 0, 23.25]", "[0, 0, 27.25]")
    path = tmp / "nut_up.yaml"
    path.write_text(text)
    return path


def main(repeat: int = 3) -> int:
    kb = load_kb()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        cases = [("block on a table (faces)", ROOT / "scenes/relations/3d-a_block_on_table.yaml"),
                 ("round peg through a bore", ROOT / "scenes/curved/round_peg_through_hole.yaml"),
                 ("nut before it seats (thread)", _nut_up(tmp)),
                 ("M12 nut, modelled threads (CAD)", ROOT / "scenes/cad/nut_m12_on_bolt.yaml")]
        cases += [(f"ball in a socket, {n:,} triangles", _socket(tmp, n)) for n in (1_000, 10_000, 100_000)]
        print("| state | relation | rotational | contacts CPU s (reference) | rotational CPU s | ratio | "
              "rotational peak MB |")
        print("| --- | --- | --- | ---: | ---: | ---: | ---: |")
        for name, path in cases:
            worlds = [load_scene(path, kb=kb) for _ in range(repeat)]
            it = iter(worlds)
            ref, report = cpu(lambda: contacts(next(it), kb=kb), repeat)
            cost, (freedom, rel) = cpu(lambda: rotational_freedom(report, kb), repeat)
            peak = traced_peak_mb(lambda: rotational_freedom(report, kb))
            print(f"| {name} | {report.relation.name} | {rel.id if rel else '-'} | {ref:.3f} | {cost:.3f} | "
                  f"{cost / max(ref, 1e-9):.2f} | {peak:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
