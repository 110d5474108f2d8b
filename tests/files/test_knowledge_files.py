"""Loading knowledge: positions, readable schema errors, the caches, the snapshot."""

import json

import pytest

from apo_kb.errors import KnowledgeError, ValidationFailed
from apo_kb.files import knowledge_files as loader
from apo_kb.files.schema import KINDS, load_schema, schema_errors
from apo_kb.knowledge.yaml_source import parse_document

from helpers import edit


def test_shipped_knowledge_loads():
    kb = loader.load_kb(use_cache=False)
    assert len([m for m in kb.models.values() if m.family == "planar"]) == 13
    assert {"s-to-c-curved", "s-to-d-curved", "s-to-f-curved", "s-to-h-curved",
            "s-to-e-bolt-nut", "s-to-h-bolt-nut", "s-to-h-nut-on-bolt", "a-to-s", "s-to-s"} <= set(kb.models)
    assert set(kb.macros) >= {"move", "move-to-contact", "insert-between", "insert-into",
                              "screw-into", "grasp", "ungrasp"}
    assert len(kb.mating.entries) == 36
    assert set(kb.curvature.classes) == {"PL", "PC", "NC", "PE", "NE", "HY"}
    assert {"bolt", "nut", "snap-hook", "gear"} <= set(kb.properties)


def test_s_to_d_slots_follow_figure_9():
    m = loader.load_kb().model("s-to-d-curved")
    assert m.slot("AP").formula == "NP + AD * AN"
    assert m.slot("NP").observe == "object-position"
    assert m.slot("AN").observe == "region-centre"
    assert m.macro == "move-to-contact"


def test_positions_are_one_based():
    doc = parse_document("kind: macros\nmacros:\n  - id: x\n", "f.yaml")
    assert doc.where(("macros", 0, "id")) == (3, 9)
    assert doc.where(("macros", 0, "id"), key=True) == (3, 5)


def test_duplicate_keys_are_errors():
    with pytest.raises(KnowledgeError, match=r"f.yaml:3:1: expected each key once; found 'kind' again \(first at line 1\)"):
        parse_document("kind: macros\nmacros: []\nkind: macros\n", "f.yaml")


def test_syntax_error_is_located():
    with pytest.raises(KnowledgeError, match=r"^f.yaml:3:1: expected valid YAML; found a syntax error: "
                                             r"did not find expected ',' or ']'"):
        parse_document("kind: macros\nmacros: [a, b\n", "f.yaml")
    with pytest.raises(KnowledgeError, match=r"^f.yaml:2:\d+: expected valid YAML"):
        parse_document("a: 1\n  b: 2\n", "f.yaml")


def test_merge_keys_are_refused():
    with pytest.raises(KnowledgeError, match="merge key"):
        parse_document("a: &x {b: 1}\nc:\n  <<: *x\n", "f.yaml")


def test_unknown_field_names_the_field_and_suggests():
    doc = parse_document("kind: macros\nmacros:\n  - id: move\n    parameters: []\n"
                         "    stepz: []\n", "m.yaml")
    errs = schema_errors(doc)
    msgs = [str(e) for e in errs]
    assert "m.yaml:5:5: unknown field 'stepz' in macros[0]; expected one of: description, id, parameters, steps (did you mean 'steps'?)" in msgs
    assert "m.yaml:3:5: missing required field 'steps' in macros[0]" in msgs


def test_wrong_kind_and_empty_file():
    assert "expected kind to be one of" in str(schema_errors(parse_document("kind: nope\n", "k.yaml"))[0])
    assert "found an empty file" in str(schema_errors(parse_document("", "k.yaml"))[0])


@pytest.mark.parametrize("kind", KINDS + ("scene", "demonstration", "program"))
def test_schemas_are_valid_2020_12_and_fully_described(kind):
    import jsonschema

    schema = load_schema(kind)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    jsonschema.Draft202012Validator.check_schema(schema)

    def walk(node, where):
        """Visit every subschema (not the keys of `properties`, which are field names)."""
        if not isinstance(node, dict):
            return
        if node.get("type") == "object" or "properties" in node:
            assert "additionalProperties" in node, f"{kind}:{where} lacks additionalProperties"
            if node["additionalProperties"] is not False:
                assert isinstance(node["additionalProperties"], dict)
            for name, sub in node.get("properties", {}).items():
                assert "description" in sub, f"{kind}:{where}.{name} has no description"
                walk(sub, f"{where}.{name}")
        for key in ("items", "additionalProperties"):
            if isinstance(node.get(key), dict):
                walk(node[key], f"{where}/{key}")
        for key in ("oneOf", "anyOf", "allOf"):
            for i, sub in enumerate(node.get(key, [])):
                walk(sub, f"{where}/{key}[{i}]")
        for name, sub in node.get("$defs", {}).items():
            walk(sub, f"{where}/$defs/{name}")

    walk(schema, "")


