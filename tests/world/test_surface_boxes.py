"""Surfaces compared only where their boxes come near: the same contacts as every pair."""

import numpy as np
import pytest

from apo_kb import contacts, load_kb, load_scene
from helpers import SCENES

KB = load_kb()
SHIPPED = sorted(p for p in SCENES.rglob("*.yaml")
                 if "demonstration" not in p.name and "manipulated:" in p.read_text())


def every_pair(world):
    for o in world.objects.values():
        boxes = np.empty((len(o.body.surfaces), 2, 3))
        boxes[:, 0], boxes[:, 1] = -np.inf, np.inf
        o.__dict__["surface_boxes"] = boxes
    return world


def summary(report):
    return report.relation.name, [(c.environment, c.pair, c.kind, len(c.normals)) for c in report.contacts]


@pytest.mark.parametrize("scene", SHIPPED, ids=lambda p: str(p.relative_to(SCENES)))
def test_pruned_contacts_are_every_pairs_contacts(scene):
    assert summary(contacts(load_scene(scene, KB))) == summary(contacts(every_pair(load_scene(scene, KB))))


def test_surface_boxes_hold_their_triangles():
    world = load_scene(SCENES / "cad" / "nut_m12_on_bolt.yaml", KB)
    for o in world.objects.values():
        for s in o.world_surfaces:
            tri = o.surface_triangles(s.index).reshape(-1, 3)
            lo, hi = o.surface_boxes[s.index]
            assert (tri >= lo - 1e-9).all() and (tri <= hi + 1e-9).all()
            np.testing.assert_allclose([tri.min(axis=0), tri.max(axis=0)], [lo, hi])
