"""Held-out variants of every curved and polyhedral kind (`tests/scene_variants.py`):
radii, slants and sizes drawn at random, the whole scene moved rigidly, the
manipulated object's pose perturbed by up to 0.5 mm and 0.5 degrees; the
relation and the mating pairs stay those of the kind."""


import numpy as np
import pytest

from apo_kb import contacts, load_kb, load_scene
from scene_variants import VARIANTS, moved_and_disturbed

KB = load_kb()


@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("kind", sorted(VARIANTS))
def test_a_variant_keeps_its_kinds_relation_and_pairs(tmp_path, kind, seed):
    rng = np.random.default_rng(seed * 1009 + sorted(VARIANTS).index(kind))
    text, (relation, pairs) = VARIANTS[kind](rng)
    path = tmp_path / f"{kind}.yaml"
    path.write_text(text)
    world = load_scene(path, KB)
    if seed != 1:  # seed 1: the kind's own frame, noise-free
        moved_and_disturbed(world, rng)
    report = contacts(world, kb=KB)
    got = {f"{c.classes[0]}-{c.classes[1]}" for c in report.contacts}
    assert report.relation.name == relation, (text, got)
    if pairs is not None:
        assert got == pairs, text
