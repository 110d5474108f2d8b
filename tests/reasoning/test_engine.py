"""The engine: named immutable facts, rules from the YAML, verdicts as data."""

import dataclasses
from types import MappingProxyType

import pytest

from apo_kb import Verdict, load_kb
from apo_kb.reasoning.engine import match_facts
from apo_kb.reasoning.facts import ContactFact, CurvatureEqual, MateFact, Mating, SurfaceProperties

KB = load_kb()
BOLT = {"pitch": 1.25, "diameter": 8.0, "depth": 20.0, "hand": "right"}


def facts(nut_pitch=1.25):
    return [ContactFact("PC", "NC", 0), CurvatureEqual(0), ContactFact("PL", "PL", 1),
            SurfaceProperties(0, MappingProxyType({"bolt": BOLT}),
                              MappingProxyType({"nut": dict(BOLT, pitch=nut_pitch)}))]


def test_facts_are_named_and_immutable():
    f = ContactFact("PC", "NC", 0)
    assert (f.manipulated, f.environment, f.contact) == ("PC", "NC", 0)
    with pytest.raises(AttributeError):
        f.contact = 1


def test_a_bolt_in_a_nut_of_its_pitch_is_screwed():
    agenda, eng = match_facts(facts(), ("3d-s", "3d-h"), KB)
    assert agenda[0].model == "s-to-h-bolt-nut"
    assert eng.query(MateFact) == [MateFact("bolt-nut", 0, True, "")]
    assert [m.kind for m in eng.query(Mating)] == ["curved", "plain"]
    assert all(isinstance(v, Verdict) and v.holds for v in agenda[0].verdicts)


def test_a_wrong_pitch_fails_with_the_reason_as_data():
    agenda, eng = match_facts(facts(nut_pitch=1.0), ("3d-s", "3d-h"), KB)
    assert "s-to-h-bolt-nut" not in [a.model for a in agenda]
    failed = [v for v in eng.verdicts["s-to-h-bolt-nut"] if not v.holds]
    assert failed == [Verdict("s-to-h-bolt-nut", "mechanical-mate", False, "pitch 1.25 vs 1")]
    assert dataclasses.asdict(failed[0]) == failed[0].to_dict()


def test_engine_fields_are_declared():
    _, eng = match_facts([], ("3d-s", "3d-a"), KB)
    assert {f.name for f in dataclasses.fields(eng)} >= {"rules", "facts", "agenda", "verdicts", "trace"}
    assert eng.verdicts["s-to-a"] == (Verdict("s-to-a", None, True, "no conditions"),)


def split_facts():
    """The surface pair and the mate on contact 0, the equal curvature on contact 1."""
    return [ContactFact("PC", "NC", 0), ContactFact("PC", "NC", 1), CurvatureEqual(1),
            SurfaceProperties(0, MappingProxyType({"bolt": BOLT}), MappingProxyType({"nut": dict(BOLT)}))]


def test_joined_conditions_must_hold_on_one_contact():
    agenda, eng = match_facts(split_facts(), ("3d-s", "3d-h"), KB)
    assert "s-to-h-bolt-nut" not in [a.model for a in agenda]
    verdicts = {v.condition: v for v in eng.verdicts["s-to-h-bolt-nut"]}
    assert verdicts["surface-pair"].holds and verdicts["equal-curvature"].holds
    assert verdicts["equal-curvature"].contact == 1
    assert not verdicts["mechanical-mate"].holds
    assert verdicts["mechanical-mate"].why == ("holds on contact 0 only, but surface-pair, equal-curvature "
                                               "bound thread to contact 1")
    assert verdicts["surface-pair"].why == "PC-NC (contact 0)"
    # the curved model's own join finds contact 1, where all three of its conditions hold
    agenda, _ = match_facts(split_facts(), ("3d-s", "3d-d"), KB)
    assert agenda[0].model == "s-to-d-curved"
    assert {v.contact for v in agenda[0].verdicts} == {1}


def test_joined_conditions_bind_the_contact_that_satisfies_all():
    fs = split_facts() + [CurvatureEqual(0)]
    agenda, _ = match_facts(fs, ("3d-s", "3d-h"), KB)
    assert agenda[0].model == "s-to-h-bolt-nut"
    assert {v.contact for v in agenda[0].verdicts} == {0}
    assert agenda[0].verdicts[1].why == "PC-NC (thread = contact 0)"


def test_a_failed_join_says_where_each_condition_holds():
    fs = [ContactFact("PC", "NC", 0), ContactFact("PL", "PL", 1), CurvatureEqual(0),
          SurfaceProperties(1, MappingProxyType({"bolt": BOLT}), MappingProxyType({"nut": dict(BOLT)}))]
    _, eng = match_facts(fs, ("3d-s", "3d-h"), KB)
    mate = [v for v in eng.verdicts["s-to-h-bolt-nut"] if v.condition == "mechanical-mate"][0]
    assert not mate.holds
    assert mate.why == "holds on contact 1 only, but surface-pair, equal-curvature bound thread to contact 0"


def test_unbound_conditions_each_hold_on_some_contact():
    # a user's model that names no variable keeps the per-condition reading
    from apo_kb.reasoning.conditions import judge

    model = KB.model("s-to-h-bolt-nut")
    unbound = dataclasses.replace(model, conditions=[{k: v for k, v in c.items() if k != "contact"}
                                                     for c in model.conditions])
    _, eng = match_facts(split_facts(), ("3d-s", "3d-h"), KB)
    assert [(t, ok, contact) for t, ok, _, contact in judge(unbound, eng)] == [
        ("surface-pair", True, 0), ("equal-curvature", True, 1), ("mechanical-mate", True, 0)]
    assert not all(ok for _, ok, _, _ in judge(model, eng))
