"""Invocation conditions evaluated on observed contacts: which task model applies, and why not."""

from pathlib import Path

import pytest

pytest.importorskip("manifold3d")

from apo_kb.conditions import CONDITIONS, choose, evaluate  # noqa: E402
from apo_kb.contacts import contacts  # noqa: E402
from apo_kb.kb.checks import _CONDITION_PARAMS  # noqa: E402
from apo_kb.kb.loader import load_kb  # noqa: E402
from apo_kb.scene import load_scene  # noqa: E402

CURVED = Path(__file__).resolve().parent.parent / "scenes" / "curved"


@pytest.fixture(scope="module")
def kb():
    return load_kb()


def direct_models(kb, to):
    return [m for m in kb.models.values() if m.in_tree and m.from_ == "3d-s" and m.to == to]


def test_every_schema_test_has_a_function():
    assert set(CONDITIONS) == set(_CONDITION_PARAMS)
    for fn in CONDITIONS.values():
        assert fn.__doc__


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
        bolt_nut = next(v for v in verdicts if v.model.endswith("bolt-nut"))
        assert not bolt_nut.ok and why in bolt_nut.reasons


def test_specificity_then_priority(kb):
    """A bolt-nut 3d-e beats the plain s-to-e: more conditions."""
    report = contacts(load_scene(CURVED / "round_peg_through_hole.yaml"), kb=kb)
    chosen, _ = choose(direct_models(kb, "3d-e"), report, kb)
    assert chosen.id == "s-to-e"  # the peg has no bolt property
    bolt = kb.model("s-to-e-bolt-nut")
    v = evaluate(bolt, report, kb)
    assert not v.ok and any(r.startswith("mechanical-mate: fails") for r in v.reasons)
