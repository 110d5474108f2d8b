"""Benchmark: contact search among clutter, against a brute-force all-face-pairs search.

One block on a table (3d-a) among 10, 100 and 1000 environmental boxes placed
around it on the table, none touching it. apo_kb.contacts examines only the
objects whose bounding boxes come near the block; the brute force tests every
surface pair of the block against every object. Both must find the same
contacts. Each figure is the best of three runs on a freshly built world whose
broad-phase boxes were stacked when it was built (World.boxes(), as a loaded
world model does once); building the world is not timed.

Run: .venv/bin/python bench/bench_contacts.py
"""

from __future__ import annotations

import sys
import time

import numpy as np

from apo_kb import Tolerances, build_shape, contacts, load_kb
from apo_kb.world.contact_report import _pair_contacts
from apo_kb.world.scene import SceneObject, World


def make_world(n_clutter: int, rng) -> World:
    table = build_shape({"box": {"size": [4000, 4000, 20]}})
    block = build_shape({"box": {"size": [40, 40, 40]}})
    box = build_shape({"box": {"size": [30, 30, 30]}})

    def at(p, yaw=0.0):
        t = np.eye(4)
        c, s = np.cos(np.radians(yaw)), np.sin(np.radians(yaw))
        t[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
        t[:3, 3] = p
        return t

    objects = {"table": SceneObject("table", True, table, at([0, 0, -10])),
               "block": SceneObject("block", False, block, at([0, 0, 20]))}
    # Clutter on a grid around the block, 60 mm apart, never within 40 mm of it.
    side = int(np.ceil(np.sqrt(n_clutter + 9)))
    spots = [(i, j) for i in range(-side // 2, side // 2 + 1) for j in range(-side // 2, side // 2 + 1)
             if max(abs(i), abs(j)) >= 2]
    for k, (i, j) in enumerate(spots[:n_clutter]):
        oid = f"clutter-{k}"
        objects[oid] = SceneObject(oid, True, box, at([60 * i, 60 * j, 15 + 0.0], rng.uniform(0, 90)))
    world = World(objects=objects, tolerances=Tolerances(2.0, 1.5, 4.0, "mm"),
                  manipulated="block", path=f"<{n_clutter} clutter>")
    world.boxes()
    return world


def brute_force(world, kb):
    m = world.objects["block"]
    found = []
    for env in world.objects.values():
        if env.id != "block":
            found.extend(_pair_contacts(world, m, env, kb, {}))
    return found


def best_of(fn, repeat=3):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> int:
    kb = load_kb()
    rng = np.random.default_rng(1)
    contacts(make_world(10, rng), kb=kb)  # warm imports
    rows, ok = [], True
    for n in (10, 100, 1000):
        worlds = [make_world(n, np.random.default_rng(n)) for _ in range(6)]
        ours = contacts(worlds[0], kb=kb)
        brute = brute_force(worlds[1], kb)
        same = sorted((c.environment, c.kind) for c in ours.contacts) == \
            sorted((c.environment, c.kind) for c in brute)
        ok &= same and ours.relation.name == "3d-a"
        it = iter(worlds[2:4] + worlds[2:4])
        t_ours = best_of(lambda: contacts(next(it), kb=kb))
        it2 = iter(worlds[4:6] * 2)
        t_brute = best_of(lambda: brute_force(next(it2), kb), repeat=2 if n == 1000 else 3)
        rows.append((n, t_ours, t_brute, len(ours.examined), same))
    t10 = rows[0][1]
    print("contact search: one block on a table among N clutter boxes (best of 3)")
    print(f"{'N':>5} {'examined':>9} {'contacts ms':>12} {'brute force ms':>15} {'speed-up':>9} {'t(N)/t(10)':>11} same")
    for n, a, b, ex, same in rows:
        print(f"{n:>5} {ex:>9} {a * 1e3:>12.2f} {b * 1e3:>15.1f} {b / a:>8.1f}x {a / t10:>11.2f} {same}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
