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
