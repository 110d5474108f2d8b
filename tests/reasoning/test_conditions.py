"""Invocation conditions evaluated on observed contacts: which task model applies, and why not."""

from pathlib import Path

import pytest


from apo_kb import contacts, load_kb, load_scene
from apo_kb.reasoning.choice import choose, evaluate
from apo_kb.reasoning.conditions import CONDITIONS
from apo_kb.reasoning.vocabulary import vocabulary

CURVED = Path(__file__).resolve().parents[2] / "scenes" / "curved"


@pytest.fixture(scope="module")
def kb():
    return load_kb()


def direct_models(kb, to):
    return [m for m in kb.models.values() if m.in_tree and m.from_ == "3d-s" and m.to == to]


def test_every_condition_the_models_use_is_registered_with_a_description(kb):
    used = {c["test"] for m in kb.models.values() for c in m.conditions}
    assert used <= set(CONDITIONS)
    for c in CONDITIONS.values():
        assert c.description and callable(c.test)
    assert vocabulary().conditions == {k: c.parameters for k, c in CONDITIONS.items()}


@pytest.mark.parametrize("scene, want, why", [
    ("bolt_in_threaded_hole.yaml", "s-to-h-bolt-nut", None),
    ("bolt_in_unthreaded_hole.yaml", None,
     "mechanical-mate: fails (the manipulated surface is a bolt but the environment surface has no nut property)"),
    ("bolt_in_wrong_pitch_hole.yaml", None, "mechanical-mate: fails (pitch 1.25 vs 1)"),
    ("nut_on_stud.yaml", "s-to-h-nut-on-bolt", None),
    ("ball_in_socket.yaml", "s-to-h-curved", None),
    ("bar_across_cradles.yaml", "s-to-d-curved", None),
])
def test_choice_and_explanation(kb, scene, want, why):
    report = contacts(load_scene(CURVED / scene), kb=kb)
    chosen, verdicts = choose(direct_models(kb, report.relation.name), report, kb)
    assert (chosen.id if chosen else None) == want
    if why:
        failed = [v for v in verdicts if v.model.endswith("bolt-nut") and not v.holds]
        assert [f"{v.condition}: fails ({v.why})" for v in failed] == [why]


def test_specificity_then_priority(kb):
    """A bolt-nut 3d-e beats the plain s-to-e: more conditions."""
    report = contacts(load_scene(CURVED / "round_peg_through_hole.yaml"), kb=kb)
    chosen, _ = choose(direct_models(kb, "3d-e"), report, kb)
    assert chosen.id == "s-to-e"  # the peg has no bolt property
    bolt = kb.model("s-to-e-bolt-nut")
    verdicts = evaluate(bolt, report, kb)
    assert not all(v.holds for v in verdicts)
    assert [v.condition for v in verdicts if not v.holds] == ["surface-pair", "mechanical-mate"] or \
        any(v.condition == "mechanical-mate" and not v.holds for v in verdicts)