def test_snapshot_is_up_to_date():
    from apo_kb.files.snapshot import build_snapshot

    stored = json.loads(loader.SNAPSHOT.read_text())
    assert stored == json.loads(json.dumps(build_snapshot(), sort_keys=True)), \
        "the shipped knowledge changed: run python -m apo_kb.files.snapshot"


def test_disk_cache_is_used_and_keyed_by_content(kb_copy, tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    monkeypatch.setenv("APO_KB_CACHE_DIR", str(cache))
    loader.clear_cache()
    kb1 = loader.load_kb([kb_copy], builtin=False)
    assert len(list(cache.glob("doc-*.json"))) == 0  # every file is in the snapshot
    edit(kb_copy / "task_models" / "planar.yaml", "description: translate toward",
         "description: move toward")
    loader.clear_cache()
    kb2 = loader.load_kb([kb_copy], builtin=False)
    assert len(list(cache.glob("doc-*.json"))) == 1  # the edited one
    assert kb2.model("s-to-a").description.startswith("move toward")
    assert kb1.model("s-to-a").description.startswith("translate toward")
    loader.clear_cache()
    kb3 = loader.load_kb([kb_copy], builtin=False)
    assert kb3.model("s-to-a").description == kb2.model("s-to-a").description


def test_a_crafted_cache_entry_is_ignored(kb_copy, tmp_path, monkeypatch):
    """Whoever can write the cache folder cannot make the loader fail or lie."""
    import json

    cache = tmp_path / "cache"
    monkeypatch.setenv("APO_KB_CACHE_DIR", str(cache))
    edit(kb_copy / "task_models" / "planar.yaml", "description: translate toward", "description: move toward")
    loader.clear_cache()
    loader.load_kb([kb_copy], builtin=False)
    (entry,) = cache.glob("doc-*.json")
    blob = json.loads(entry.read_text())
    for m in blob["data"]["models"]:
        del m["slots"]  # what gave KeyError 'slots'
        m["description"] = "crafted"
    for crafted in (blob, dict(blob, digest="0" * 64), {"data": 1}, "not json"):
        entry.write_text(crafted if isinstance(crafted, str) else json.dumps(crafted))
        loader.clear_cache()
        kb = loader.load_kb([kb_copy], builtin=False)
        assert kb.model("s-to-a").description.startswith("move toward")
        assert kb.model("s-to-a").slots


def test_load_kb_raises_with_every_problem(kb_copy):
    edit(kb_copy / "task_models" / "planar.yaml", "macro: move-to-contact", "macro: move-to-kontakt")
    edit(kb_copy / "task_models" / "global.yaml", "family: global", "family: glob")
    with pytest.raises(ValidationFailed) as info:
        loader.load_kb([kb_copy], builtin=False, use_cache=False)
    text = str(info.value)
    assert "expected models[0].family to be one of planar, curved, mechanical, global, revolute; found 'glob'" in text
    assert len(info.value.problems) >= 1


def test_missing_path_is_an_error():
    with pytest.raises(KnowledgeError, match="expected a knowledge file or folder; found no such path"):
        loader.knowledge_files(["/no/such/folder"], builtin=False)


def test_env_path_adds_knowledge(kb_copy, tmp_path, monkeypatch):
    extra = tmp_path / "extra"
    extra.mkdir()
    (extra / "more.yaml").write_text(
        (kb_copy / "task_models" / "planar.yaml").read_text().split("models:")[0]
        + "models:\n  - id: s-to-a-soft\n    from: 3d-s\n    to: 3d-a\n    family: planar\n"
          "    macro: move-to-contact\n    priority: 5\n    slots:\n"
          "      - {symbol: NP, name: object-position, type: vector, observe: object-position, meaning: x}\n"
          "      - {symbol: NR, name: object-orientation, type: rotation, observe: object-orientation, meaning: x}\n"
          "      - {symbol: AN, name: approach-direction, type: vector, observe: region-centre, meaning: x}\n"
          "      - {symbol: AD, name: approach-distance, type: scalar, observe: approach-distance, meaning: x}\n"
          "      - {symbol: AP, name: approach-position, type: vector, formula: NP + AD * AN, meaning: x}\n")
    monkeypatch.setenv("APO_KB_PATH", str(extra))
    loader.clear_cache()
    kb = loader.load_kb(use_cache=False)
    assert "s-to-a-soft" in kb.models
