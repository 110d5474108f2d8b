"""apo_kb's twist cone against the peer's on the same contact sets.

The peer, j-taka/PolyhedralConvexCones (Takamatsu et al., IJRR 2007: the
contact-state classifier of the same papers), computes the dual of a
polyhedral convex cone by Hirukawa's method: its maintaining directions (free
both ways) and its detaching directions (free one way). apo_kb computes the
same cone's lineality by singular vectors and its dimension by one linear
program (apo_kb.geometry.twists). Each case here is a shipped scene's contact
points and normals (apo_kb.world.contact_points), thinned to at most
``--points`` by farthest-point sampling (the peer's method is combinatorial
in the rows), and given to both as the same rows ``[n, (p - o) x n / L]``.

    sh bench/peer_cones/build.sh /tmp/peer                      # prints /tmp/peer/pcc_dual
    .venv/bin/python bench/peer_cones/compare.py /tmp/peer/pcc_dual
    .venv/bin/python bench/peer_cones/compare.py /tmp/peer/pcc_dual --write tests/data/peer_cones.json

Compared: the free-both-ways subspace (dimension, and the subspace itself, by
its projector), how many of those are rotations, and the dimension of the
cone's span (free both ways plus one way). ``--write`` keeps the rows and the
peer's answers for the test that checks apo_kb against them without the peer.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from apo_kb import contacts  # noqa: E402
from apo_kb.geometry.twists import TWIST_EPS, twist_freedom  # noqa: E402
from apo_kb.world.contact_points import contact_points  # noqa: E402

#: (case, scene): one contact state each, of every rotational kind shipped.
CASES = [
    ("knob on its shaft", "scenes/revolute/knob_on_shaft.yaml"),
    ("nut on its stud (flanks)", "scenes/revolute/nut_up_the_stud.yaml"),
    ("lid on its pin, on its stop", "scenes/revolute/lid_open.yaml"),
    ("lid closed on the box", "scenes/revolute/lid_closed.yaml"),
    ("ball in its socket", "scenes/curved/ball_in_socket.yaml"),
    ("bar across cradles", "scenes/curved/bar_across_cradles.yaml"),
    ("gear on its shaft", "scenes/cad/gear_on_shaft.yaml"),
    ("gear meshed with a fixed pinion", "scenes/cad/gear_pair_meshed.yaml"),
    ("peg through a plate", "scenes/cad/peg_through_plate.yaml"),
    ("bolt in its threaded hole", "scenes/curved/bolt_in_threaded_hole.yaml"),
    ("wedge in a groove", "scenes/polyhedra/wedge_in_groove.yaml"),
    ("cube on its corner", "scenes/polyhedra/cube_on_its_corner.yaml"),
    ("plug snapped into its housing", "scenes/snap/plug_seated.yaml"),
    ("cap locked by its bayonet", "scenes/bayonet/cap_locked.yaml"),
]


def thinned(points, normals, k, length):
    """At most ``k`` of the (point, normal) pairs, farthest-point sampled in
    (position / length, normal): spread over the contacts and their normals."""
    x = np.hstack([points / length, normals])
    if len(x) <= k:
        return points, normals
    pick = [0]
    d = np.linalg.norm(x - x[0], axis=1)
    for _ in range(k - 1):
        j = int(np.argmax(d))
        pick.append(j)
        d = np.minimum(d, np.linalg.norm(x - x[j], axis=1))
    pick = np.sort(pick)
    return points[pick], normals[pick]


def case_rows(scene, k):
    report = contacts(ROOT / scene)
    points, normals = contact_points(report)
    origin = report.world.objects[report.manipulated].object2world[:3, 3]
    length = max(float(np.linalg.norm(points - origin, axis=1).max()), 1e-9)
    points, normals = thinned(points, normals, k, length)
    rows = np.hstack([normals, np.cross(points - origin, normals) / length])
    return points, normals, origin, rows


def peer(binary, row_sets):
    text = f"{len(row_sets)}\n" + "".join(f"{len(r)} 6\n" + "\n".join(" ".join(f"{x:.17g}" for x in row) for row in r)
                                          + "\n" for r in row_sets)
    out = subprocess.run([binary], input=text, capture_output=True, text=True, check=True).stdout.split()
    k, answers = 0, []
    for _ in row_sets:
        got = []
        for _ in range(2):
            r, c = int(out[k]), int(out[k + 1])
            k += 2
            got.append(np.asarray(out[k:k + r * c], float).reshape(r, c) if r * c else np.zeros((r, max(c, 6))))
            k += r * c
        answers.append(got)
    return answers


def _projector(basis):
    if len(basis) == 0:
        return np.zeros((6, 6))
    q, _ = np.linalg.qr(np.asarray(basis, float).T)
    q = q[:, :np.linalg.matrix_rank(np.asarray(basis, float), tol=1e-9)]
    return q @ q.T


def _rank(m):
    return int(np.linalg.matrix_rank(m, tol=1e-6)) if len(m) else 0


def agreement(ours, maintaining, detaching) -> dict:
    """What both say of one contact state."""
    both = np.vstack([maintaining.reshape(-1, 6), detaching.reshape(-1, 6)])
    return {
        "free_both_ways": [len(ours.free), _rank(maintaining)],
        "rotations": [ours.rotations, _rank(maintaining[:, 3:]) if len(maintaining) else 0],
        "cone_span": [ours.cone_dim, _rank(both)],
        "subspace_gap": float(np.abs(_projector(ours.free) - _projector(maintaining)).max()),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("peer", help="the peer's binary (bench/peer_cones/build.sh)")
    ap.add_argument("--points", type=int, default=24, help="contact points a case keeps (default 24)")
    ap.add_argument("--write", type=Path, help="keep the rows and the peer's answers here (JSON)")
    args = ap.parse_args(argv)
    cases, row_sets, ours = [], [], []
    for name, scene in CASES:
        points, normals, origin, rows = case_rows(scene, args.points)
        cases.append((name, scene, rows, points, normals, origin))
        row_sets.append(rows)
        ours.append(twist_freedom(points, normals, reference=origin, eps=TWIST_EPS))
    t = time.perf_counter()
    answers = peer(args.peer, row_sets)
    peer_wall = time.perf_counter() - t
    print(f"{'case':34s} {'rows':>4s}  {'free both ways':>14s}  {'rotations':>9s}  {'cone span':>9s}  "
          f"{'subspace gap':>12s}  agree")
    records, agree_all = [], True
    for (name, scene, rows, points, normals, origin), mine, (m, d) in zip(cases, ours, answers):
        a = agreement(mine, m, d)
        ok = all(x == y for x, y in (a["free_both_ways"], a["rotations"], a["cone_span"])) and a["subspace_gap"] < 1e-6
        agree_all &= ok
        print(f"{name:34s} {len(rows):4d}  {a['free_both_ways'][0]:>6d} {a['free_both_ways'][1]:>7d}  "
              f"{a['rotations'][0]:>4d} {a['rotations'][1]:>4d}  {a['cone_span'][0]:>4d} {a['cone_span'][1]:>4d}  "
              f"{a['subspace_gap']:12.1e}  {'yes' if ok else 'NO'}")
        records.append({"case": name, "scene": scene, "points": points.tolist(), "normals": normals.tolist(),
                        "origin": origin.tolist(), "rows": rows.tolist(), "peer_maintaining": m.tolist(),
                        "peer_detaching": d.tolist()})
    print(f"(each pair: apo_kb, peer; the peer took {peer_wall:.2f} s of wall time for all the cases)")
    if args.write:
        args.write.parent.mkdir(parents=True, exist_ok=True)
        args.write.write_text(json.dumps({"peer": "j-taka/PolyhedralConvexCones efe6aef", "points": args.points,
                                          "cases": records}, indent=1) + "\n")
    return 0 if agree_all else 1


if __name__ == "__main__":
    sys.exit(main())
